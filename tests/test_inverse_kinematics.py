"""The derived inverse kinematics reproduces the pose through the forward kinematics, on both elbow
branches, symbolically and at random numeric poses; the contract's elbow and reach conventions hold."""
import numpy as np
import pytest
import sympy as sp

from derive.algorithms.ik.scara import elbow, phi, px, py, pz, r2
from derive.algorithms.kinematics import arm_matrix
from derive.padhy1992.scara import d2, l1, l2, q1, q2, q3, q4
from derive.simplification import normal_form

C1, S1, C2, S2 = sp.symbols("C1 S1 C2 S2", real=True)


def test_reach_is_the_contract_annulus(ik):
    assert ik.reach == ((l1 - l2) ** 2, (l1 + l2) ** 2)


def test_steps_are_the_paper_quantities(ik):
    steps = dict(ik.steps)
    assert sp.simplify(steps[C2] - (r2 - l1 ** 2 - l2 ** 2) / (2 * l1 * l2)) == 0
    assert steps[S2] == elbow * sp.sqrt(1 - C2 ** 2)
    assert steps[q2] == sp.atan2(S2, C2)
    assert steps[q3] == -d2 - pz
    assert sp.expand(steps[q4] - (phi - q1 - q2)) == 0
    assert ik.N == l1 + l2 * C2 and ik.M == l2 * S2


def _on_pose(expr, steps, robot):
    """Reduce with S2^2 = 1 - C2^2, then put in C2(r2) and r2 = px^2 + py^2."""
    expr = normal_form(expr, robot).xreplace({C2: steps[C2]}).xreplace({r2: px ** 2 + py ** 2})
    return sp.expand(sp.together(expr))


def test_forward_of_inverse_is_identity_symbolically(robot, ik):
    # theta1 = atan2(Y, X), so (C1, S1) = (X, Y) / sqrt(X^2 + Y^2); first prove sqrt(X^2 + Y^2) = r^2
    steps = dict(ik.steps)
    y_num, x_num = steps[q1].args
    assert _on_pose(x_num ** 2 + y_num ** 2 - (px ** 2 + py ** 2) ** 2, steps, robot) == 0
    t = arm_matrix(robot)
    for row, target in ((0, px), (1, py)):
        scaled = t[row, 3].xreplace({C1: x_num, S1: y_num})  # = r^2 * p_row, px and py linear in C1, S1
        assert _on_pose(scaled - (px ** 2 + py ** 2) * target, steps, robot) == 0
    assert sp.expand(t[2, 3].xreplace({q3: steps[q3]}) - pz) == 0
    assert sp.expand((q1 + q2 + q4).xreplace({q4: steps[q4]}) - phi) == 0


def _numeric_ik(ik):
    args = (px, py, pz, phi, elbow, l1, l2, d2)
    fns = [(s, sp.lambdify(args + tuple(prev for prev, _ in ik.steps[:k]), e, "numpy"))
           for k, (s, e) in enumerate(ik.steps)]

    def solve(pose, e, lengths):
        values = []
        for _, fn in fns:
            values.append(fn(*pose, e, *lengths, *values))
        named = dict(zip([s for s, _ in fns], values))
        return np.array([named[q1], named[q2], named[q3], named[q4]])

    return solve


def _fk(q, lengths):
    # the contract's tool pose, written out independently of the derivation
    a1, a2, dd2 = lengths
    return np.array([a1 * np.cos(q[0]) + a2 * np.cos(q[0] + q[1]), a1 * np.sin(q[0]) + a2 * np.sin(q[0] + q[1]),
                     -dd2 - q[2], q[0] + q[1] + q[3]])


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def test_both_branches_reproduce_random_poses(ik):
    solve = _numeric_ik(ik)
    rng = np.random.default_rng(7)
    for _ in range(300):
        lengths = (rng.uniform(0.2, 0.5), rng.uniform(0.2, 0.5), rng.uniform(0.0, 0.2))
        q = np.array([rng.uniform(-np.pi, np.pi), rng.uniform(-3.0, 3.0), rng.uniform(0, 0.3), rng.uniform(-np.pi, np.pi)])
        pose = _fk(q, lengths)
        found = []
        for e in (+1, -1):
            sol = solve(pose, e, lengths)
            back = _fk(sol, lengths)
            assert np.allclose(back[:3], pose[:3], atol=1e-12)
            assert abs(_wrap(back[3] - pose[3])) < 1e-12
            assert e * np.sin(sol[1]) >= -1e-15  # contract: elbow=+1 has sin(theta2) >= 0
            found.append(sol)
        original = found[0] if np.sin(q[1]) >= 0 else found[1]
        assert np.allclose(_wrap(original - q)[[0, 1, 3]], 0, atol=1e-9) and abs(original[2] - q[2]) < 1e-12


@pytest.mark.parametrize("r", [0.049, 0.651, 2.0])
def test_outside_the_annulus_has_no_real_solution(ik, r):
    # with l1 = 0.35, l2 = 0.3 the annulus is 0.05 <= r <= 0.65: C2 leaves [-1, 1] outside it
    steps = dict(ik.steps)
    c2 = float(steps[C2].subs({r2: r ** 2, l1: 0.35, l2: 0.3}))
    lo, hi = (float(b.subs({l1: 0.35, l2: 0.3})) for b in ik.reach)
    assert abs(c2) > 1 and not lo <= r ** 2 <= hi
