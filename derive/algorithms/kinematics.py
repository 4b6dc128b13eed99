"""Forward kinematics of a serial chain: link transforms A_i^{i-1}, the frames T_i^0, the arm
matrix T = A_n^0 and the geometric Jacobian. Angles enter through C_i, S_i (see simplification).

The frames and the Jacobian take DH rows (their recursion moves joint i about z_{i-1}); chains with
generic joint origins (URDF) go through the customized engine (derive.customized), and only their
link transforms, printed in the document, are formed here."""
from __future__ import annotations

from functools import cache

import sympy as sp

from derive.algorithms.placement import Placement
from derive.model import PRISMATIC, Robot
from derive.model.frames import dh_transform, folded
from derive.simplification import normal_matrix, to_trig_symbols

Z0 = sp.Matrix([0, 0, 1])


def origin_transform(link) -> sp.Matrix:
    """A generic link's A = [R xyz] Rot(axis, q) (Trans(axis q) for a prismatic joint), with the
    axis turned onto z once: Rot(axis, q) = Q Rz(q) Q^T where Q z = axis."""
    joint = Placement(link.joint, link.q, sp.S.One, sp.ImmutableMatrix(sp.eye(3)), sp.ImmutableMatrix([0, 0, 0]),
                      axis=sp.ImmutableMatrix(link.origin.axis))
    q = joint.along_z()[1]
    motion = dh_transform(link.q, 0, 0, 0) if link.joint != PRISMATIC else dh_transform(0, link.q, 0, 0)
    turn, fixed = sp.eye(4), sp.eye(4)
    turn[:3, :3] = q
    fixed[:3, :3], fixed[:3, 3] = link.origin.rotation, link.origin.xyz
    return (fixed * turn * motion * turn.T).applyfunc(lambda e: folded(sp.expand(e)))


@cache
def link_transforms(robot: Robot) -> tuple:
    """A_i^{i-1} for i = 1..n, in C_i, S_i."""
    return tuple(to_trig_symbols(dh_transform(l.theta, l.d, l.a, l.alpha) if l.is_dh else origin_transform(l),
                                 robot).as_immutable() for l in robot.links)


def require_dh(robot: Robot) -> None:
    """Refuse a chain with generic joint origins where an expanded DH formula would be wrong for it."""
    if not robot.is_dh:
        raise ValueError(f"robot {robot.name!r}: the expanded kinematics take DH rows; its generic joint "
                         "origins go through derive.customized")


@cache
def frame_transforms(robot: Robot) -> tuple:
    """T_i^0 = base A_1^0 ... A_i^{i-1} for i = 0..n (T_0^0 is the base transform, usually the identity)."""
    require_dh(robot)
    frames = [sp.ImmutableMatrix(robot.base)]
    for a in link_transforms(robot):
        frames.append(normal_matrix(frames[-1] * a, robot).as_immutable())
    return tuple(frames)


@cache
def link_offsets(robot: Robot) -> tuple:
    """p_i^*: the origin of frame i seen from frame i-1, expressed in frame i (a, d sin alpha,
    d cos alpha), as the recursion uses it."""
    require_dh(robot)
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
