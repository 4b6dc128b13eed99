"""Numerical quality of the generated Python and C (issue 6, item 5), measured against the numeric
Newton-Euler recursion of tests/reference.py redone in extended precision (mpmath, 40 digits) from
the same double inputs, so that the reference is exact for the inputs the generated code saw.

Scenarios: large joint velocities (|qd| up to 1e4 rad/s) anywhere in the workspace; configurations
reached by the generated inverse kinematics on, and up to 1e-6 (relatively) inside, the boundary of
the reachable annulus, and next to the base when l1 = l2. Each test prints its worst relative error
(visible in the test log) and asserts the bound documented in the README's "errors and limits".

Measured with this suite (worst over all samples, Python and C alike; the bounds asserted below):
- inverse dynamics, bias forces, grouped form and mass matrix: 1.3e-15 relative to the largest entry,
  at any speed up to 1e4 rad/s and at the stretched / folded arm (bound 1e-14);
- forward dynamics: 1e-17 x cond(M) x (|qdd| + |M^-1 h|) (bound 1e-15). Relative to qdd alone that is
  1e-15 when tau is of the size of the bias forces, but up to 6e-11 at 1e3 rad/s with |qdd| ~ 10,
  where tau - h cancels: the rounding of tau and of the computed h alone allows no more;
- inverse kinematics: the pose reproduced to 3e-16 of the reach (bound 64 eps), and to 1.7e-9 of it
  within 1e-6 m of the base when l1 = l2 (bound 4 sqrt(eps)); the joint angles to 2.3e-15 rad with
  |sin(theta2)| >= 0.1 (bound 1e-13), but only to 6e-8 rad within 1e-12 (relatively) of the annulus
  boundary (bound 2e-7): theta2 = acos(C2) has condition 1/sin(theta2), so a rounding of C2 by a
  few eps moves it by sqrt(eps) there. That is the problem's conditioning, not an algorithmic loss.
"""
import math

import mpmath
import numpy as np
import pytest
import reference as ref
from generated_code import SCARA_OK, vector

DIGITS = 40
EPS = float(np.finfo(float).eps)
TAU_BOUND = 1e-14  # inverse dynamics, bias forces, grouped form, mass matrix (relative, max-norm)
FD_BOUND = 1e-15  # forward dynamics: error / (cond(M) (max|qdd| + max|M^-1 h|))
POSE_BOUND = 64 * EPS  # FK(IK(pose)) - pose, relative to the reach l1 + l2, away from r = 0
ANGLE_BOUND_BOUNDARY = 2e-7  # IK joint angles within 1e-12 of the annulus boundary (rad)
ANGLE_BOUND_INTERIOR = 1e-13  # IK joint angles with |sin(theta2)| >= 0.1 (rad)

mp = mpmath.mp


# ---------------------------------------------------------------------------------------------
# the numeric recursion in extended precision (tests/reference.py rnea_numeric, in mpmath)
# ---------------------------------------------------------------------------------------------


def _cross(u, v):
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]


def _add(*vs):
    return [sum(x) for x in zip(*vs)]


def _scale(s, v):
    return [s * x for x in v]


def _matvec(m, v):
    return [sum(m[i][k] * v[k] for k in range(3)) for i in range(3)]


def _matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def _transpose(m):
    return [list(r) for r in zip(*m)]


def _dh(theta, d, a, alpha):
    """(R, o) of Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    ct, st, ca, sa = mpmath.cos(theta), mpmath.sin(theta), mpmath.cos(alpha), mpmath.sin(alpha)
    return [[ct, -st * ca, st * sa], [st, ct * ca, -ct * sa], [0, sa, ca]], [a * ct, a * st, d]


def _contract_rows(p):
    """(joint, theta offset, d offset, a, alpha, gain): docs/conventions.md's DH table."""
    m = {k: mpmath.mpf(v) for k, v in p.items()}
    return [("R", 0, 0, m["l1"], 0, 1), ("R", 0, -m["d2"], m["l2"], 0, 1), ("P", 0, 0, 0, 0, -1),
            ("R", 0, 0, 0, 0, 1)]


def _links(p):
    out = []
    for i in range(1, 5):
        v = {f: mpmath.mpf(p[f"{f}{i}"]) for f in ("m", "cx", "cy", "cz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz",
                                                      "fv", "fc", "Ia")}
        inertia = [[v["Ixx"], v["Ixy"], v["Ixz"]], [v["Ixy"], v["Iyy"], v["Iyz"]], [v["Ixz"], v["Iyz"], v["Izz"]]]
        out.append((v["m"], [v["cx"], v["cy"], v["cz"]], inertia, v["fv"], v["fc"], v["Ia"]))
    return out


def frames_mp(p, q):
    """[(R_i, o_i)] for i = 0..4 in the base frame."""
    frames = [([[1, 0, 0], [0, 1, 0], [0, 0, 1]], [0, 0, 0])]
    for (joint, theta, d, a, alpha, gain), qi in zip(_contract_rows(p), q):
        qi = mpmath.mpf(qi)
        theta, d = (theta + gain * qi, d) if joint == "R" else (theta, d + gain * qi)
        rot, off = _dh(theta, d, a, alpha)
        r_prev, o_prev = frames[-1]
        frames.append((_matmul(r_prev, rot), _add(o_prev, _matvec(r_prev, off))))
    return frames


def rnea_mp(p, q, qd, qdd, gravity=True, friction=True):
    """Joint forces by Newton-Euler in the base frame, in mpmath (see ref.rnea_numeric)."""
    rows, links = _contract_rows(p), _links(p)
    qd, qdd = [mpmath.mpf(x) for x in qd], [mpmath.mpf(x) for x in qdd]
    gvec = [0, 0, -mpmath.mpf(p["g"])] if gravity else [0, 0, 0]
    frames = frames_mp(p, q)
    origins, rotations = [f[1] for f in frames], [f[0] for f in frames]
    axes = [_scale(rows[i][5], [rotations[i][k][2] for k in range(3)]) for i in range(4)]
    w, wd, acc = [0, 0, 0], [0, 0, 0], [0, 0, 0]
    omegas, omegads, com_pos, com_acc = [], [], [], []
    for i, row in enumerate(rows):
        z, r = axes[i], _add(origins[i + 1], _scale(-1, origins[i]))
        if row[0] == "R":
            wd = _add(wd, _scale(qdd[i], z), _cross(w, _scale(qd[i], z)))
            w = _add(w, _scale(qd[i], z))
            acc = _add(acc, _cross(wd, r), _cross(w, _cross(w, r)))
        else:
            acc = _add(acc, _cross(wd, r), _cross(w, _cross(w, r)), _scale(2, _cross(w, _scale(qd[i], z))),
                       _scale(qdd[i], z))
        c_rel = _matvec(rotations[i + 1], links[i][1])
        omegas.append(w)
        omegads.append(wd)
        com_pos.append(_add(origins[i + 1], c_rel))
        com_acc.append(_add(acc, _cross(wd, c_rel), _cross(w, _cross(w, c_rel))))
    tau = [0] * 4
    f_next, n_next = [0, 0, 0], [0, 0, 0]
    for i in reversed(range(4)):
        m, _, inertia_local, fv, fc, ia = links[i]
        inertia = _matmul(_matmul(rotations[i + 1], inertia_local), _transpose(rotations[i + 1]))
        f_i = _add(f_next, _scale(m, _add(com_acc[i], _scale(-1, gvec))))
        euler = _add(_matvec(inertia, omegads[i]), _cross(omegas[i], _matvec(inertia, omegas[i])))
        n_i = _add(n_next, euler, _cross(_add(origins[i + 1], _scale(-1, com_pos[i])), f_next),
                   _scale(-1, _cross(_add(origins[i], _scale(-1, com_pos[i])), f_i)))
        moment = n_i if rows[i][0] == "R" else f_i
        tau[i] = sum(axes[i][k] * moment[k] for k in range(3))
        if friction:
            tau[i] += fv * qd[i] + fc * mpmath.sign(qd[i]) + ia * qdd[i]
        elif ia:
            tau[i] += ia * qdd[i]
        f_next, n_next = f_i, n_i
    return tau


def mass_matrix_mp(p, q):
    """M(q), column j = rnea(q, 0, e_j) without gravity (armature included)."""
    cols = [rnea_mp(p, q, [0] * 4, [1 if k == j else 0 for k in range(4)], gravity=False, friction=False)
            for j in range(4)]
    return mpmath.matrix([[cols[j][i] for j in range(4)] for i in range(4)])


def forward_dynamics_mp(p, q, qd, tau, m=None):
    """(qdd, cond(M), scale): the exact accelerations for the double inputs, the 1-norm condition
    number of M and the error scale max|qdd| + max|M^-1 h| (tau and h are doubles carrying a
    relative rounding each, and at high speed tau - h cancels: that is the accuracy the inputs
    allow, so errors are measured against it)."""
    h = rnea_mp(p, q, qd, [0] * 4)
    m = mass_matrix_mp(p, q) if m is None else m
    qdd = mpmath.lu_solve(m, mpmath.matrix([mpmath.mpf(t) - hi for t, hi in zip(tau, h)]))
    bias = mpmath.lu_solve(m, mpmath.matrix(h))
    cond = mpmath.norm(m, 1) * mpmath.norm(mpmath.inverse(m), 1)
    scale = max(abs(x) for x in qdd) + max(abs(x) for x in bias)
    return list(qdd), float(cond), scale


def fd_err(got, want, cond, scale) -> float:
    """max |got - want| / (cond(M) (max|qdd| + max|M^-1 h|)), in extended precision."""
    return float(max(abs(mpmath.mpf(float(g)) - w) for g, w in zip(got, want)) / (cond * scale))


def inverse_kinematics_mp(p, pose, elbow):
    """The contract's closed-form inverse kinematics, evaluated in mpmath from the double pose."""
    l1, l2, d2 = (mpmath.mpf(p[k]) for k in ("l1", "l2", "d2"))
    px, py_, pz, phi = (mpmath.mpf(x) for x in pose)
    c2 = (px ** 2 + py_ ** 2 - l1 ** 2 - l2 ** 2) / (2 * l1 * l2)
    c2 = min(mpmath.mpf(1), max(mpmath.mpf(-1), c2))
    s2 = elbow * mpmath.sqrt(1 - c2 ** 2)
    q1 = mpmath.atan2(py_ * (l1 + l2 * c2) - px * l2 * s2, px * (l1 + l2 * c2) + py_ * l2 * s2)
    q2 = mpmath.atan2(s2, c2)
    return [q1, q2, -d2 - pz, phi - q1 - q2]


def extended_rel_err(got, want) -> float:
    """max |got - want| / max |want|, computed in extended precision."""
    diff = max(abs(mpmath.mpf(float(g)) - w) for g, w in zip(np.ravel(got), want))
    return float(diff / max(max(abs(w) for w in want), mpmath.mpf(1e-300)))


def ang_err(got, want) -> float:
    """Largest angle difference modulo 2 pi."""
    two_pi = 2 * mpmath.pi
    return max(float(abs((mpmath.mpf(float(g)) - w + mpmath.pi) % two_pi - mpmath.pi)) for g, w in zip(got, want))


def report(capsys, text):
    with capsys.disabled():
        print(f"\n  accuracy: {text}")


# ---------------------------------------------------------------------------------------------
# scenarios
# ---------------------------------------------------------------------------------------------


def fast_states(rng, n, speed):
    q = np.column_stack([rng.uniform(-np.pi, np.pi, n), rng.uniform(-np.pi, np.pi, n), rng.uniform(-0.3, 0.3, n),
                         rng.uniform(-np.pi, np.pi, n)])
    return q, rng.uniform(-1, 1, (n, 4)) * speed, rng.uniform(-10, 10, (n, 4))


def boundary_poses(rng, p, depths):
    """Poses on (depth 0) and relatively `depth` inside the outer and inner annulus boundary."""
    l1, l2 = p["l1"], p["l2"]
    out = []
    for depth in depths:
        for r in ((l1 + l2) * (1 - depth), abs(l1 - l2) * (1 + depth)):
            a = rng.uniform(-np.pi, np.pi)
            out.append((depth, np.array([r * math.cos(a), r * math.sin(a), rng.uniform(-0.5, 0.0),
                                         rng.uniform(-np.pi, np.pi)])))
    return out


@pytest.fixture(scope="module")
def parameter_sets():
    rng = np.random.default_rng(61)
    return [ref.random_parameters(rng) for _ in range(6)]


@pytest.fixture(autouse=True, scope="module")
def extended_precision():
    with mp.workdps(DIGITS):
        yield


def test_the_extended_precision_recursion_is_the_reference_recursion(parameter_sets):
    # the mpmath port agrees with tests/reference.py's numpy Newton-Euler on the contract's DH rows
    rng = np.random.default_rng(60)
    for p in parameter_sets:
        rows = [ref.DHRow("R", 0.0, 0.0, p["l1"], 0.0), ref.DHRow("R", 0.0, -p["d2"], p["l2"], 0.0),
                ref.DHRow("P", 0.0, 0.0, 0.0, 0.0, -1.0), ref.DHRow("R", 0.0, 0.0, 0.0, 0.0)]
        qs, qds, qdds = fast_states(rng, 3, 3.0)
        for q, qd, qdd in zip(qs, qds, qdds):
            assert extended_rel_err(ref.rnea_numeric(rows, p, q, qd, qdd), rnea_mp(p, q, qd, qdd)) < 1e-13
            assert extended_rel_err(ref.mass_matrix_numeric(rows, p, q), list(mass_matrix_mp(p, q))) < 1e-13


def test_inverse_dynamics_at_large_joint_velocities(py, c, parameter_sets, capsys):
    rng = np.random.default_rng(62)
    worst = {}
    for speed in (1e2, 1e3, 1e4):
        for p in parameter_sets:
            pv, beta = vector(py, p), py.grouped_parameters(p)
            qs, qds, qdds = fast_states(rng, 4, speed)
            tau_py, h_py = py.inverse_dynamics(qs, qds, qdds, p), py.nonlinear_effects(qs, qds, p)
            grouped_py = py.inverse_dynamics_grouped(qs, qds, qdds, beta)
            for k, (q, qd, qdd) in enumerate(zip(qs, qds, qdds)):
                tau, h = rnea_mp(p, q, qd, qdd), rnea_mp(p, q, qd, [0] * 4)
                results = {"inverse_dynamics py": (tau_py[k], tau), "nonlinear_effects py": (h_py[k], h),
                           "inverse_dynamics_grouped py": (grouped_py[k], tau),
                           "inverse_dynamics c": (c.call("inverse_dynamics", pv, q, qd, qdd, out_size=4)[1], tau),
                           "nonlinear_effects c": (c.call("nonlinear_effects", pv, q, qd, out_size=4)[1], h),
                           "inverse_dynamics_grouped c":
                               (c.call("inverse_dynamics_grouped", beta, q, qd, qdd, out_size=4)[1], tau)}
                for name, (got, want) in results.items():
                    worst[name] = max(worst.get(name, 0.0), extended_rel_err(got, want))
    report(capsys, "|qd| up to 1e4 rad/s, worst relative error (max-norm) "
           + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()) + f"; bound {TAU_BOUND:g}")
    assert max(worst.values()) <= TAU_BOUND, worst


def _boundary_configurations(py, parameter_sets, rng):
    """(p, q, depth) reached by the generated IK on and next to the annulus boundary, plus the
    folded arm next to the base when l1 = l2."""
    depths = (0.0, 1e-15, 1e-12, 1e-9, 1e-6)
    out = []
    for p in parameter_sets:
        for depth, pose in boundary_poses(rng, p, depths):
            for elbow in (1, -1):
                out.append((p, pose, elbow, depth))
        equal = {**p, "l2": p["l1"]}
        for r in (0.0, 1e-12, 1e-9, 1e-6):
            a = rng.uniform(-np.pi, np.pi)
            out.append((equal, np.array([r * math.cos(a), r * math.sin(a), -0.2, 0.3]), 1, None))
    return out


def test_inverse_kinematics_near_the_annulus_boundary(py, c, parameter_sets, capsys):
    rng = np.random.default_rng(63)
    pose_worst, pose_worst_base, angle_worst = 0.0, 0.0, {}
    for p, pose, elbow, depth in _boundary_configurations(py, parameter_sets, rng):
        q = py.inverse_kinematics(pose, p, elbow)
        code, q_c = c.call("inverse_kinematics", vector(py, p), pose, out_size=4, elbow=elbow)
        assert code == SCARA_OK
        for got in (q, q_c):
            o = frames_mp(p, got)[-1][1]
            miss = float(max(abs(o[k] - mpmath.mpf(pose[k])) for k in range(3)) / (p["l1"] + p["l2"]))
            if depth is None:
                pose_worst_base = max(pose_worst_base, miss)
                continue
            pose_worst = max(pose_worst, miss)
            err = ang_err(got[[0, 1, 3]], [inverse_kinematics_mp(p, pose, elbow)[k] for k in (0, 1, 3)])
            angle_worst[depth] = max(angle_worst.get(depth, 0.0), err)
    report(capsys, f"IK on/near the boundary: pose reproduced to {pose_worst:.1e} of the reach "
           f"(bound {POSE_BOUND:.1e}), next to the base with l1 = l2 to {pose_worst_base:.1e}; joint-angle error "
           "by relative depth inside the boundary " + ", ".join(f"{d:g}: {e:.1e} rad" for d, e in angle_worst.items()))
    assert pose_worst <= POSE_BOUND
    # at r -> 0 with l1 = l2 the reconstructed distance carries sqrt(2 l1 l2 dC), dC ~ a few eps
    assert pose_worst_base <= 4 * math.sqrt(EPS)
    assert max(angle_worst[d] for d in (0.0, 1e-15, 1e-12)) <= ANGLE_BOUND_BOUNDARY
    assert angle_worst[1e-6] <= 1e-9  # conditioning ~ eps / sin(theta2) with sin(theta2) ~ 1e-3


def test_inverse_kinematics_in_the_interior(py, c, parameter_sets, capsys):
    rng = np.random.default_rng(64)
    worst = 0.0
    for p in parameter_sets:
        qs, _, _ = fast_states(rng, 20, 1.0)
        for q in qs:
            if abs(math.sin(q[1])) < 0.1:
                continue
            pose = np.array([p["l1"] * math.cos(q[0]) + p["l2"] * math.cos(q[0] + q[1]),
                             p["l1"] * math.sin(q[0]) + p["l2"] * math.sin(q[0] + q[1]), -p["d2"] - q[2],
                             q[0] + q[1] + q[3]])
            elbow = 1 if math.sin(q[1]) > 0 else -1
            want = inverse_kinematics_mp(p, pose, elbow)
            got_c = c.call("inverse_kinematics", vector(py, p), pose, out_size=4, elbow=elbow)[1]
            for got in (py.inverse_kinematics(pose, p, elbow), got_c):
                worst = max(worst, ang_err(got[[0, 1, 3]], [want[k] for k in (0, 1, 3)]))
    report(capsys, f"IK with |sin(theta2)| >= 0.1: joint angles to {worst:.1e} rad (bound {ANGLE_BOUND_INTERIOR:g})")
    assert worst <= ANGLE_BOUND_INTERIOR


def test_dynamics_at_boundary_configurations_and_high_speed(py, c, parameter_sets, capsys):
    # the arm stretched or folded (theta2 ~ 0, pi), at up to 1e3 rad/s: M, tau and qdd
    rng = np.random.default_rng(65)
    worst = {"mass_matrix": 0.0, "inverse_dynamics": 0.0, "forward_dynamics": 0.0, "forward_dynamics raw": 0.0}
    conds = []
    for p, pose, elbow, _depth in _boundary_configurations(py, parameter_sets, rng)[::3]:
        q = py.inverse_kinematics(pose, p, elbow)
        qd, qdd = rng.uniform(-1e3, 1e3, 4), rng.uniform(-10, 10, 4)
        pv = vector(py, p)
        m_mp = mass_matrix_mp(p, q)
        tau = rnea_mp(p, q, qd, qdd)
        tau_f = [float(t) for t in tau]
        want_qdd, cond, scale = forward_dynamics_mp(p, q, qd, tau_f, m_mp)
        conds.append(cond)
        m_want = [m_mp[i, j] for i in range(4) for j in range(4)]
        code, fd_c = c.call("forward_dynamics", pv, q, qd, tau_f, out_size=4)
        assert code == SCARA_OK
        for name, got, want in (("mass_matrix", py.mass_matrix(q, p), m_want),
                                ("mass_matrix", c.call("mass_matrix", pv, q, out_size=16)[1], m_want),
                                ("inverse_dynamics", py.inverse_dynamics(q, qd, qdd, p), tau),
                                ("inverse_dynamics", c.call("inverse_dynamics", pv, q, qd, qdd, out_size=4)[1], tau)):
            worst[name] = max(worst[name], extended_rel_err(got, want))
        for got in (py.forward_dynamics(q, qd, tau_f, p), fd_c):
            worst["forward_dynamics"] = max(worst["forward_dynamics"], fd_err(got, want_qdd, cond, scale))
            worst["forward_dynamics raw"] = max(worst["forward_dynamics raw"], extended_rel_err(got, want_qdd))
    report(capsys, "stretched/folded arm at |qd| up to 1e3 rad/s: "
           + ", ".join(f"{k} {v:.1e}" for k, v in worst.items())
           + f" (forward dynamics: error / (cond(M) (|qdd| + |M^-1 h|)), cond(M) {min(conds):.0f}.."
           f"{max(conds):.0f}); bounds {TAU_BOUND:g}, {FD_BOUND:g}")
    assert worst["mass_matrix"] <= TAU_BOUND and worst["inverse_dynamics"] <= TAU_BOUND
    assert worst["forward_dynamics"] <= FD_BOUND


def test_forward_dynamics_at_large_joint_velocities(py, c, parameter_sets, capsys):
    rng = np.random.default_rng(66)
    worst, worst_rel = 0.0, 0.0
    for speed in (1e2, 1e4):
        for p in parameter_sets[:3]:
            pv = vector(py, p)
            qs, qds, taus = fast_states(rng, 3, speed)
            taus = taus * speed ** 2  # torques of the size of the bias forces: partial cancellation
            fd_py = py.forward_dynamics(qs, qds, taus, p)
            for k, (q, qd, tau) in enumerate(zip(qs, qds, taus)):
                want, cond, scale = forward_dynamics_mp(p, q, qd, tau)
                code, fd_c = c.call("forward_dynamics", pv, q, qd, tau, out_size=4)
                assert code == SCARA_OK
                for got in (fd_py[k], fd_c):
                    worst_rel = max(worst_rel, extended_rel_err(got, want))
                    worst = max(worst, fd_err(got, want, cond, scale))
    report(capsys, f"forward dynamics at |qd| up to 1e4 rad/s: worst relative error {worst_rel:.1e}, "
           f"error / (cond(M) (|qdd| + |M^-1 h|)) {worst:.1e} (bound {FD_BOUND:g})")
    assert worst <= FD_BOUND
