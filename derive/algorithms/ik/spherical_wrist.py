"""Every closed-form solution of a 6-joint arm with a spherical wrist (revolute axes 4, 5, 6 meeting
at the wrist centre W) and parallel axes 2, 3 (PUMA-, KUKA KR- and ABB IRB-type arms, shoulder
and elbow offsets included) or meeting axes 1, 2 (the Stanford arm), by Paden-Kahan
subproblems, derived from the robot's axes at q = 0 (derive.algorithms.axes).

With the tip pose (R, p), R_d = R R_T0^T = R1 ... R6 (R_i = rot(h_i, theta_i), R_T0 the tip's
rotation at q = 0) and o_i points on the axes, the wrist centre is at W_p = p - R_d (p_T0 - W)
whatever theta4, theta5, theta6; e = W_p - o1 = R1 ((o2 - o1) + R2 (a + R3 b)), a = o3 - o2,
b = W - o3:

- theta1 (subproblem 4, branch 1): the component of R1^T e along h2 is h2 . (W - o1) (theta2 and
  theta3 turn about h2);
- theta3 (subproblem 3, branch 2): |a + R3 b| = |u|, u = R1^T e - (o2 - o1);
- theta2 (subproblem 1): R2 (a + R3 b) = u;
- theta5 (subproblem 4, branch 3): h4 . R5 h6 = h4 . y, y = (R1 R2 R3)^T R_d h6;
- theta4 (subproblem 1): R4 (R5 h6) = y;
- theta6 (subproblem 1): R6 v = (R1 ... R5)^T R_{d} v for a constant v across h6.

Where axes 2, 3 are not parallel but revolute axes 1, 2 meet at X (the Stanford arm), e = W_p - X =
R1 R2 v with v = o3 - X + R3 (W - o3), or v = W - X + d3 h3 for a prismatic joint 3:

- theta3 (subproblem 3, branch 3): |v| = |e| (a slide: the quadratic |W - X + d3 h3|^2 = |e|^2);
- theta2, theta1 (subproblem 2, branch 2): R1 R2 v = e;
- theta5, theta4, theta6 as above (a slide turns nothing: R3 = I).

A spherical shoulder (axes 1, 2, 3 meeting) is solved as the reversed chain (derive.algorithms.axes
`reverse`: T^-1 = T0^-1 E6^-1 ... E1^-1, axes 6, ..., 1), whose wrist is the shoulder; the steps are
named by the original joints.

Up to 8 solutions. Singular sets: theta5 = 0 (h4 parallel to h6: theta4 and theta6 are one
rotation, split as theta4 = atan2(0, 0) = 0 up to rounding), the wrist centre on axis 1 (no
theta1 distinguished), the elbow stretched or folded (branch 2's two solutions coincide). At a
singular pose the solutions that coincide are reported once.
"""
from __future__ import annotations

from dataclasses import replace

import sympy as sp

from derive.algorithms.axes import are_parallel, intersection, wrist_chain
from derive.algorithms.subproblems import (
    FREE,
    Recorder,
    decomposition,
    dot,
    foot,
    joint_values,
    parameters_read,
    pose_symbols,
    rotate,
    subproblem1,
    subproblem2,
    subproblem3,
    subproblem4,
    with_free,
    without_free,
)
from derive.ir import Decomposition, InverseKinematicsProgram
from derive.model import REVOLUTE, Robot

FAMILY = "spherical_wrist"

WRIST = (
    (5, "subproblem 4", r"$h_4 \cdot R_5 h_6 = h_4 \cdot y$, $y = (R_1 R_2 R_3)^{T} R_{d} h_6$"),
    (4, "subproblem 1", r"$R_4 (R_5 h_6) = y$"),
    (6, "subproblem 1", r"$R_6 v = (R_1 \cdots R_5)^{T} R_{d} v$, $v \perp h_6$"),
)
SOLVED = (
    (1, "subproblem 4", r"the component of $R_1^{T} e$ along $h_2$ is $h_2 \cdot (W - o_1)$"),
    (3, "subproblem 3", r"$\lvert a + R_3 b\rvert = \lvert u\rvert$, the elbow"),
    (2, "subproblem 1", r"$R_2 (a + R_3 b) = u$"),
) + WRIST
# Axes 1, 2 meeting at X: e = W_p - X = R1 R2 v, v = o3 - X + R3 (W - o3) (a slide: W - X + d3 h3)
SHOULDER = (
    (3, "subproblem 3", r"$\lvert o_3 - X + R_3 (W - o_3)\rvert = \lvert e\rvert$, $e = W_p - X$"),
    (2, "subproblem 2", r"$h_1 \cdot R_2 v = h_1 \cdot e$, $v = o_3 - X + R_3 (W - o_3)$"),
    (1, "subproblem 2", r"$R_1 (R_2 v) = e$"),
) + WRIST
SLIDE = (
    (3, "quadratic", r"$\lvert W - X + d_3 h_3\rvert = \lvert e\rvert$, $e = W_p - X$"),
    (2, "subproblem 2", r"$h_1 \cdot R_2 v = h_1 \cdot e$, $v = W - X + d_3 h_3$"),
    (1, "subproblem 2", r"$R_1 (R_2 v) = e$"),
) + WRIST


def derive(robot: Robot, free: int | None = None) -> Decomposition:
    """The decomposition and its steps for `robot`, whose joint `free` (1-based, the first or the
    last) is the caller's input if given; ModelError unless the axes put it in the family."""
    found = decomposition(robot, FAMILY, SOLVED, _program, free)
    axes, _, _ = wrist_chain(robot, free)
    rows = SOLVED if _parallel_elbow(axes) else SHOULDER if axes[2].kind == REVOLUTE else SLIDE
    # a reversed chain's position k is joint axes[k - 1].index (its formulas keep the positions)
    return replace(found, solved=tuple((axes[j - 1].index, how, what) for j, how, what in rows))


def _parallel_elbow(axes) -> bool:
    # the classification's first position part (PUMA); otherwise axes 1, 2 meet (Stanford)
    return axes[2].kind == REVOLUTE and are_parallel(axes[1], axes[2])


def _program(robot: Robot, free: int | None) -> InverseKinematicsProgram:
    axes, tool, backwards = wrist_chain(robot, free)
    h = [a.direction for a in axes]
    n = [a.index for a in axes]  # the steps are named by joint, whichever way the chain runs
    wrist = intersection(axes[3], axes[4])
    rot, pos, entries = pose_symbols()
    rec = Recorder()
    if free:
        rot, pos = without_free(rec, robot, free, rot, pos)
    if backwards:  # a spherical shoulder: the reversed chain reaches T^-1
        rot, pos = rot.T, -(rot.T * pos)
    r_d = sp.Matrix(3, 3, [rec.scalar(f"Rd{i}{j}", e) for (i, j), e in
                           zip([(i, j) for i in range(3) for j in range(3)], rot * sp.Matrix(tool[:3, :3]).T)])
    v = _across(h[5])
    g6, gv = rec.vector(f"g{n[5]}_", r_d * h[5]), rec.vector("gv_", r_d * v)
    position = _elbow if _parallel_elbow(axes) else _shoulder
    arm = position(rec, axes, wrist, pos - r_d * (tool[:3, 3] - wrist))
    y, z = g6, gv
    for k, (_, cs) in enumerate(arm):
        if cs is not None:  # a slide turns nothing
            y = rec.vector(f"y{n[k]}_", rotate(h[k], (cs[0], -cs[1]), y))
            z = rec.vector(f"z{n[k]}_", rotate(h[k], (cs[0], -cs[1]), z))
    theta5, cs5 = rec.angle(f"th{n[4]}", subproblem4(rec, f"{n[4]}", h[3], h[4], h[5], dot(h[3], y), (h[3], y)))
    theta4, cs4 = rec.angle(f"th{n[3]}", subproblem1(h[3], rotate(h[4], cs5, h[5]), y, rec, f"{n[3]}"))
    z = rec.vector(f"z{n[3]}_", rotate(h[3], (cs4[0], -cs4[1]), z))
    theta6 = rec.scalar(f"th{n[5]}", subproblem1(h[5], v, rotate(h[4], (cs5[0], -cs5[1]), z), rec, f"{n[5]}"))
    joints = joint_values(rec, axes, (*(theta for theta, _ in arm), theta4, theta5, theta6))
    joints = with_free(joints[::-1] if backwards else joints, free)
    prelude, branches = rec.program()
    return InverseKinematicsProgram(FAMILY, entries, None, prelude, (), parameters_read(robot, prelude, branches), (),
                                    branches, joints, FREE if free else None)


def _elbow(rec: Recorder, axes, wrist, centre) -> tuple:
    # axes 2, 3 parallel: theta1, then the planar elbow theta3, then theta2 (the module's docstring)
    h, n = [a.direction for a in axes], [a.index for a in axes]
    o1, o2 = axes[0].point, axes[1].point
    o3 = foot(o2, axes[2].point, h[2])
    e = rec.vector("e", centre - o1)
    theta1, cs1 = rec.angle(f"th{n[0]}", subproblem4(rec, f"{n[0]}", e, h[0], h[1], dot(h[1], wrist - o1)))
    u = rec.vector("u", rotate(h[0], (cs1[0], -cs1[1]), e) - (o2 - o1))
    a, b = o3 - o2, wrist - o3
    theta3, cs3 = rec.angle(f"th{n[2]}", subproblem3(rec, f"{n[2]}", h[2], b, -a, dot(u, u)))
    theta2, cs2 = rec.angle(f"th{n[1]}", subproblem1(h[1], a + rotate(h[2], cs3, b), u, rec, f"{n[1]}"))
    return (theta1, cs1), (theta2, cs2), (theta3, cs3)


def _shoulder(rec: Recorder, axes, wrist, centre) -> tuple:
    # axes 1, 2 meet at X: joint 3 sets |W_p - X|, then subproblem 2 turns W about X (the
    # module's docstring); a slide has no cosine and sine
    h, n = [a.direction for a in axes], [a.index for a in axes]
    x = intersection(axes[0], axes[1])
    e = rec.vector("e", centre - x)
    if axes[2].kind == REVOLUTE:
        o3 = axes[2].point
        theta3, cs3 = rec.angle(f"th{n[2]}", subproblem3(rec, f"{n[2]}", h[2], wrist - o3, x - o3, dot(e, e)))
        v = o3 - x + rotate(h[2], cs3, wrist - o3)
    else:
        theta3, cs3 = rec.scalar(f"d{n[2]}", _slide(rec, f"{n[2]}", h[2], wrist - x, e)), None
        v = wrist - x + theta3 * h[2]
    first, second = subproblem2(rec, (f"{n[0]}", f"{n[1]}"), h[0], h[1], v, e)
    return first, second, (theta3, cs3)


def _slide(rec: Recorder, name: str, direction, offset, target) -> sp.Expr:
    # |offset + d direction| = |target|, direction a unit vector: d^2 + 2 b d + c = 0 with
    # b = direction . offset, both roots -b +- sqrt(b^2 - c) (the branch `name`)
    b = dot(direction, offset)
    reach = dot(target, target)
    root, sign = rec.branch(name, b ** 2 - dot(offset, offset) + reach, b ** 2 + dot(offset, offset) + reach)
    return -b + sign * root


def _across(direction) -> sp.Matrix:
    # a constant vector across the axis: the base axis least aligned with it, minus its part along it
    k = sp.Matrix(direction)
    base = min((sp.Matrix([1, 0, 0]), sp.Matrix([0, 1, 0]), sp.Matrix([0, 0, 1])), key=lambda b: abs(float(dot(b, k))))
    return (base - dot(base, k) * k).applyfunc(sp.expand)


def program(robot: Robot, ik: Decomposition) -> InverseKinematicsProgram:
    """The steps of every branch, ready to print (templates c/ik/spherical_wrist.j2, python/ik/spherical_wrist.py.j2)."""
    return ik.program
