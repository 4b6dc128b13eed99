"""Joints as placements, the engine's view of a serial chain.

Joint i sits at a constant placement in the frame of joint i-1 (a rotation R and the origin p),
followed by its motion along the joint axis z: a rotation Rz(offset + gain q) for a revolute joint,
a translation Tz(gain q) for a prismatic one. Standard and modified Denavit-Hartenberg rows are two
ways of writing placements (a URDF joint is a third: its origin is R, p and its axis is turned onto
z once, see `Placement.along_z`). Each link's inertial data are expressed in its joint frame.

Every constant here is folded to a number at derive time: trigonometric values of numeric angles
are exact when they are rational (multiples of pi/2, and the halves of pi/6's), otherwise floats
correctly rounded to double, so generated code never calls sin or cos of a constant.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from derive.model import PRISMATIC, REVOLUTE, ModelError, Robot
from derive.model.frames import NotCustomizable, constant_cos_sin, folded, rot_x, rot_z
from derive.model.inertia import about_origin

Z = sp.ImmutableMatrix([0, 0, 1])


@dataclass(frozen=True)
class Placement:
    """Joint i in the frame of joint i-1: x_parent = R (Rz(offset + gain q) x) + p for a revolute
    joint, x_parent = R (x + gain q z) + p for a prismatic one (then offset is 0). R and offset
    are numbers; p may hold length parameters."""

    joint: str
    q: sp.Symbol
    gain: sp.Expr
    rotation: sp.ImmutableMatrix
    origin: sp.ImmutableMatrix
    offset: sp.Expr = sp.S.Zero
    axis: sp.ImmutableMatrix = Z

    def along_z(self) -> tuple:
        """(placement with axis z, Q): the same joint with its axis turned onto z by the constant
        rotation Q (axis = Q z); inertial data in the old joint frame map to the new one by Q^T."""
        axis = sp.Matrix(self.axis)
        if axis == sp.Matrix(Z):
            return self, sp.eye(3)
        q = _onto(axis)
        return Placement(self.joint, self.q, self.gain, sp.ImmutableMatrix(folded(self.rotation * q)),
                         self.origin, self.offset, Z), q


def _onto(axis: sp.Matrix) -> sp.Matrix:
    # a rotation whose third column is the unit vector `axis`
    axis = axis / sp.sqrt((axis.T * axis)[0])
    helper = sp.Matrix([1, 0, 0]) if abs(float(axis[0])) < 0.9 else sp.Matrix([0, 1, 0])
    x = helper - (helper.T * axis)[0] * axis
    x = x / sp.sqrt((x.T * x)[0])
    y = axis.cross(x)
    return folded(sp.Matrix.hstack(x, y, axis))


@dataclass(frozen=True)
class Body:
    """A link's inertial data in its joint frame: mass m, centre of mass c, inertia about c.
    A massless link (m = 0, no inertia) is valid; a negative mass, or inertia without mass, is not."""

    m: sp.Expr
    com: sp.ImmutableMatrix
    inertia: sp.ImmutableMatrix  # 3x3 about the centre of mass
    fv: sp.Expr = sp.S.Zero
    fc: sp.Expr = sp.S.Zero
    Ia: sp.Expr = sp.S.Zero

    def __post_init__(self):
        m = sp.sympify(self.m)
        if m.is_number and m < 0:
            raise ModelError(f"negative mass {m}")
        if m == 0 and any(e != 0 for e in self.inertia):
            raise ModelError("a massless link cannot have inertia")

    def barycentric(self) -> tuple:
        """(m, first moment h = m c, inertia about the joint-frame origin), in which the dynamics
        are linear."""
        c = sp.Matrix(self.com)
        about = about_origin(sp.Matrix(self.inertia), self.m, c)
        return (self.m, (self.m * c).applyfunc(_tidy), about.applyfunc(_tidy))


def _tidy(e):
    return folded(sp.expand(e))


@dataclass(frozen=True)
class Chain:
    """A serial chain for the engine: placements and bodies base to tool, base-frame gravity."""

    placements: tuple
    bodies: tuple
    gravity: sp.ImmutableMatrix
    parameters: tuple = field(default=())
    tool: sp.ImmutableMatrix = sp.ImmutableMatrix(sp.eye(4))  # last joint frame -> tool (DH frame n)
    frames: tuple = ()  # per link, the pose of its frame (DH frame i, or the URDF link's) in joint frame i
    parents: tuple = ()  # a tree's parent of each link (-1: the base), as Robot.parents; () for a chain

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.placements)


def chain(robot: Robot, values: dict | None = None) -> Chain:
    """The robot's standard DH rows as placements (joint frame i on axis z_{i-1}), its link data
    moved from DH frame i into joint frame i. `values` ({symbol: number}) substitutes parameters
    first (tests use it for massless links, which the Robot itself refuses)."""
    subs = values or {}
    placements: list = []
    bodies: list = []
    frames: list = []
    previous = start = sp.Matrix(robot.base).xreplace(subs)
    for i, link in enumerate(robot.links):
        if robot.parents:  # a tree: the placement starts in the parent's link frame
            previous = start if robot.parents[i] < 0 else sp.Matrix(frames[robot.parents[i]])
        placement, to_frame = (_standard_row if link.is_dh else _joint_origin)(link, previous, subs)
        placements.append(placement)
        bodies.append(_body(link, to_frame, subs))
        frames.append(sp.ImmutableMatrix(to_frame))
        previous = to_frame
    gravity = sp.ImmutableMatrix([folded(sp.sympify(g).xreplace(subs)) for g in robot.gravity])
    tool = (previous * sp.Matrix(robot.tool).xreplace(subs)).applyfunc(_tidy)
    return Chain(tuple(placements), tuple(bodies), gravity, robot.parameters, sp.ImmutableMatrix(tool), tuple(frames),
                 tuple(robot.parents))


def _joint_origin(link, previous: sp.Matrix, subs) -> tuple:
    # a URDF-style joint: the link frame is placed by (R, xyz) and then moved about or along the
    # axis; the joint frame is the link frame turned by Q (axis = Q z), so the link frame is the
    # joint frame followed by Q^T, which starts the next placement (as `to_dh` does for DH rows)
    fixed = sp.eye(4)
    fixed[:3, :3] = sp.Matrix(link.origin.rotation)
    fixed[:3, 3] = sp.Matrix(link.origin.xyz).xreplace(subs)
    start = (previous * fixed).applyfunc(_tidy)
    placement, q = Placement(link.joint, link.q, sp.S.One, sp.ImmutableMatrix(start[:3, :3]),
                             sp.ImmutableMatrix(start[:3, 3]), sp.S.Zero, sp.ImmutableMatrix(link.origin.axis)).along_z()
    to_frame = sp.eye(4)
    to_frame[:3, :3] = q.T
    return placement, to_frame


def _standard_row(link, previous: sp.Matrix, subs) -> tuple:
    # A = Rz(theta) Tz(d) Tx(a) Rx(alpha) = [Tz(d_const) Rz(theta_const)] joint [Tx(a) Rx(alpha)]:
    # the joint frame is DH frame i-1 moved along and about z; `previous` is the part of the last
    # row that follows its joint (or the base transform), which becomes this placement's start
    theta, d, a, alpha = (sp.sympify(x).xreplace(subs) for x in (link.theta, link.d, link.a, link.alpha))
    gain = folded(sp.diff(link.joint_slot, link.q).xreplace(subs))
    ca, sa = constant_cos_sin(alpha)
    to_dh = sp.eye(4)
    to_dh[:3, :3] = rot_x(ca, sa)
    to_dh[0, 3] = folded(a)
    fixed = sp.eye(4)
    if link.joint == REVOLUTE:
        offset = sp.expand(theta.xreplace({link.q: 0}))  # kept exact: its cos and sin are folded
        constant_cos_sin(offset)  # a parameter offset is not customizable
        fixed[2, 3] = folded(d)
    else:
        offset = sp.S.Zero
        ct, st = constant_cos_sin(theta)
        fixed[:3, :3] = rot_z(ct, st)
        fixed[2, 3] = folded(d.xreplace({link.q: 0}))
    start = (previous * fixed).applyfunc(_tidy)
    placement = Placement(link.joint, link.q, gain, sp.ImmutableMatrix(start[:3, :3]), sp.ImmutableMatrix(start[:3, 3]),
                          offset)
    return placement, to_dh


def _body(link, to_frame: sp.Matrix, subs) -> Body:
    # frame i (DH or the link's) = joint frame i * to_frame: c_joint = E c + t, I_joint = E I E^T
    e, t = to_frame[:3, :3], to_frame[:3, 3]
    c = sp.Matrix(link.com).xreplace(subs)
    inertia = link.inertia_matrix.xreplace(subs)
    m, fv, fc, ia = (folded(sp.sympify(x).xreplace(subs)) for x in (link.m, link.fv, link.fc, link.Ia))
    return Body(m, sp.ImmutableMatrix((e * c + t).applyfunc(_tidy)),
                sp.ImmutableMatrix((e * inertia * e.T).applyfunc(_tidy)), fv, fc, ia)


def is_right_angled(c: Chain) -> bool:
    """True when every constant rotation and the cos and sin of every joint offset are exact
    rationals (right angles): the chains on which the expanded derivation is still quick."""
    return all(not any(e.atoms(sp.Float) for e in p.rotation)
               and all(x.is_Rational for x in constant_cos_sin(p.offset)) for p in c.placements)


__all__ = ["Body", "Chain", "NotCustomizable", "Placement", "chain", "constant_cos_sin", "folded", "is_right_angled",
           "PRISMATIC", "REVOLUTE"]
