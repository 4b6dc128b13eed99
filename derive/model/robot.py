"""Robots as data: a serial chain of links, each placed by a standard Denavit-Hartenberg row or by
a generic joint origin (a URDF joint: constant pose, then motion about or along an axis), with its
joint and its inertial parameters.

The model holds constants only (symbols or numbers); algorithms live in the other modules. Every
check raises `ModelError` naming the link and the field, so a bad description never reaches the
derivation.
"""
from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from derive.model.inertia import INERTIA_FIELDS

REVOLUTE = "R"
PRISMATIC = "P"

# The per-link parameters, in the order of the contract's flat parameter vector.
LINK_FIELDS = ("m", "cx", "cy", "cz", *INERTIA_FIELDS, "fv", "fc", "Ia")


class ModelError(ValueError):
    """A robot description or a parameter set that is not a physical serial robot."""


@dataclass(frozen=True)
class JointOrigin:
    """Where a joint sits when it is not a DH row (a URDF joint): the constant pose of the link's
    frame at q = 0 in the previous link's frame (`rotation`, 3x3 numbers, and `xyz`), and the joint
    `axis` there, a unit vector of numbers; the joint turns about it, or slides along it, by q.
    `name` and `frame` are the joint's and the link's names in the source; `merged` lists the
    links lumped rigidly into this one; `rpy` (roll, pitch, yaw) is the rotation as written, for
    the document, when the pose is a single joint's origin."""

    rotation: sp.ImmutableMatrix
    xyz: sp.ImmutableMatrix
    axis: sp.ImmutableMatrix
    name: str = ""
    frame: str = ""
    rpy: tuple = ()
    merged: tuple = ()


@dataclass(frozen=True)
class Link:
    """One link of a serial chain: its placement, joint and inertial data.

    A DH link (`origin` None) is a standard DH row: the joint variable `q` must appear in `theta`
    (revolute) or `d` (prismatic), affinely and with a constant non-zero coefficient (e.g.
    ``d = -q3``); the other DH entries are constants; frame i is DH frame i. A generic link has
    `origin` (a JointOrigin) and no DH entries (all None); frame i is then the link's own frame.
    `com` is the centre of mass in frame i; `inertia` is (Ixx, Ixy, Ixz, Iyy, Iyz, Izz) about the
    centre of mass in frame-i axes. `fv`, `fc`, `Ia` are viscous and Coulomb friction and armature
    of the joint, all in the joint variable's units. `limits` is the joint's range (lower, upper) of
    q, floats with lower <= upper, where the source gives one (a URDF's <limit>), else None (no
    limit: a DH row of a TOML description, a continuous joint); only the numeric inverse
    kinematics reads it.
    """

    joint: str
    q: sp.Symbol
    theta: sp.Expr | None
    d: sp.Expr | None
    a: sp.Expr | None
    alpha: sp.Expr | None
    m: sp.Expr
    com: tuple
    inertia: tuple
    fv: sp.Expr = sp.S.Zero
    fc: sp.Expr = sp.S.Zero
    Ia: sp.Expr = sp.S.Zero
    origin: JointOrigin | None = None
    limits: tuple | None = None

    @property
    def is_dh(self) -> bool:
        """True for a DH row, False for a generic joint origin."""
        return self.origin is None

    @property
    def joint_slot(self) -> sp.Expr:
        """The DH entry the joint variable drives: theta for a revolute joint, d for a prismatic one
        (for a generic link, the joint variable itself)."""
        if not self.is_dh:
            return self.q
        return self.theta if self.joint == REVOLUTE else self.d

    @property
    def joint_gain(self) -> sp.Expr:
        """d(joint slot)/dq: the sign (or ratio) between the joint variable and the DH entry."""
        return sp.diff(self.joint_slot, self.q)

    @property
    def inertia_matrix(self) -> sp.Matrix:
        """The 3x3 inertia tensor about the centre of mass, in frame-i axes."""
        ixx, ixy, ixz, iyy, iyz, izz = self.inertia
        return sp.Matrix([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])

    def values(self) -> dict:
        """The link's parameters by field name (LINK_FIELDS)."""
        return dict(zip(LINK_FIELDS, (self.m, *self.com, *self.inertia, self.fv, self.fc, self.Ia)))


@dataclass(frozen=True)
class Robot:
    """A serial robot: its links from base to tool, the base-frame gravity vector and the ordered
    parameter symbols that the generated code takes as one flat vector. `base` is the constant
    pose of DH frame 0 in the base frame (identity unless a modified-DH description put its first
    row there, see derive.readers.toml). `tool` is the constant pose of the tool frame in the last
    link's frame (identity for DH robots, whose tool frame is DH frame n); `base_frame` and
    `tool_frame` name the two frames in the source, where it names them (a URDF's links).

    A kinematic tree (derive.readers.urdf with `tree`) has `parents`: parents[i] is the 0-based
    index of link i's parent link, -1 for a link on the base; every parent comes before its
    children (Pinocchio's depth-first numbering: its lambda(i) is parents[i] + 1, 0 the universe),
    and each link's joint origin is placed in its parent link's frame. Empty for a serial chain,
    where link i's parent is link i-1. A floating base (Pinocchio's free-flyer) has `base_inertial`,
    the base body's (m, com, inertia about the com) in the base frame; empty for a fixed base.
    A tree's `frames` are the named frames its generated code places (Pinocchio's frames): each
    (name, link, pose), the pose a constant 4x4 transform in link `link`'s frame (-1: the base's);
    by default every leaf link of the URDF, rigidly attached to its moving link (the feet)."""

    name: str
    links: tuple
    gravity: tuple
    parameters: tuple
    base: sp.ImmutableMatrix = sp.ImmutableMatrix(sp.eye(4))
    tool: sp.ImmutableMatrix = sp.ImmutableMatrix(sp.eye(4))
    base_frame: str = ""
    tool_frame: str = ""
    parents: tuple = ()
    base_inertial: tuple = ()
    frames: tuple = ()

    def __post_init__(self):
        _check_robot(self)
        _check_tree(self)

    @property
    def is_tree(self) -> bool:
        """True for a kinematic tree or a floating base (derive.algorithms.tree), False for a
        serial chain on a fixed base."""
        return bool(self.parents) or self.floating

    @property
    def floating(self) -> bool:
        """True when the base is a free body (Pinocchio's free-flyer)."""
        return bool(self.base_inertial)

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.links)

    @property
    def nq(self) -> int:
        """Entries of the configuration q: the joints, and on a floating base the base's position
        and unit quaternion (7) before them."""
        return self.n + (7 if self.floating else 0)

    @property
    def nv(self) -> int:
        """Entries of the velocity v (and of the acceleration and the generalized forces): the
        joints, and on a floating base the base's linear and angular velocity (6) before them."""
        return self.n + (6 if self.floating else 0)

    @property
    def q(self) -> tuple:
        """Joint variables, base to tool."""
        return tuple(link.q for link in self.links)

    @property
    def qd(self) -> tuple:
        """Joint velocities (symbols ``qd_<name>``)."""
        return tuple(sp.Symbol(f"{q.name}_d", real=True) for q in self.q)

    @property
    def qdd(self) -> tuple:
        """Joint accelerations (symbols ``qdd_<name>``)."""
        return tuple(sp.Symbol(f"{q.name}_dd", real=True) for q in self.q)

    @property
    def is_dh(self) -> bool:
        """True when every link is a DH row (the expanded derivation's chains)."""
        return all(link.is_dh for link in self.links)

    @property
    def parameter_names(self) -> tuple:
        """Names of the parameter vector's entries, in order."""
        return tuple(p.name for p in self.parameters)


def expression(value, where: str) -> sp.Expr:
    """A model entry as a sympy expression. Strings are refused: a model is built from numbers and
    sympy objects, never by evaluating text (description files have their own grammar)."""
    if isinstance(value, str):
        raise ModelError(f"{where}: must be a number or a sympy expression, not the string {value!r}")
    try:
        return sp.sympify(value, strict=True)
    except (sp.SympifyError, TypeError):
        raise ModelError(f"{where}: must be a number or a sympy expression, got {type(value).__name__}") from None


def _check_robot(robot: Robot) -> None:
    if not robot.links:
        raise ModelError(f"robot {robot.name!r}: no links")
    if len(robot.gravity) != 3:
        raise ModelError(f"robot {robot.name!r}: gravity must have 3 entries, got {len(robot.gravity)}")
    names = [p.name for p in robot.parameters]
    duplicated = sorted({n for n in names if names.count(n) > 1})
    if duplicated:
        raise ModelError(f"robot {robot.name!r}: duplicated parameter(s) {', '.join(duplicated)}")
    for i, link in enumerate(robot.links, start=1):
        if not isinstance(link.q, sp.Symbol):
            raise ModelError(f"link {i}.q: the joint variable must be a sympy Symbol, got {link.q!r}")
    joint_vars = {link.q for link in robot.links}
    if len(joint_vars) != robot.n:
        raise ModelError(f"robot {robot.name!r}: two links share a joint variable")
    known = set(robot.parameters)
    for i, link in enumerate(robot.links, start=1):
        _check_link(i, link, joint_vars, known)
    for k, gk in enumerate(robot.gravity):
        _check_constant(f"gravity[{k}]", gk, known)


def _check_tree(robot: Robot) -> None:
    # parents before children, one entry per link; a floating base's body is physical
    if robot.parents and len(robot.parents) != robot.n:
        raise ModelError(f"robot {robot.name!r}: {len(robot.parents)} parents for {robot.n} links")
    for i, parent in enumerate(robot.parents):
        if not isinstance(parent, int) or not -1 <= parent < i:
            raise ModelError(f"robot {robot.name!r}: link {i + 1}: parent {parent!r} is not an earlier link or -1")
    if robot.base_inertial:
        m, com, inertia = robot.base_inertial
        if len(com) != 3:
            raise ModelError(f"robot {robot.name!r}: base com must have 3 entries")
        check_inertial("base", float(m), [float(v) for v in inertia])


def _check_link(i: int, link: Link, joint_vars: set, known: set) -> None:
    where = f"link {i}"
    if link.joint not in (REVOLUTE, PRISMATIC):
        raise ModelError(f"{where}: unknown joint type {link.joint!r} (use 'R' or 'P')")
    if len(link.com) != 3:
        raise ModelError(f"{where}: com must have 3 entries, got {len(link.com)}")
    if len(link.inertia) != 6:
        raise ModelError(f"{where}: inertia must have 6 entries {INERTIA_FIELDS}, got {len(link.inertia)}")
    if link.is_dh:
        _check_dh_row(where, link, known)
    else:
        _check_origin(where, link, known)
    for field, value in link.values().items():
        _check_constant(f"{where}.{field}", expression(value, f"{where}.{field}"), known)
    if all(sp.sympify(v).is_number for v in (link.m, *link.inertia)):
        check_inertial(where, float(link.m), [float(v) for v in link.inertia])
    for field in ("fv", "fc", "Ia"):
        value = sp.sympify(getattr(link, field))
        if value.is_number and float(value) < 0:
            raise ModelError(f"{where}.{field}: friction and armature cannot be negative, got {value}")
    if link.limits is not None:
        _check_limits(where, link.limits)


def _check_limits(where: str, limits) -> None:
    # a range of q: two finite floats, lower <= upper (a zero-width range holds the joint still)
    if len(limits) != 2 or not all(isinstance(v, float) and math.isfinite(v) for v in limits):
        raise ModelError(f"{where}.limits: must be two finite floats (lower, upper), got {limits!r}")
    if limits[0] > limits[1]:
        raise ModelError(f"{where}.limits: lower {limits[0]!r} is above upper {limits[1]!r}")


def _check_dh_row(where: str, link: Link, known: set) -> None:
    slot_name = "theta" if link.joint == REVOLUTE else "d"
    for field in ("theta", "d", "a", "alpha"):
        value = expression(getattr(link, field), f"{where}.{field}")
        if field == slot_name:
            _check_joint_slot(where, field, value, link.q, known)
        else:
            _check_constant(f"{where}.{field}", value, known)


def _check_origin(where: str, link: Link, known: set) -> None:
    # a generic joint: no DH entries, a numeric rotation and unit axis, constant xyz
    origin = link.origin
    if not isinstance(origin, JointOrigin):
        raise ModelError(f"{where}.origin: must be a JointOrigin, got {type(origin).__name__}")
    dh = [f for f in ("theta", "d", "a", "alpha") if getattr(link, f) is not None]
    if dh:
        raise ModelError(f"{where}: a link placed by a joint origin has no DH entries, got {', '.join(dh)}")
    rotation, axis = sp.Matrix(origin.rotation), sp.Matrix(origin.axis)
    if rotation.shape != (3, 3) or axis.shape != (3, 1) or sp.Matrix(origin.xyz).shape != (3, 1):
        raise ModelError(f"{where}.origin: rotation must be 3x3, xyz and axis 3-vectors")
    if not all(e.is_number for e in (*rotation, *axis)):
        raise ModelError(f"{where}.origin: rotation and axis must be numbers")
    r = [[float(e) for e in rotation.row(k)] for k in range(3)]
    gram = [[sum(r[k][i] * r[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    if any(abs(gram[i][j] - (i == j)) > 1e-9 for i in range(3) for j in range(3)):
        raise ModelError(f"{where}.origin: rotation is not orthonormal")
    if abs(sum(float(e) ** 2 for e in axis) - 1) > 1e-9:
        raise ModelError(f"{where}.origin: axis must be a unit vector, got {tuple(axis)}")
    for k, value in enumerate(origin.xyz):
        _check_constant(f"{where}.origin.xyz[{k}]", value, known)


def _check_joint_slot(where, field, value, q, known) -> None:
    if q not in value.free_symbols:
        kind = "revolute joint turns about z by theta" if field == "theta" else "prismatic joint slides along z by d"
        raise ModelError(f"{where}.{field}: the joint variable is missing: a {kind}, so {field} must contain it "
                         f"(q in a description file, e.g. {field} = \"q\"), got {value}")
    gain = sp.diff(value, q)
    if gain == 0 or not gain.is_number or sp.diff(gain, q) != 0:
        raise ModelError(f"{where}.{field}: must be affine in the joint variable {q} with a constant "
                         f"non-zero coefficient, got {value}")
    _check_constant(f"{where}.{field}", value - gain * q, known)


def _check_constant(where: str, value, known: set) -> None:
    value = expression(value, where)
    stray = value.free_symbols - known
    if stray:
        names = ", ".join(sorted(s.name for s in stray))
        raise ModelError(f"{where}: uses {names}, which is neither a parameter nor this joint's variable")
    if value.is_number and not (value.is_real and math.isfinite(float(value))):
        raise ModelError(f"{where}: not a finite real number ({value})")


def check_inertial(where: str, mass: float, inertia: Sequence[float], rtol: float = 1e-12) -> None:
    """Reject a mass or inertia tensor that no rigid body has.

    The mass must be finite and positive, or zero together with the whole tensor (a massless link,
    such as a frame between two joints); the tensor (Ixx, Ixy, Ixz, Iyy, Iyz, Izz) about the centre
    of mass must be positive semi-definite with principal moments obeying the triangle inequality
    (each at most the sum of the other two), which holds for every real mass distribution.
    """
    if len(inertia) != 6:
        raise ModelError(f"{where}: inertia must have 6 entries {INERTIA_FIELDS}, got {len(inertia)}")
    values = [mass, *inertia]
    if not all(math.isfinite(v) for v in values):
        raise ModelError(f"{where}.inertia: mass and inertia must be finite, got m={mass}, inertia={tuple(inertia)}")
    defect = inertial_defect(mass, inertia, rtol)
    if defect is not None:
        raise ModelError(f"{where}.{defect[0]}: {defect[1]}")


def inertial_defect(mass: float, inertia: Sequence[float], rtol: float = 1e-12) -> tuple | None:
    """(field, reason) of what makes finite (mass, inertia) no rigid body's, as `check_inertial`
    judges it ("m" for the mass, "inertia" for the tensor), or None for a physical one."""
    if mass == 0 and not any(inertia):
        return None  # a massless link: nothing to check
    if mass <= 0:
        return "m", f"mass must be positive, got {mass}" + (" (a massless link has no inertia either)"
                                                             if mass == 0 else "")
    principal = _symmetric_eigenvalues(_tensor(inertia))
    # relative slack, as in the generated checks: a tiny body is judged like a scaled-up one
    scale = max(abs(v) for v in principal)
    shown = tuple(round(v, 12) for v in principal)
    if min(principal) < -rtol * scale:
        return "inertia", f"inertia tensor is not positive semi-definite (principal moments {shown})"
    a, b, c = principal
    if c > a + b + rtol * scale:
        return "inertia", (f"principal moments {shown} violate the triangle inequality (largest exceeds the sum "
                           f"of the other two)")
    return None


# the three triangle inequalities of principal moments (a, b, c) as rows of A x >= 0; they imply
# that every moment is non-negative, so they are the whole cone of physical principal moments
_TRIANGLE = ((1, 1, -1), (1, -1, 1), (-1, 1, 1))


def nearest_physical_inertia(inertia: Sequence[float]) -> tuple:
    """(inertia, distance): the physical inertia tensor (Ixx, Ixy, Ixz, Iyy, Iyz, Izz) nearest to
    `inertia` in the Frobenius norm, and that norm of the change. The principal axes are kept and
    the principal moments projected onto the cone of the triangle inequalities (nearest in the
    Frobenius norm because the constraint depends on the eigenvalues only): a negative moment
    becomes 0 and a largest moment beyond the sum of the others is shared out minimally."""
    moments, axes = np.linalg.eigh(np.array(_tensor(inertia), dtype=float))
    projected = _projected_on_triangle_cone(moments)
    tensor = axes @ np.diag(projected) @ axes.T
    entries = tuple(float(tensor[r, c]) for r, c in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)))
    return entries, float(np.linalg.norm(projected - moments))


def _projected_on_triangle_cone(x):
    # the projection onto the polyhedral cone {A x >= 0} lies on one of its faces: try every set of
    # active rows (8), keep the feasible projections and take the nearest
    a = np.array(_TRIANGLE, dtype=float)
    best = None
    for k in range(4):
        for rows in itertools.combinations(range(3), k):
            sub = a[list(rows)]
            y = x - sub.T @ np.linalg.solve(sub @ sub.T, sub @ x) if rows else x.copy()
            if np.all(a @ y >= -1e-15 * max(1.0, float(np.abs(x).max()))) and (
                    best is None or np.linalg.norm(y - x) < np.linalg.norm(best - x)):
                best = y
    return np.maximum(best, 0.0)  # roundoff may leave -1e-30 where the projection is 0


def _tensor(inertia: Sequence[float]) -> list:
    ixx, ixy, ixz, iyy, iyz, izz = inertia
    return [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]


def _symmetric_eigenvalues(tensor) -> list:
    # numpy is a runtime dependency anyway; imported here to keep the model importable without it
    return sorted(np.linalg.eigvalsh(np.array(tensor, dtype=float)).tolist())


def check_parameters(robot: Robot, values: Mapping[str, float]) -> None:
    """Check a numeric parameter set for `robot`: every name present and known, every value finite,
    every link's mass and inertia physical. Raises ModelError naming the offending entry."""
    names = robot.parameter_names
    missing = [n for n in names if n not in values]
    unknown = sorted(set(values) - set(names))
    if missing:
        raise ModelError(f"missing parameter(s): {', '.join(missing)}")
    if unknown:
        raise ModelError(f"unknown parameter(s): {', '.join(unknown)}")
    numbers = {}
    for n in names:
        try:
            numbers[n] = float(values[n])
        except (TypeError, ValueError):
            raise ModelError(f"parameter {n} must be a number, got {values[n]!r}") from None
    bad = [n for n in names if not math.isfinite(numbers[n])]
    if bad:
        raise ModelError(f"non-finite parameter(s): {', '.join(bad)}")
    subs = {p: numbers[p.name] for p in robot.parameters}
    for i, link in enumerate(robot.links, start=1):
        mass = float(sp.sympify(link.m).xreplace(subs))
        inertia = [float(sp.sympify(v).xreplace(subs)) for v in link.inertia]
        check_inertial(f"link {i}", mass, inertia)
        for field in ("fv", "fc", "Ia"):
            if float(sp.sympify(getattr(link, field)).xreplace(subs)) < 0:
                raise ModelError(f"link {i}.{field}: friction and armature cannot be negative")


def link_symbols(i: int) -> dict:
    """The 13 symbolic per-link parameters of link i, by field name (``m1``, ``cx1``, ..., ``Ia1``)."""
    return {field: sp.Symbol(f"{field}{i}", real=True) for field in LINK_FIELDS}


def symbolic_link(i: int, joint: str, q: sp.Symbol, theta: sp.Expr, d: sp.Expr, a: sp.Expr, alpha: sp.Expr) -> Link:
    """A link whose inertial, friction and armature parameters are all free symbols."""
    s = link_symbols(i)
    return Link(joint=joint, q=q, theta=sp.sympify(theta), d=sp.sympify(d), a=sp.sympify(a),
                alpha=sp.sympify(alpha), m=s["m"], com=(s["cx"], s["cy"], s["cz"]),
                inertia=tuple(s[f] for f in INERTIA_FIELDS), fv=s["fv"], fc=s["fc"], Ia=s["Ia"])
