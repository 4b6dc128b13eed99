"""Closed-form inverse kinematics of a SCARA-type chain, derived from its symbolic arm matrix (the
paper's section 3.1), not typed in.

A SCARA-type chain has two revolute joints whose planar reach r^2 = px^2 + py^2 depends on the
second angle only, one prismatic joint that sets pz, and a tool yaw that is a fixed linear
combination of the revolute angles. The derivation checks each of these facts on the arm matrix and
raises `ModelError` when the robot does not have that structure.
"""
from __future__ import annotations

import sympy as sp

from derive.algorithms.kinematics import arm_matrix, geometric_jacobian
from derive.ir import InverseKinematics, InverseKinematicsProgram, WrapAngle
from derive.model import PRISMATIC, REVOLUTE, ModelError, Robot
from derive.simplification import normal_form, trig_pairs, trig_symbols

px, py, pz, phi = sp.symbols("p_x p_y p_z phi", real=True)
elbow = sp.Symbol("elbow", real=True)  # +1: sin(theta2) >= 0, -1: sin(theta2) <= 0
r2 = sp.Symbol("r2", nonnegative=True)  # px^2 + py^2


def scara_inverse_kinematics(robot: Robot) -> InverseKinematics:
    """Derive the closed-form inverse kinematics of a SCARA-type robot from its arm matrix."""
    kinds = tuple(link.joint for link in robot.links)
    if kinds != (REVOLUTE, REVOLUTE, PRISMATIC, REVOLUTE):
        raise ModelError(f"robot {robot.name!r}: SCARA inverse kinematics needs joints R R P R, got {' '.join(kinds)}")
    t = arm_matrix(robot)
    (q1, c1, s1), (q2, c2, s2), (q4, _, _) = trig_pairs(robot)
    q3 = robot.links[2].q
    n_, m_, theta1 = _shoulder(robot, t, c1, s1)
    d3 = _solve_linear(t[2, 3] - pz, q3)
    steps = (
        (r2, px ** 2 + py ** 2),
        (c2, _cos_elbow(robot, t, c2)),
        (s2, elbow * sp.sqrt(1 - c2 ** 2)),
        (q2, sp.atan2(s2, c2)),
        (q1, theta1),
        (q3, d3),
        (q4, _wrist(robot, t, q4)),
    )
    reach = tuple(sp.factor(normal_form(_planar_reach(robot, t).subs(c2, bound), robot)) for bound in (-1, 1))
    return InverseKinematics(steps, reach, n_, m_)


def _planar_reach(robot, t):
    return normal_form(t[0, 3] ** 2 + t[1, 3] ** 2, robot)


def _cos_elbow(robot, t, c2):
    # Squaring and adding px, py leaves a function of C2 alone (the paper's "algebraic manipulation").
    reach = _planar_reach(robot, t)
    trig = trig_symbols(robot)
    if reach.free_symbols & trig != {c2} or sp.degree(reach, c2) != 1:
        raise ModelError(f"robot {robot.name!r}: px^2 + py^2 = {reach} is not linear in C2 alone")
    return _solve_linear(reach - r2, c2)


def _shoulder(robot, t, c1, s1):
    # px, py are linear in (C1, S1) once theta2 is known: solve that 2x2 system. Its determinant is
    # N^2 + M^2 = r^2 > 0, so atan2 of the numerators gives theta1 without dividing.
    a, b = sp.linear_eq_to_matrix([t[0, 3] - px, t[1, 3] - py], [c1, s1])
    det = normal_form(a.det(), robot)
    if det.free_symbols & {c1, s1} or normal_form(det - t[0, 3] ** 2 - t[1, 3] ** 2, robot) != 0:
        raise ModelError(f"robot {robot.name!r}: the shoulder equations do not have the SCARA structure")
    num_c, num_s = _cramer(a, b)
    n_ = sp.expand(t[0, 3].coeff(c1))  # N = l1 + l2 C2, the coefficient of C1 in px
    m_ = sp.expand(-t[0, 3].coeff(s1))  # M = l2 S2
    return n_, m_, sp.atan2(num_s, num_c)


def _cramer(a, b):
    # numerators of Cramer's rule for the 2x2 system a [C1, S1]^T = b
    num_c = a[1, 1] * b[0] - a[0, 1] * b[1]
    num_s = a[0, 0] * b[1] - a[1, 0] * b[0]
    return sp.expand(num_c), sp.expand(num_s)


def _solve_linear(expr, var):
    """The root of `expr`, which must be linear in `var` with a coefficient free of it."""
    expr = sp.expand(expr)
    slope = expr.coeff(var, 1)
    if slope == 0 or sp.expand(expr - slope * var).has(var) or slope.has(var):
        raise ModelError(f"{expr} = 0 is not linear in {var}")
    return sp.together(sp.expand(-(expr - slope * var) / slope))


def _wrist(robot, t, q_last):
    # The tool's z axis stays along the base's (up or down), so its yaw psi = atan2(T[1,0], T[0,0])
    # has a constant rate row in the Jacobian: psi = sum_j k_j q_j + psi0; solve psi = phi for the
    # last revolute joint.
    tool_z = [normal_form(t[i, 2], robot) for i in range(3)]
    if tool_z[0] != 0 or tool_z[1] != 0 or tool_z[2] not in (1, -1):
        raise ModelError(f"robot {robot.name!r}: the tool's z axis does not stay along the base z axis")
    rates = geometric_jacobian(robot)[5, :]
    if any(not r.is_number for r in rates):
        raise ModelError(f"robot {robot.name!r}: tool yaw rate depends on the configuration")
    at_zero = {k: v for _, c, s in trig_pairs(robot) for k, v in ((c, 1), (s, 0))}
    psi0 = sp.atan2(t[1, 0].xreplace(at_zero), t[0, 0].xreplace(at_zero))
    yaw = psi0 + sum(k * link.q for k, link in zip(rates, robot.links))
    return _solve_linear(yaw - phi, q_last)


def program(robot: Robot, ik: InverseKinematics) -> InverseKinematicsProgram:
    """Steps of the derived inverse kinematics, ready to print; the last angle is wrapped so that
    the solution stays in [-pi, pi] whatever the yaw's range."""
    steps = [(s, WrapAngle(e) if s == robot.q[3] else e) for s, e in ik.steps]
    used = set().union(*(e.free_symbols for _, e in steps), *(b.free_symbols for b in ik.reach))
    parameters = tuple(p for p in robot.parameters if p in used)
    # C2 = num / den; den (parameters only) is 0 when a link length is 0 and the reach a circle
    (c2_value,) = [e for s, e in steps if s.name == "C2"]
    num, den = sp.fraction(sp.together(c2_value))
    return InverseKinematicsProgram("scara", (px, py, pz, phi), elbow, tuple(steps), ik.reach, parameters,
                                    ((sp.Symbol("C2_num"), num), (sp.Symbol("C2_den"), den)))


def derive(robot: Robot, free: int | None = None) -> InverseKinematics:
    """The family's entry point as derive.plugins calls it; the SCARA has no free joint."""
    if free is not None:
        raise ModelError(f"robot {robot.name!r}: the scara family takes no free joint (joint {free})")
    return scara_inverse_kinematics(robot)
