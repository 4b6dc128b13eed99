"""Forward kinematics of a serial DH chain: link transforms A_i^{i-1}, the frames T_i^0, the arm
matrix T = A_n^0 and the geometric Jacobian. Angles enter through C_i, S_i (see simplification)."""
from __future__ import annotations

from functools import cache

import sympy as sp

from derive.model import PRISMATIC, Robot
from derive.simplification import normal_matrix, to_trig_symbols

Z0 = sp.Matrix([0, 0, 1])


def dh_transform(theta, d, a, alpha) -> sp.Matrix:
    """Standard DH: A = Rot_z(theta) Trans_z(d) Trans_x(a) Rot_x(alpha)."""
    ct, st, ca, sa = sp.cos(theta), sp.sin(theta), sp.cos(alpha), sp.sin(alpha)
    return sp.Matrix([
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0, sa, ca, d],
        [0, 0, 0, 1],
    ])


@cache
def link_transforms(robot: Robot) -> tuple:
    """A_i^{i-1} for i = 1..n, in C_i, S_i."""
    return tuple(to_trig_symbols(dh_transform(l.theta, l.d, l.a, l.alpha), robot).as_immutable()
                 for l in robot.links)


@cache
def frame_transforms(robot: Robot) -> tuple:
    """T_i^0 = base A_1^0 ... A_i^{i-1} for i = 0..n (T_0^0 is the base transform, usually the identity)."""
    frames = [sp.ImmutableMatrix(robot.base)]
    for a in link_transforms(robot):
        frames.append(normal_matrix(frames[-1] * a, robot).as_immutable())
    return tuple(frames)


@cache
def link_offsets(robot: Robot) -> tuple:
    """p_i^*: the origin of frame i seen from frame i-1, expressed in frame i (a, d sin alpha,
    d cos alpha), as the recursion uses it."""
    return tuple(normal_matrix(rotation(a).T * origin(a), robot).as_immutable() for a in link_transforms(robot))


def arm_matrix(robot: Robot) -> sp.Matrix:
    """The arm matrix T = A_n^0: pose of the tool frame in the base frame."""
    return frame_transforms(robot)[-1]


def rotation(transform: sp.Matrix) -> sp.Matrix:
    """The 3x3 rotation block of a homogeneous transform."""
    return transform[:3, :3]


def origin(transform: sp.Matrix) -> sp.Matrix:
    """The translation column of a homogeneous transform."""
    return transform[:3, 3]


def geometric_jacobian(robot: Robot, link: int | None = None, point=None) -> sp.Matrix:
    """The 6 x n geometric Jacobian [J_v; J_omega] in the base frame of a point fixed to `link`
    (1-based, default the last), given in that link's frame (default its origin).

    Column j is k_j z_{j-1} x (p - o_{j-1}) over k_j z_{j-1} for a revolute joint and k_j z_{j-1}
    over 0 for a prismatic one, k_j being the joint gain d(theta_j or d_j)/dq_j; columns of joints
    beyond `link` are zero.
    """
    frames = frame_transforms(robot)
    link = robot.n if link is None else link
    local = sp.Matrix(point if point is not None else [0, 0, 0])
    p = origin(frames[link]) + rotation(frames[link]) * local
    jac = sp.zeros(6, robot.n)
    for j, l in enumerate(robot.links[:link]):
        z = rotation(frames[j]) * Z0 * l.joint_gain
        if l.joint == PRISMATIC:
            jac[:3, j] = z
        else:
            jac[:3, j] = z.cross(p - origin(frames[j]))
            jac[3:, j] = z
    return normal_matrix(jac, robot)
