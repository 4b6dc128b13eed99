"""The numeric inverse kinematics every serial chain gets: damped least squares (Levenberg-Marquardt)
on the generated forward kinematics and geometric Jacobian. The iteration itself is hand-written in
the templates (templates/c/ik/numeric.j2, templates/python/ik/numeric.py.j2), as the forward
dynamics' Cholesky solve is; what it needs to know of the chain is derived here: which joints
turn (their angles are wrapped where they have no range), the joint ranges the steps are
projected onto, the smaller of the two forms of the damped system, and where a descent that
stalls starts again (the restart points).
"""
from __future__ import annotations

from derive.ir import NumericInverseKinematics
from derive.model import REVOLUTE, Robot


def numeric_inverse_kinematics(robot: Robot) -> NumericInverseKinematics:
    """What the damped least-squares inverse kinematics of the serial chain `robot` needs: joint
    kinds, joint ranges (None where the description gives none) and the restart sequence's steps."""
    return NumericInverseKinematics(
        revolute=tuple(link.joint == REVOLUTE for link in robot.links),
        limits=tuple(link.limits for link in robot.links),
        restart_steps=restart_steps(robot.n))


def restart_steps(n: int) -> tuple:
    """The steps alpha_1 .. alpha_n of Roberts' R_n sequence (the n-dimensional golden ratio phi,
    the root above 1 of x^(n+1) = x + 1, and alpha_j = phi^-j): its r-th point frac(0.5 + r alpha)
    covers the unit cube more evenly than random draws, and the same in C and numpy, with no random
    state. Newton's iteration and the powers by products and quotients only, which IEEE 754 rounds
    the same on every machine: the printed constants do not depend on the platform's pow."""
    phi = 2.0
    for _ in range(60):
        power = 1.0
        for _ in range(n):
            power *= phi  # phi^n
        phi -= (power * phi - phi - 1.0) / ((n + 1) * power - 1.0)
    steps, alpha = [], 1.0
    for _ in range(n):
        alpha /= phi
        steps.append(alpha)
    return tuple(steps)
