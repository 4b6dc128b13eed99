"""Property tests (hypothesis) of the generated Python and C over random physical parameter sets and
states: FK(IK(pose)) = pose on both elbow branches, also on and next to the annulus boundary and at
the base singularity r = 0 when l1 = l2; IK refuses every pose outside the annulus; tau = M qdd + h;
forward_dynamics(inverse_dynamics(qdd)) = qdd wherever M is well conditioned.

Position tolerance of FK(IK(pose)): C2 = (r^2 - l1^2 - l2^2) / (2 l1 l2) carries a rounding error
dC of a few eps, which moves the reconstructed planar distance by dr = l1 l2 dC / r, and by at most
sqrt(2 l1 l2 dC) where r -> 0 (l1 = l2, folded arm). That is the conditioning of the problem at the
inner boundary, not a defect, so the bound below follows it: a few 1e-16 m in the open workspace,
up to ~1e-8 m within 1e-8 m of the base when l1 = l2.
"""
import math

import numpy as np
import pytest
import reference as ref
from generated_code import SCARA_OK, SCARA_UNREACHABLE, vector
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

EPS = np.finfo(float).eps
PI = math.pi
PROFILE = settings(derandomize=True, deadline=None, max_examples=200, database=None,
                   suppress_health_check=[HealthCheck.too_slow])

seeds = st.integers(min_value=0, max_value=2 ** 32 - 1)
angles = st.floats(-PI, PI)
near_zero = st.floats(-1e-6, 1e-6)
# theta2 anywhere, exactly stretched / folded, or within a hair of it
elbow_angles = st.one_of(angles, st.sampled_from([0.0, -0.0, PI, -PI]), near_zero,
                         near_zero.map(lambda x: PI - abs(x)), near_zero.map(lambda x: -PI + abs(x)))
strokes = st.floats(-0.3, 0.3)
yaws = st.floats(-10.0, 10.0)
rates = st.lists(st.floats(-5.0, 5.0), min_size=4, max_size=4)


@st.composite
def parameter_sets(draw, equal_lengths=None):
    """A random physical parameter set; with equal_lengths (or when drawn) l2 = l1."""
    p = ref.random_parameters(np.random.default_rng(draw(seeds)))
    if equal_lengths if equal_lengths is not None else draw(st.booleans()):
        p["l2"] = p["l1"]
    return p


def pose_of(q, p):
    """The contract's tool pose (px, py, pz, phi), written out."""
    l1, l2, d2 = p["l1"], p["l2"], p["d2"]
    return np.array([l1 * math.cos(q[0]) + l2 * math.cos(q[0] + q[1]),
                     l1 * math.sin(q[0]) + l2 * math.sin(q[0] + q[1]), -d2 - q[2], q[0] + q[1] + q[3]])


def wrap(a):
    return np.remainder(np.asarray(a) + PI, 2 * PI) - PI


def position_tolerance(p, r):
    """FK(IK(pose)) position tolerance at planar distance r (see the module docstring)."""
    l1l2, d_c = p["l1"] * p["l2"], 16 * EPS
    return 8 * EPS * (p["l1"] + p["l2"]) + min(l1l2 * d_c / max(r, 1e-300), math.sqrt(2 * l1l2 * d_c))


def check_ik_round_trip(py, c, p, pose):
    """Both branches, Python and C: the branch's sign, theta4 wrapped, FK of the result the pose.
    Returns the two Python solutions."""
    r = math.hypot(pose[0], pose[1])
    tol = position_tolerance(p, r)
    sols = {}
    for elbow in (1, -1):
        sol = py.inverse_kinematics(pose, p, elbow)
        code, sol_c = c.call("inverse_kinematics", vector(py, p), pose, out_size=4, elbow=elbow)
        assert code == SCARA_OK
        np.testing.assert_allclose(sol_c, sol, rtol=0, atol=1e-12)
        assert elbow * math.sin(sol[1]) >= -1e-15 and abs(sol[3]) <= PI
        t = py.forward_kinematics(sol, p)
        err = np.abs(t[:3, 3] - pose[:3]).max()
        assert err <= tol, (elbow, r, err, tol, sol)
        assert abs(wrap(math.atan2(t[1, 0], t[0, 0]) - pose[3])) <= 1e-12
        sols[elbow] = sol
    return sols


@PROFILE
@given(p=parameter_sets(), q1=angles, q2=elbow_angles, d3=strokes, q4=angles)
def test_fk_of_ik_is_the_pose_on_both_branches(py, c, p, q1, q2, d3, q4):
    pose = pose_of((q1, q2, d3, q4), p)
    sols = check_ik_round_trip(py, c, p, pose)
    # the branch that shares sin(theta2)'s sign with q gives back q itself (far from the boundary)
    if abs(math.sin(q2)) > 1e-3:
        mine = sols[1 if math.sin(q2) > 0 else -1]
        np.testing.assert_allclose(wrap(mine - [q1, q2, d3, q4])[[0, 1, 3]], 0, atol=1e-9)


@PROFILE
@given(p=parameter_sets(equal_lengths=False), alpha=angles, outer=st.booleans(),
       depth=st.one_of(st.just(0.0), st.floats(1e-16, 1e-6)), z=strokes, phi=yaws)
def test_fk_of_ik_on_and_next_to_the_annulus_boundary(py, c, p, alpha, outer, depth, z, phi):
    # depth 0: on the boundary (up to the rounding of r cos, r sin); else that far inside, relatively
    l1, l2 = p["l1"], p["l2"]
    r = (l1 + l2) * (1 - depth) if outer else abs(l1 - l2) * (1 + depth)
    assume(r > 0)
    pose = np.array([r * math.cos(alpha), r * math.sin(alpha), z, phi])
    sols = check_ik_round_trip(py, c, p, pose)
    if depth == 0.0:  # on the boundary the two branches are one: theta2 = 0 or pi
        assert np.abs(wrap(sols[1] - sols[-1])).max() <= 1e-6, sols


@PROFILE
@given(p=parameter_sets(equal_lengths=True), alpha=angles,
       r=st.one_of(st.just(0.0), st.floats(1e-300, 1e-3)), z=strokes, phi=yaws)
def test_fk_of_ik_at_the_base_singularity(py, c, p, alpha, r, z, phi):
    # l1 = l2: r = 0 is the folded arm over the base, theta1 = atan2(0, 0) = 0 by design
    pose = np.array([r * math.cos(alpha), r * math.sin(alpha), z, phi])
    sols = check_ik_round_trip(py, c, p, pose)
    if r == 0.0:
        for sol in sols.values():
            assert sol[0] == 0.0 and abs(sol[1]) == PI


@PROFILE
@given(p=parameter_sets(), alpha=angles, outer=st.booleans(), excess=st.floats(1e-9, 10.0), z=strokes)
def test_ik_refuses_unreachable_poses(py, c, p, alpha, outer, excess, z):
    l1, l2 = p["l1"], p["l2"]
    if outer:
        r = (l1 + l2) * (1 + excess)
    else:
        assume(abs(l1 - l2) > 1e-3)
        r = abs(l1 - l2) * max(0.0, 1 - excess)
    pose = np.array([r * math.cos(alpha), r * math.sin(alpha), z, 0.0])
    for elbow in (1, -1):
        with pytest.raises(ValueError, match="unreachable pose"):
            py.inverse_kinematics(pose, p, elbow)
        code, out = c.call("inverse_kinematics", vector(py, p), pose, out_size=4, elbow=elbow)
        assert code == SCARA_UNREACHABLE and np.isnan(out).all()


@PROFILE
@given(p=parameter_sets(), q1=angles, q2=elbow_angles, d3=strokes, q4=angles, qd=rates, qdd=rates,
       speed=st.sampled_from([1.0, 10.0, 100.0]))
def test_inverse_dynamics_is_mass_matrix_times_qdd_plus_nonlinear_effects(py, c, p, q1, q2, d3, q4, qd, qdd,
                                                                           speed):
    q, qd, qdd = np.array([q1, q2, d3, q4]), np.array(qd) * speed, np.array(qdd)
    pv = vector(py, p)
    m, h = py.mass_matrix(q, p), py.nonlinear_effects(q, qd, p)
    tau = py.inverse_dynamics(q, qd, qdd, p)
    scale = np.abs(m).max() * np.abs(qdd).max() + np.abs(h).max() + 1e-300
    assert np.abs(m @ qdd + h - tau).max() <= 1e-13 * scale
    np.testing.assert_array_equal(m, m.T)
    _, m_c = c.call("mass_matrix", pv, q, out_size=16)
    _, h_c = c.call("nonlinear_effects", pv, q, qd, out_size=4)
    _, tau_c = c.call("inverse_dynamics", pv, q, qd, qdd, out_size=4)
    assert np.abs(m_c.reshape(4, 4) @ qdd + h_c - tau_c).max() <= 1e-13 * scale
    assert np.abs(tau_c - tau).max() <= 1e-13 * scale


@PROFILE
@given(p=parameter_sets(), q1=angles, q2=elbow_angles, d3=strokes, q4=angles, qd=rates, qdd=rates,
       speed=st.sampled_from([1.0, 10.0, 100.0]))
def test_forward_dynamics_inverts_inverse_dynamics(py, c, p, q1, q2, d3, q4, qd, qdd, speed):
    q, qd, qdd = np.array([q1, q2, d3, q4]), np.array(qd) * speed, np.array(qdd)
    cond = np.linalg.cond(py.mass_matrix(q, p))
    assume(cond < 1e8)
    tau = py.inverse_dynamics(q, qd, qdd, p)
    # a relative perturbation eps of tau - h moves qdd by cond(M) eps relative to tau - h's image
    h = py.nonlinear_effects(q, qd, p)
    scale = cond * (np.abs(qdd).max() + np.abs(np.linalg.solve(py.mass_matrix(q, p), h)).max()) + 1e-300
    got = py.forward_dynamics(q, qd, tau, p)
    assert np.isfinite(got).all() and np.abs(got - qdd).max() <= 1e-13 * scale
    code, got_c = c.call("forward_dynamics", vector(py, p), q, qd, tau, out_size=4)
    assert code == SCARA_OK and np.abs(got_c - qdd).max() <= 1e-13 * scale
