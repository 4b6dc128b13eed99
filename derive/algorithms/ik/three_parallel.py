"""Every closed-form solution of a 6R arm whose axes 2, 3, 4 are parallel and 5, 6 meet (the UR
family), by Paden-Kahan subproblems (IK-Geo's "three parallel" decomposition, derived here from
the robot's axes at q = 0, derive.algorithms.axes).

With the tip pose (R, p), R_d = R R_T0^T = R1 ... R6 (R_i = rot(h_i, theta_i), R_T0 the tip's
rotation at q = 0), X the point where axes 5 and 6 meet and o_i points on the axes:

- theta1 (subproblem 4, branch 1): the component along h2 of R1^T e, e = p - R_d (p_T0 - X) - o1,
  is h2 . (X - o1) whatever theta2, theta3, theta4 (they turn about h2) and theta5, theta6 (they
  fix X);
- theta5 (subproblem 4, branch 2): h2 . R5 h6 = (R1 h2) . (R_d h6);
- theta6 (subproblem 1): rot(h6, theta6) (R_d^T R1 h2) = R5^T h2;
- theta2 + theta3 + theta4 (subproblem 1): R2 R3 R4 = R1^T R_d R6^T R5^T, a rotation about h2;
- theta3 (subproblem 3, branch 3): the planar two-link distance |u| = |a + R3 b|, a = o3 - o2,
  b = o4 - o3, u = R1^T e - (o2 - o1) - R2 R3 R4 (X - o4);
- theta2 (subproblem 1): R2 (a + R3 b) = u; theta4 = (theta2 + theta3 + theta4) - theta2 - theta3.

Up to 8 solutions. Singular sets: theta5 = 0 (h6 parallel to h2: theta6 and theta2 + theta3 +
theta4 are then one rotation, split as theta6 = atan2(0, 0) = 0 up to rounding), the wrist point
on axis 1 (no theta1 is distinguished), the elbow stretched or folded (branch 3's two solutions
coincide). At a singular pose the solutions that coincide are reported once.
"""
from __future__ import annotations

import sympy as sp

from derive.algorithms.axes import intersection, locked, zero_configuration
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
    subproblem3,
    subproblem4,
    with_free,
    without_free,
)
from derive.ir import Decomposition, FoldAngle, InverseKinematicsProgram
from derive.model import Robot

FAMILY = "three_parallel"

SOLVED = (
    (1, "subproblem 4", r"the component of $R_1^{T} e$ along $h_2$ is $h_2 \cdot (X - o_1)$"),
    (5, "subproblem 4", r"$h_2 \cdot R_5 h_6 = (R_1 h_2) \cdot (R_{d} h_6)$"),
    (6, "subproblem 1", r"$R_6 (R_{d}^{T} R_1 h_2) = R_5^{T} h_2$"),
    (3, "subproblem 3", r"$\lvert a + R_3 b\rvert = \lvert u\rvert$, the planar elbow"),
    (2, "subproblem 1", r"$R_2 (a + R_3 b) = u$"),
    (4, "difference", r"$\theta_4 = (\theta_2 + \theta_3 + \theta_4) - \theta_2 - \theta_3$, the sum by "
                      r"subproblem 1 on $R_2 R_3 R_4$"),
)


def derive(robot: Robot, free: int | None = None) -> Decomposition:
    """The decomposition and its steps for `robot`, whose joint `free` (1-based, the first or the
    last) is the caller's input if given; ModelError unless the axes put it in the family."""
    return decomposition(robot, FAMILY, SOLVED, _program, free)


def _program(robot: Robot, free: int | None) -> InverseKinematicsProgram:
    axes, tool = zero_configuration(robot)
    axes = locked(axes, free) if free else axes
    h = [a.direction for a in axes]
    x = intersection(axes[4], axes[5])
    o1, o2 = axes[0].point, axes[1].point
    o3 = foot(o2, axes[2].point, h[2])
    o4 = foot(o3, axes[3].point, h[3])
    rot, pos, entries = pose_symbols()
    rec = Recorder()
    if free:
        rot, pos = without_free(rec, robot, free, rot, pos)
    r_d = sp.Matrix(3, 3, [rec.scalar(f"Rd{i}{j}", e) for (i, j), e in
                           zip([(i, j) for i in range(3) for j in range(3)], rot * sp.Matrix(tool[:3, :3]).T)])
    e = rec.vector("e", pos - r_d * (tool[:3, 3] - x) - o1)
    theta1, cs1 = rec.angle("th1", subproblem4(rec, "1", e, h[0], h[1], dot(h[1], x - o1)))
    r1h2 = rec.vector("r1h2_", rotate(h[0], cs1, h[1]))
    g6 = rec.vector("g6_", r_d * h[5])
    theta5, cs5 = rec.angle("th5", subproblem4(rec, "5", h[1], h[4], h[5], dot(r1h2, g6), (r1h2, g6)))
    back5 = (cs5[0], -cs5[1])
    theta6, cs6 = rec.angle("th6", subproblem1(h[5], rec.vector("y6_", r_d.T * r1h2), rotate(h[4], back5, h[1]), rec, "6"))
    w = h[0].cross(h[1])  # across h2: R2 R3 R4 w names the sum of the three angles
    rw = rotate(h[0], (cs1[0], -cs1[1]), r_d * rotate(h[5], (cs6[0], -cs6[1]), rotate(h[4], back5, w)))
    sum234, cs234 = rec.angle("th234", subproblem1(h[1], w, rec.vector("w234_", rw), rec, "234"))
    e1 = rec.vector("e1_", rotate(h[0], (cs1[0], -cs1[1]), e))
    u = rec.vector("u", e1 - (o2 - o1) - rotate(h[1], cs234, x - o4))
    a, b = o3 - o2, o4 - o3
    theta3, cs3 = rec.angle("th3", subproblem3(rec, "3", h[2], b, -a, dot(u, u)))
    theta2 = rec.scalar("th2", subproblem1(h[1], a + rotate(h[2], cs3, b), u, rec, "2"))
    theta4 = rec.scalar("th4", FoldAngle(FoldAngle(sum234 - theta2) - theta3))  # each fold from [-3 pi, 3 pi]
    joints = with_free(joint_values(rec, axes, (theta1, theta2, theta3, theta4, theta5, theta6)), free)
    prelude, branches = rec.program()
    return InverseKinematicsProgram(FAMILY, entries, None, prelude, (), parameters_read(robot, prelude, branches), (),
                                    branches, joints, FREE if free else None)


def program(robot: Robot, ik: Decomposition) -> InverseKinematicsProgram:
    """The steps of every branch, ready to print (templates c/ik/three_parallel.j2, python/ik/three_parallel.py.j2)."""
    return ik.program
