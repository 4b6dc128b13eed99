"""The generated derivatives, Coriolis matrix and energies of every shipped robot: against
Pinocchio's computeRNEADerivatives and computeABADerivatives (built from the same description), against
central differences of the generated inverse and forward dynamics, and the identities c = C qd,
dM/dt - 2C skew-symmetric, T = qd^T M qd / 2, V(0) = 0, dV/dq = g(q) and the power balance
d(T + V)/dt = qd . (tau - friction) along the motion."""
import ctypes

import numpy as np
import pinocchio as pin
import pytest
import reference as ref
from generated_code import DOUBLE_P
from numerics import rel_err
from test_robots import SHIPPED

from derive.algorithms.dynamics import coriolis_matrix, derive_dynamics, potential_energy
from derive.simplification import trig_pairs

RTOL = 1e-9
STATES = 6
H = 1e-6  # central-difference step; their error is O(H^2) against rounding O(eps / H)


def c_outputs(lib, name, inputs, sizes, code=False):
    """The outputs of the C function `name` (inputs, then one array per size), and its return code."""
    outs = [np.full(s, np.nan) for s in sizes]
    arrays = [np.ascontiguousarray(a, float) for a in inputs]
    fn = getattr(lib, name)
    fn.restype = ctypes.c_int if code else None
    rc = fn(*(a.ctypes.data_as(DOUBLE_P) for a in arrays + outs))
    return (rc, outs) if code else outs


def _cases(robot, py, seed, friction=True):
    rng = np.random.default_rng(seed)
    p = ref.random_chain_parameters(rng, robot)
    if not friction:
        p = {k: (0.0 if k[:2] in ("fv", "fc") else v) for k, v in p.items()}
    pv = np.array([p[k] for k in py.PARAM_NAMES])
    model, data = ref.pinocchio_model(robot, p)
    links = ref.numeric_chain(robot, p).links
    n = robot.n
    for _ in range(STATES):
        yield p, pv, model, data, links, rng.uniform(-np.pi, np.pi, n), rng.normal(size=n), rng.normal(size=n)


@pytest.mark.parametrize("name", SHIPPED)
def test_inverse_dynamics_derivatives_match_pinocchio(name, generated):
    robot, py, lib = generated(name)
    n, worst = robot.n, 0.0
    for p, pv, model, data, links, q, qd, qdd in _cases(robot, py, 1):
        dq_pin, dv_pin, _ = pin.computeRNEADerivatives(model, data, q, qd, qdd)
        dv_pin = dv_pin + np.diag([link.fv for link in links])  # viscous friction, which Pinocchio leaves out
        dq, dqd = py.inverse_dynamics_derivatives(q, qd, qdd, p)
        dq_c, dqd_c = c_outputs(lib, f"{name}_inverse_dynamics_derivatives", (pv, q, qd, qdd), (n * n, n * n))
        worst = max(worst, rel_err(dq, dq_pin), rel_err(dqd, dv_pin), rel_err(dq_c.reshape(n, n), dq_pin),
                    rel_err(dqd_c.reshape(n, n), dv_pin))
    assert worst < RTOL, worst


@pytest.mark.parametrize("name", SHIPPED)
def test_forward_dynamics_derivatives_match_pinocchio(name, generated):
    robot, py, lib = generated(name)
    n, worst = robot.n, 0.0
    for p, pv, model, data, _, q, qd, tau in _cases(robot, py, 2, friction=False):
        pin.computeABADerivatives(model, data, q, qd, tau)
        minv_pin = np.triu(data.Minv) + np.triu(data.Minv, 1).T
        want = (data.ddq_dq, data.ddq_dv, minv_pin)
        got = py.forward_dynamics_derivatives(q, qd, tau, p)
        rc, got_c = c_outputs(lib, f"{name}_forward_dynamics_derivatives", (pv, q, qd, tau), (n * n,) * 3, code=True)
        assert rc == 0
        for a, c, w in zip(got, got_c, want):
            worst = max(worst, rel_err(a, w), rel_err(c.reshape(n, n), w))
    assert worst < RTOL, worst


@pytest.mark.parametrize("name", SHIPPED)
def test_forward_dynamics_derivatives_with_friction_match_pinocchio_in_a_batch(name, generated):
    # computeABADerivatives at tau - friction, the chain rule through viscous friction on dqdd/dqd;
    # the Python batch path and the C, one state after the other
    robot, py, lib = generated(name)
    n, worst = robot.n, 0.0
    cases = list(_cases(robot, py, 9))
    p, pv, model, data, links = cases[0][:5]
    qs, qds, taus = (np.array([c[k] for c in cases]) for k in (5, 6, 7))
    batch = py.forward_dynamics_derivatives(qs, qds, taus, p)
    fv = np.diag([link.fv for link in links])
    for k, (q, qd, tau) in enumerate(zip(qs, qds, taus)):
        friction = np.array([link.fv * v + link.fc * np.sign(v) for link, v in zip(links, qd)])
        pin.computeABADerivatives(model, data, q, qd, tau - friction)
        minv = np.triu(data.Minv) + np.triu(data.Minv, 1).T
        want = (data.ddq_dq, data.ddq_dv - minv @ fv, minv)
        rc, got_c = c_outputs(lib, f"{name}_forward_dynamics_derivatives", (pv, q, qd, tau), (n * n,) * 3, code=True)
        assert rc == 0
        for b, c, w in zip(batch, got_c, want):
            worst = max(worst, rel_err(b[k], w), rel_err(c.reshape(n, n), w))
    assert worst < RTOL, worst


@pytest.mark.parametrize("name", SHIPPED)
def test_derivatives_match_central_differences(name, generated):
    robot, py, _ = generated(name)
    n, eye = robot.n, np.eye(robot.n)
    for p, _, _, _, _, q, qd, qdd in _cases(robot, py, 3):
        qd = qd + 0.1 * np.sign(qd)  # away from qd = 0, where Coulomb friction jumps
        dq, dqd = py.inverse_dynamics_derivatives(q, qd, qdd, p)
        fd_q = np.array([py.inverse_dynamics(q + H * e, qd, qdd, p) - py.inverse_dynamics(q - H * e, qd, qdd, p)
                         for e in eye]).T / (2 * H)
        fd_qd = np.array([py.inverse_dynamics(q, qd + H * e, qdd, p) - py.inverse_dynamics(q, qd - H * e, qdd, p)
                          for e in eye]).T / (2 * H)
        assert rel_err(dq, fd_q) < 1e-6 and rel_err(dqd, fd_qd) < 1e-6
        tau = py.inverse_dynamics(q, qd, qdd, p)
        a_q, a_qd, a_tau = py.forward_dynamics_derivatives(q, qd, tau, p)
        fd = [np.array([py.forward_dynamics(*(x + H * e if k == j else x for k, x in enumerate((q, qd, tau))), p)
                        - py.forward_dynamics(*(x - H * e if k == j else x for k, x in enumerate((q, qd, tau))), p)
                        for e in eye]).T / (2 * H) for j in range(3)]
        for got, want in zip((a_q, a_qd, a_tau), fd):
            assert rel_err(got, want) < 1e-6
        assert n == py.NQ


def _friction(p, n, qd):
    return np.array([p[f"fv{i}"] * qd[i - 1] + p[f"fc{i}"] * np.sign(qd[i - 1]) if f"fv{i}" in p else 0.0
                     for i in range(1, n + 1)])


@pytest.mark.parametrize("name", SHIPPED)
def test_coriolis_matrix_and_energy_identities(name, generated):
    robot, py, lib = generated(name)
    n, eye = robot.n, np.eye(robot.n)
    for p, pv, _, _, _, q, qd, tau in _cases(robot, py, 4):
        m, c = py.mass_matrix(q, p), py.coriolis_matrix(q, qd, p)
        bias = py.nonlinear_effects(q, qd, p) - py.gravity(q, p) - _friction(p, n, qd)
        assert rel_err(c @ qd, bias) < RTOL
        mdot = sum((py.mass_matrix(q + H * e, p) - py.mass_matrix(q - H * e, p)) / (2 * H) * qd[k]
                   for k, e in enumerate(eye))
        skew = mdot - 2 * c
        assert np.abs(skew + skew.T).max() < 1e-6 * max(1.0, np.abs(mdot).max())
        kinetic = py.kinetic_energy(q, qd, p)
        assert np.shape(kinetic) == () and rel_err(kinetic, 0.5 * qd @ m @ qd) < RTOL
        assert abs(py.potential_energy(np.zeros(n), p)) < 1e-12 * (1.0 + abs(py.potential_energy(q, p)))  # rounding
        dv = np.array([py.potential_energy(q + H * e, p) - py.potential_energy(q - H * e, p) for e in eye]) / (2 * H)
        assert rel_err(dv, py.gravity(q, p)) < 1e-6
        # power balance along the motion that tau causes: d(T + V)/dt = qd . (tau - friction)
        qdd = py.forward_dynamics(q, qd, tau, p)

        ahead, behind = ((q + s * qd, qd + s * qdd) for s in (H, -H))
        energy = [py.kinetic_energy(x, v, p) + py.potential_energy(x, p) for x, v in (ahead, behind)]
        power = (energy[0] - energy[1]) / (2 * H)
        assert abs(power - qd @ (tau - _friction(p, n, qd))) < 1e-6 * max(1.0, abs(qd @ tau))
        c_c, t_c, v_c = (c_outputs(lib, f"{name}_{f}", args, (size,))[0] for f, args, size in (
            ("coriolis_matrix", (pv, q, qd), n * n), ("kinetic_energy", (pv, q, qd), 1), ("potential_energy", (pv, q), 1)))
        assert rel_err(c_c.reshape(n, n), c) < RTOL and rel_err(t_c[0], kinetic) < RTOL
        assert rel_err(v_c[0], py.potential_energy(q, p)) < RTOL


def test_batches_and_bad_input_as_the_other_functions(generated):
    robot, py, _ = generated("puma560")
    rng = np.random.default_rng(5)
    p = ref.random_chain_parameters(rng, robot)
    q, qd, qdd = rng.normal(size=(3, 4, robot.n))
    dq, dqd = py.inverse_dynamics_derivatives(q, qd, qdd, p)
    assert dq.shape == dqd.shape == (4, robot.n, robot.n)
    assert np.allclose(dq[2], py.inverse_dynamics_derivatives(q[2], qd[2], qdd[2], p)[0], rtol=1e-12, atol=1e-12)
    assert py.kinetic_energy(q, qd, p).shape == (4,) and py.potential_energy(q, p).shape == (4,)
    bad = q[0].copy()
    bad[1] = np.nan
    for fn, args in (("inverse_dynamics_derivatives", (bad, qd[0], qdd[0])), ("coriolis_matrix", (bad, qd[0])),
                     ("kinetic_energy", (bad, qd[0])), ("potential_energy", (bad,)),
                     ("forward_dynamics_derivatives", (bad, qd[0], qdd[0]))):
        with pytest.raises(ValueError):
            getattr(py, fn)(*args, p)
    with pytest.raises(ValueError):
        py.inverse_dynamics_derivatives(q[0][:-1], qd[0], qdd[0], p)


@pytest.mark.parametrize("name", ["scara", "planar2r"])
def test_generated_coriolis_and_potential_match_the_closed_forms(name, generated):
    # the document's closed forms: Christoffel symbols of the expanded M, and -g . sum m p_c from the
    # DH frames, a derivation that shares nothing with the engine's recorded programs
    robot, py, _ = generated(name)
    dynamics = derive_dynamics(robot)
    closed_c, closed_v = coriolis_matrix(robot, dynamics.mass_matrix), potential_energy(robot)
    for p, _, _, _, _, q, qd, _ in _cases(robot, py, 6):
        values = {s: p[s.name] for s in robot.parameters}
        values.update({**dict(zip(robot.q, q)), **dict(zip(robot.qd, qd))})
        values.update({x: f(q[robot.q.index(j)]) for j, c, s in trig_pairs(robot) for x, f in ((c, np.cos), (s, np.sin))})
        c = np.array(closed_c.xreplace(values).evalf(), float)
        assert rel_err(py.coriolis_matrix(q, qd, p), c) < RTOL
        assert rel_err(py.potential_energy(q, p), float(closed_v.xreplace(values))) < RTOL


def test_c_forward_dynamics_derivatives_refuses_what_forward_dynamics_refuses(generated):
    robot, py, lib = generated("scara")
    n = robot.n
    p = ref.random_chain_parameters(np.random.default_rng(8), robot)
    pv = np.array([p[k] for k in py.PARAM_NAMES])
    fn = f"{robot.name}_forward_dynamics_derivatives"
    rc, outs = c_outputs(lib, fn, (pv, [0.1, np.nan, 0.0, 0.0], np.zeros(n), np.zeros(n)), (n * n,) * 3, code=True)
    assert rc == 3 and all(np.isnan(o).all() for o in outs)  # SCARA_INVALID_INPUT, outputs untouched
    singular = {**p, "Izz4": 0.0, "Ia4": 0.0, "Ixx4": 0.0, "Iyy4": 0.0, "Ixy4": 0.0, "Ixz4": 0.0, "Iyz4": 0.0,
                "cx4": 0.0, "cy4": 0.0}
    pv = np.array([singular[k] for k in py.PARAM_NAMES])
    rc, outs = c_outputs(lib, fn, (pv, np.zeros(n), np.zeros(n), np.zeros(n)), (n * n,) * 3, code=True)
    assert rc == 2 and all(np.isnan(o).all() for o in outs)  # SCARA_SINGULAR: nothing joint 4 moves has inertia
    with pytest.raises(ValueError, match="singular"):
        py.forward_dynamics_derivatives(np.zeros(n), np.zeros(n), np.zeros(n), singular)


@pytest.mark.parametrize("name", SHIPPED)
def test_the_combined_function_is_inverse_dynamics_and_its_derivatives(name, generated):
    robot, py, lib = generated(name)
    n = robot.n
    for p, pv, _, _, _, q, qd, qdd in _cases(robot, py, 7):
        tau, dq, dqd = py.inverse_dynamics_and_derivatives(q, qd, qdd, p)
        tau_c, dq_c, dqd_c = c_outputs(lib, f"{name}_inverse_dynamics_and_derivatives", (pv, q, qd, qdd),
                                       (n, n * n, n * n))
        want = (py.inverse_dynamics(q, qd, qdd, p), *py.inverse_dynamics_derivatives(q, qd, qdd, p))
        for got, got_c, w in zip((tau, dq, dqd), (tau_c, dq_c.reshape(n, n), dqd_c.reshape(n, n)), want):
            assert rel_err(got, w) < 1e-12 and rel_err(got_c, w) < 1e-12
