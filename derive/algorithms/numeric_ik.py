"""The numeric inverse kinematics every serial chain gets: damped least squares (Levenberg-Marquardt)
on the generated forward kinematics and geometric Jacobian. The iteration itself is hand-written in
the templates (templates/c/ik/numeric.j2, templates/python/ik/numeric.py.j2), as the forward
dynamics' Cholesky solve is; what it needs to know of the chain is derived here: which joints
turn (their angles are wrapped where they have no range), the joint ranges the steps are
projected onto, and the smaller of the two forms of the damped system.
"""
from __future__ import annotations

from derive.ir import NumericInverseKinematics
from derive.model import REVOLUTE, Robot


def numeric_inverse_kinematics(robot: Robot) -> NumericInverseKinematics:
    """What the damped least-squares inverse kinematics of the serial chain `robot` needs: joint
    kinds and joint ranges (None where the description gives none)."""
    return NumericInverseKinematics(
        revolute=tuple(link.joint == REVOLUTE for link in robot.links),
        limits=tuple(link.limits for link in robot.links))
