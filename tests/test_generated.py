"""The checked-in generated C and Python, compiled and imported as a user would, against the
numeric Newton-Euler of tests/reference.py and Pinocchio, on 1000 random states with random
physical parameters and under the paper's parameters."""
import ctypes

import numpy as np
import pinocchio as pin
import pytest
import reference as ref  # tests/ is on sys.path (pytest's rootdir conftest)
from generated_code import vector
from numerics import rel_err

RTOL = 1e-10
N_SETS, STATES_PER_SET = 100, 10
DOUBLE_P = ctypes.POINTER(ctypes.c_double)


def states(rng, n):
    q = np.column_stack([rng.uniform(-np.pi, np.pi, n), rng.uniform(-np.pi, np.pi, n), rng.uniform(-0.3, 0.3, n),
                         rng.uniform(-np.pi, np.pi, n)])
    return q, rng.normal(size=(n, 4)) * 2, rng.normal(size=(n, 4)) * 3


@pytest.fixture(scope="module")
def cases(robot):
    """(params, model, data, chain, q, qd, qdd) for 100 random parameter sets x 10 states."""
    rng = np.random.default_rng(20261214)
    out = []
    for _ in range(N_SETS):
        p = ref.random_parameters(rng)
        model, data = ref.pinocchio_model(robot, p)
        chain = ref.numeric_chain(robot, p)
        out.append((p, model, data, chain, *states(rng, STATES_PER_SET)))
    return out


def test_inverse_dynamics_and_mass_matrix_match_both_references(py, c, cases):
    worst = {"py tau": 0.0, "c tau": 0.0, "py M": 0.0, "c M": 0.0}
    for p, model, data, chain, qs, qds, qdds in cases:
        pv = vector(py, p)
        tau_py = py.inverse_dynamics(qs, qds, qdds, p)  # the batch call
        m_py = py.mass_matrix(qs, p)
        for k, (q, qd, qdd) in enumerate(zip(qs, qds, qdds)):
            tau_ref = ref.rnea_numeric(chain, None, q, qd, qdd)
            tau_pin = ref.pinocchio_inverse_dynamics(model, data, chain.links, q, qd, qdd)
            m_pin = ref.pinocchio_mass_matrix(model, data, q)
            _, tau_c = c.call("inverse_dynamics", pv, q, qd, qdd, out_size=4)
            _, m_c = c.call("mass_matrix", pv, q, out_size=16)
            for name, got, want in (("py tau", tau_py[k], tau_ref), ("py tau", tau_py[k], tau_pin),
                                    ("c tau", tau_c, tau_ref), ("c tau", tau_c, tau_pin),
                                    ("py M", m_py[k], m_pin), ("c M", m_c.reshape(4, 4), m_pin),
                                    ("py M", m_py[k], ref.mass_matrix_numeric(chain, None, q))):
                worst[name] = max(worst[name], rel_err(got, want))
    assert max(worst.values()) < RTOL, worst


def test_forward_dynamics_matches_pinocchio_aba(py, c, cases):
    worst = 0.0
    for p, model, data, chain, qs, qds, taus in cases:
        pv = vector(py, p)
        qdd_py = py.forward_dynamics(qs, qds, taus, p)
        for k, (q, qd, tau) in enumerate(zip(qs, qds, taus)):
            friction = np.array([l.fv * v + l.fc * np.sign(v) for l, v in zip(chain.links, qd)])
            want = pin.aba(model, data, q, qd, tau - friction)
            code, got_c = c.call("forward_dynamics", pv, q, qd, tau, out_size=4)
            assert code == 0
            worst = max(worst, rel_err(qdd_py[k], want), rel_err(got_c, want))
            # and back: inverse dynamics of the result gives the torque
            assert rel_err(py.inverse_dynamics(q, qd, qdd_py[k], p), tau) < RTOL
    assert worst < RTOL, worst


def test_forward_kinematics_matches_pinocchio(py, c, cases):
    worst = 0.0
    for p, model, data, _chain, qs, _, _ in cases:
        tool = model.getFrameId("tool")
        t_py = py.forward_kinematics(qs, p)
        for k, q in enumerate(qs):
            pin.framesForwardKinematics(model, data, q)
            want = data.oMf[tool].homogeneous
            _, t_c = c.call("forward_kinematics", vector(py, p), q, out_size=16)
            worst = max(worst, rel_err(t_py[k], want), rel_err(t_c.reshape(4, 4), want))
    assert worst < RTOL, worst


def test_jacobian_matches_pinocchio(py, c, cases):
    worst = 0.0
    for p, model, data, _chain, qs, _, _ in cases[:20]:
        tool = model.getFrameId("tool")
        for q in qs:
            want = pin.computeFrameJacobian(model, data, q, tool, pin.LOCAL_WORLD_ALIGNED)
            _, j_c = c.call("jacobian", vector(py, p), q, out_size=24)
            worst = max(worst, rel_err(py.jacobian(q, p), want), rel_err(j_c.reshape(6, 4), want))
    assert worst < RTOL, worst


def test_split_functions_add_up(py, c, cases):
    p, model, data, chain, qs, qds, qdds = cases[0]
    m = py.mass_matrix(qs, p)
    h = py.nonlinear_effects(qs, qds, p)
    np.testing.assert_allclose(np.einsum("...ij,...j->...i", m, qdds) + h, py.inverse_dynamics(qs, qds, qdds, p),
                               rtol=RTOL, atol=1e-12)
    for q in qs:
        want = pin.computeGeneralizedGravity(model, data, q)
        _, g_c = c.call("gravity", vector(py, p), q, out_size=4)
        assert rel_err(py.gravity(q, p), want) < RTOL and rel_err(g_c, want) < RTOL


def test_paper_parameters(py, c, robot):
    rng = np.random.default_rng(3)
    for _ in range(20):
        l1, l2, l3, d2 = rng.uniform(0.2, 0.5, 4)
        masses = rng.uniform(0.5, 10, 4)
        p = py.paper_params(l1, l2, l3, d2, *masses)
        assert set(p) == set(py.PARAM_NAMES) and p["g"] == 9.81
        pv = np.empty(56)
        c.lib.scara_paper_params(*(ctypes.c_double(v) for v in (l1, l2, l3, d2, *masses, 9.81)),
                                 pv.ctypes.data_as(DOUBLE_P))
        np.testing.assert_array_equal(pv, vector(py, p))
        model, data = ref.pinocchio_model(robot, p)
        chain = ref.numeric_chain(robot, p)
        q, qd, qdd = (x[0] for x in states(rng, 1))
        want = ref.pinocchio_inverse_dynamics(model, data, chain.links, q, qd, qdd)
        assert rel_err(py.inverse_dynamics(q, qd, qdd, p), want) < RTOL
        assert rel_err(c.call("inverse_dynamics", pv, q, qd, qdd, out_size=4)[1], want) < RTOL
        assert rel_err(py.mass_matrix(q, p), ref.pinocchio_mass_matrix(model, data, q)) < RTOL
        # link 4 has neither inertia nor armature under the paper's assumptions: M is singular
        with pytest.raises(ValueError, match="singular"):
            py.forward_dynamics(q, qd, qdd, p)
        code, out = c.call("forward_dynamics", pv, q, qd, qdd, out_size=4)
        assert code == 2 and np.isnan(out).all()  # SCARA_SINGULAR, output untouched
        # with a little armature on joint 4 the paper's robot has a regular M: compare with aba
        p_regular = {**p, "Ia4": 1e-3}
        model, data = ref.pinocchio_model(robot, p_regular)
        want = pin.aba(model, data, q, qd, qdd)
        assert rel_err(py.forward_dynamics(q, qd, qdd, p_regular), want) < RTOL
        code, got = c.call("forward_dynamics", vector(py, p_regular), q, qd, qdd, out_size=4)
        assert code == 0 and rel_err(got, want) < RTOL


def _poses(rng, p, n):
    # the contract's tool pose, written out here
    q, _, _ = states(rng, n)
    l1, l2, d2 = p["l1"], p["l2"], p["d2"]
    pose = np.column_stack([l1 * np.cos(q[:, 0]) + l2 * np.cos(q[:, 0] + q[:, 1]),
                            l1 * np.sin(q[:, 0]) + l2 * np.sin(q[:, 0] + q[:, 1]),
                            -d2 - q[:, 2], q[:, 0] + q[:, 1] + q[:, 3]])
    return q, pose


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def test_inverse_kinematics_both_branches(py, c):
    rng = np.random.default_rng(11)
    p = ref.random_parameters(rng)
    pv = vector(py, p)
    q, pose = _poses(rng, p, 500)
    for elbow in (+1, -1):
        sol = py.inverse_kinematics(pose, p, elbow)
        assert (elbow * np.sin(sol[:, 1]) >= -1e-15).all()
        assert (np.abs(sol[:, 3]) <= np.pi).all()
        t = py.forward_kinematics(sol, p)
        np.testing.assert_allclose(t[:, :3, 3], pose[:, :3], atol=1e-12)
        np.testing.assert_allclose(_wrap(np.arctan2(t[:, 1, 0], t[:, 0, 0]) - pose[:, 3]), 0, atol=1e-12)
        for k in range(0, 500, 25):
            code, sol_c = c.call("inverse_kinematics", pv, pose[k], out_size=4, elbow=elbow)
            assert code == 0
            np.testing.assert_allclose(sol_c, sol[k], atol=1e-12)
    same = np.sin(q[:, 1]) >= 0
    sol = np.where(same[:, None], py.inverse_kinematics(pose, p, +1), py.inverse_kinematics(pose, p, -1))
    np.testing.assert_allclose(_wrap(sol - q)[:, [0, 1, 3]], 0, atol=1e-9)


def test_unreachable_pose_is_refused(py, c):
    p = py.paper_params(0.35, 0.3, 0.2, 0.1, 10, 5, 0.5, 0.5)
    pv = vector(py, p)
    for r in (0.7, 0.04, 5.0):
        pose = np.array([r, 0.0, -0.2, 0.0])
        with pytest.raises(ValueError, match="unreachable pose"):
            py.inverse_kinematics(pose, p)
        code, out = c.call("inverse_kinematics", pv, pose, out_size=4, elbow=1)
        assert code == 1 and np.isnan(out).all()  # SCARA_UNREACHABLE, q untouched
    with pytest.raises(ValueError, match=r"index \(1,\)"):
        py.inverse_kinematics(np.array([[0.5, 0, 0, 0], [0.9, 0, 0, 0]]), p)


def test_grouped_and_float_variants_agree_with_pinocchio(py, c, cases):
    worst_grouped, worst_float = 0.0, 0.0
    fn = c.lib.scara_inverse_dynamics_f
    float_p = ctypes.POINTER(ctypes.c_float)
    for p, model, data, chain, qs, qds, qdds in cases[:30]:
        beta = py.grouped_parameters(p)
        _, beta_c = c.call("grouped_parameters", vector(py, p), out_size=py.NG)
        np.testing.assert_allclose(beta_c, beta, rtol=1e-15, atol=0)
        tau_grouped = py.inverse_dynamics_grouped(qs, qds, qdds, beta)
        for k, (q, qd, qdd) in enumerate(zip(qs, qds, qdds)):
            want = ref.pinocchio_inverse_dynamics(model, data, chain.links, q, qd, qdd)
            _, got = c.call("inverse_dynamics_grouped", beta, q, qd, qdd, out_size=4)
            worst_grouped = max(worst_grouped, rel_err(got, want), rel_err(tau_grouped[k], want))
            args = [np.ascontiguousarray(x, np.float32) for x in (vector(py, p), q, qd, qdd)]
            out = np.zeros(4, np.float32)
            fn(*(a.ctypes.data_as(float_p) for a in args), out.ctypes.data_as(float_p))
            worst_float = max(worst_float, rel_err(out, want))
    assert worst_grouped < RTOL, worst_grouped
    assert worst_float < 1e-4, worst_float  # single precision
    with pytest.raises(ValueError, match="beta must have shape"):
        py.inverse_dynamics_grouped(qs, qds, qdds, beta[:-1])


def test_check_parameters_agrees_with_the_model(py, c):
    from derive.model import ModelError, check_inertial

    rng = np.random.default_rng(5)
    bad_link = ctypes.c_int(-1)
    verdicts = set()
    for trial in range(300):
        p = ref.random_parameters(rng)
        link = int(rng.integers(1, 5))
        principal = rng.uniform(-0.02, 0.1, 3) if trial % 3 else rng.uniform(0.01, 0.1, 3)
        rot = ref.random_rotation(rng)
        tensor = rot @ np.diag(principal) @ rot.T
        names = ("Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz")
        p.update({f"{n}{link}": tensor[r, k] for n, (r, k) in zip(names, ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)))})
        if trial % 7 == 0:
            p[f"m{link}"] = -abs(p[f"m{link}"])
        try:
            check_inertial(f"link {link}", p[f"m{link}"], [p[f"{n}{link}"] for n in names])
            expected = 0
        except ModelError:
            expected = 4
        code = c.lib.scara_check_parameters(vector(py, p).ctypes.data_as(DOUBLE_P), ctypes.byref(bad_link))
        assert code == expected and bad_link.value == (link if expected else 0), (trial, principal)
        if expected:
            with pytest.raises(ValueError, match=f"link {link}"):
                py.check_parameters(p)
        else:
            py.check_parameters(p)
        verdicts.add(expected)
    assert verdicts == {0, 4}
    p = ref.random_parameters(rng)
    p["Izz2"] = np.nan
    assert c.lib.scara_check_parameters(vector(py, p).ctypes.data_as(DOUBLE_P), None) == 3
