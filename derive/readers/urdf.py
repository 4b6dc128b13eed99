"""URDF robot descriptions: one serial chain of a URDF's kinematic tree, turned into a
`derive.model.Robot` of generic links (each placed by a `JointOrigin`).

The chain runs from a base link (default: the tree's root) to a tip link (default: the one leaf
body). Fixed joints, and the joints the caller locks (held at 0), are rigid: the links they attach
are lumped into the moving link above them (mass, centre of mass and inertia by the parallel-axis
theorem), as Pinocchio's URDF reader and `buildReducedModel` do. Link i is the child link of the
i-th moving joint from the base, its frame that link's frame; the joint variable turns about (or
slides along) the URDF axis. A revolute or prismatic joint's `<limit lower upper>` (where either
bound is written; a missing one is 0, as the URDF specification has it) is its link's `limits`, the
range the numeric inverse kinematics keeps to; a continuous joint has none.

The file is input from anyone. It is parsed with pyexpat into a small element tree: a DTD or any
entity declaration is refused (no "billion laughs", no external entity), and so are files over
MAX_URDF_BYTES and documents over MAX_ELEMENTS elements. No referenced file (mesh, package://) is
ever opened and nothing is evaluated: numbers are read by a strict grammar as the exact rationals
of their text (1.570796325 stays 1.570796325, it is not snapped to pi/2); any number that reads as
a finite double is accepted (2.40741e-35 is a number). Every constant of the
model is then folded as `derive.model.frames.folded` does: exact where rational, else the correctly
rounded double; a rotation entry within the double's unit roundoff (2^-53) of 0 or +-1 is that
number (`_rotation_entry`), which changes no double result by more than about one rounding.
Every error is a ModelError naming the file, the line, the joint or link, the field.

Inertial data is judged only where it enters the derivation: the moving links of the chain and the
links lumped into them (`_judged`); the fixed base's own links and branches the chain does not
carry are never read for dynamics. Real files carry placeholder inertias on sensors and cameras, so
a lumped link's non-physical data is let through and reported (a `Repair`): clamped to the nearest
physical inertia when that is within CLAMP_RTOL of the body it enters, else kept as written;
`strict` refuses it instead. A moving link's own non-physical data is refused unless `repair`,
which clamps every non-physical inertia that enters (and drops a link whose mass is not positive).
"""
from __future__ import annotations

import difflib
import hashlib
import math
import os
import re
import shlex
import stat
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from xml.parsers import expat

import numpy as np
import sympy as sp

from derive import naming
from derive.ir import Assumption, Description, Repair
from derive.model import (
    PRISMATIC,
    REVOLUTE,
    JointOrigin,
    Link,
    ModelError,
    Robot,
    check_inertial,
    inertial_defect,
    nearest_physical_inertia,
)
from derive.model.frames import folded
from derive.model.inertia import INERTIA_ENTRIES, about_origin
from derive.readers.toml import MAX_LINKS, MAX_TEXT, free_joint

# Limits: each far beyond a real robot (example-robot-data's largest URDFs have a few hundred links
# and a few thousand elements), so that no file makes the reader hang or exhaust memory.
MAX_URDF_BYTES = 2 << 20   # a URDF file
MAX_ELEMENTS = 100_000     # XML elements of one file
MAX_TREE = 1000            # <link> and <joint> elements, each (each costs a few ms of exact arithmetic)
MAX_NAME = 256             # characters of a link's or joint's name
MAX_NUMBER = 64            # characters of one number as written
MAX_FRAMES = 32            # named frames of a tree (--frame), each a pose and two 6 x NV Jacobians

# decimal or scientific notation; the exponent's digits are bounded so that no 10**n is ever huge
_NUMBER = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]{1,3})?")
_MOVING = {"revolute": REVOLUTE, "continuous": REVOLUTE, "prismatic": PRISMATIC}
_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
_INERTIA_ATTRIBUTES = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
_DIGITS = 60  # working precision of composed constants, well past the 40 digits `folded` rounds from
# A lumped link's non-physical inertia is clamped by default when the change (Frobenius norm) is at
# most this fraction of the largest principal moment of the body it is lumped into: then the chain's
# dynamics move by no more than that fraction (Tiago's antennas: 3.5e-08 kg m^2 on a mobile base)
CLAMP_RTOL = 1e-6


# ---------------------------------------------------------------------------- XML

@dataclass
class _Element:
    """One XML element: its tag, attributes, child elements and the line it starts on."""

    tag: str
    attrs: dict
    line: int
    children: list = field(default_factory=list)

    def all(self, tag: str) -> list:
        """The child elements of this tag, in document order."""
        return [c for c in self.children if c.tag == tag]


def _read_bytes(path: Path) -> bytes:
    # the size is looked at before anything is read, and the read itself is bounded (the file may
    # grow between the two); a FIFO or device would block or never end, so only regular files
    try:
        info = path.stat()
        if not stat.S_ISREG(info.st_mode):
            raise ModelError(f"{path}: not a regular file")
        if info.st_size > MAX_URDF_BYTES:
            raise ModelError(f"{path}: {info.st_size} bytes; a URDF file may have at most {MAX_URDF_BYTES}")
        with open(path, "rb") as f:
            data = f.read(MAX_URDF_BYTES + 1)
    except OSError as err:
        raise ModelError(f"{path}: {err.strerror or err}") from None
    if len(data) > MAX_URDF_BYTES:
        raise ModelError(f"{path}: larger than {MAX_URDF_BYTES} bytes")
    return data


def _parse_xml(data: bytes, where: str) -> _Element:
    """The document's element tree; DTDs and entity declarations are refused while parsing."""
    parser = expat.ParserCreate()
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    stack: list[_Element] = []
    roots: list[_Element] = []

    def refuse(what):
        def handler(*_args):
            raise ModelError(f"{where}: line {parser.CurrentLineNumber}: {what} is not accepted in a URDF "
                             f"(entities can expand without bound or read other files)")
        return handler

    count = 0

    def start(tag, attrs):
        nonlocal count
        count += 1
        if count > MAX_ELEMENTS:
            raise ModelError(f"{where}: line {parser.CurrentLineNumber}: more than {MAX_ELEMENTS} XML elements")
        element = _Element(tag, attrs, parser.CurrentLineNumber)
        (stack[-1].children if stack else roots).append(element)
        stack.append(element)

    parser.StartDoctypeDeclHandler = refuse("a document type declaration (DTD)")
    parser.EntityDeclHandler = refuse("an entity declaration")
    parser.ExternalEntityRefHandler = refuse("an external entity reference")
    parser.StartElementHandler = start
    parser.EndElementHandler = lambda _tag: stack.pop()
    try:
        parser.Parse(data, True)
    except expat.ExpatError as err:
        raise ModelError(f"{where}: line {err.lineno}: {expat.ErrorString(err.code)}") from None
    except RecursionError:
        raise ModelError(f"{where}: the XML is nested too deeply") from None
    if roots[0].tag != "robot":
        raise ModelError(f"{where}: line {roots[0].line}: the root element is <{_shown(roots[0].tag)}>, not <robot>")
    return roots[0]


def _shown(text: str) -> str:
    # a name from the file as a message shows it: bounded, quotes and control characters escaped
    text = text if len(text) <= 80 else text[:77] + "..."
    return repr(text)[1:-1]


# ---------------------------------------------------------------------------- numbers

def _number(text: str, where: str) -> sp.Rational:
    """The exact rational of a number as written; anything else (nan, inf, 0x10, 1/2) is refused,
    and so is a number beyond the largest double (1e999). The TOML grammar's bounds are not applied:
    they keep an expression grammar's results small, while a URDF number is a float as written."""
    if len(text) > MAX_NUMBER or not _NUMBER.fullmatch(text):
        raise ModelError(f"{where}: {_shown(text)} is not a number (decimal or scientific notation)")
    value = sp.Rational(text)
    if not math.isfinite(float(value)):
        raise ModelError(f"{where}: the number {text} is beyond the range of a double (about 1.8e308)")
    return value


def _numbers(element: _Element | None, attribute: str, where: str, default: tuple, count: int = 3) -> tuple:
    """The `count` numbers of a space-separated attribute (`default` where it is absent)."""
    if element is None or attribute not in element.attrs:
        return tuple(sp.Rational(v) for v in default)
    where = f"{where} (line {element.line}) <{element.tag} {attribute}>"
    words = element.attrs[attribute].split()
    if len(words) != count:
        raise ModelError(f"{where}: needs exactly {count} numbers, got {_shown(element.attrs[attribute])}")
    return tuple(_number(w, where) for w in words)


def _scalar(element: _Element, attribute: str, where: str, default: int | None = None) -> sp.Rational:
    # one number; a missing attribute takes `default`, or is refused when there is none
    if attribute not in element.attrs:
        if default is None:
            raise ModelError(f"{where} (line {element.line}) <{element.tag}>: missing attribute {attribute!r}")
        return sp.Rational(default)
    return _numbers(element, attribute, where, (), count=1)[0]


# ---------------------------------------------------------------------------- poses

@dataclass(frozen=True)
class _Pose:
    """A rigid transform x_parent = R x + p. Every entry is an exact rational (lengths as written,
    the cos and sin of a zero angle) or a Float of _DIGITS digits (the cos and sin of any other
    angle, and what they make when composed): arithmetic on numbers, never on growing symbolic
    products, so that long fixed chains stay cheap; `_folded` rounds each entry once, at the end."""

    R: sp.Matrix
    p: sp.Matrix

    @staticmethod
    def identity() -> _Pose:
        """The identity transform."""
        return _Pose(sp.eye(3), sp.zeros(3, 1))

    def is_identity(self) -> bool:
        """Whether this is exactly the identity."""
        return self.R == sp.eye(3) and self.p == sp.zeros(3, 1)

    def __mul__(self, other: _Pose) -> _Pose:
        if self.is_identity():
            return other
        if other.is_identity():
            return self
        return _Pose(self.R * other.R, self.R * other.p + self.p)


def _evaluated(value) -> sp.Expr:
    """An exact constant as a rational where it is one, else as a Float of _DIGITS digits."""
    value = sp.sympify(value)
    return value if value.is_Rational or value.is_Float else sp.Float(sp.N(value, _DIGITS), _DIGITS)


def _folded(value) -> sp.Expr:
    """A constant as the model holds it, as `placement.folded` makes it: a rational stays exact,
    any other value (here already evaluated to _DIGITS digits) becomes the nearest double."""
    value = sp.sympify(value)
    if value.is_Float:
        return sp.Float(float(value))
    return folded(value)


UNIT_ROUNDOFF = 2.0 ** -53  # a rotation entry this close to 0 or +-1 is that number (see _rotation_entry)


def _rotation_entry(value) -> sp.Expr:
    """A rotation entry as the model holds it: folded (`_folded`), and exactly 0, 1 or -1 when it is
    within the double's unit roundoff of one. Multiplying by such an entry moves no double result
    by more than about one rounding, and it makes the rotations written as the double nearest pi/2
    (1.5707963267948966, whose cosine is 6.1e-17) the exact right angles they stand for, with
    their sparse code. Anything larger is kept: UR's 1.57079632679 leaves 4.9e-12."""
    value = _folded(value)
    if value.is_Float:
        for exact in (0, 1, -1):
            if abs(float(value) - exact) <= UNIT_ROUNDOFF:
                return sp.Integer(exact)
    return value


def rpy_matrix(roll, pitch, yaw) -> sp.Matrix:
    """URDF's fixed-axis roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll), its cos and sin
    evaluated (see _Pose)."""
    (cr, sr), (cp, sp_), (cy, sy) = ((_evaluated(sp.cos(a)), _evaluated(sp.sin(a))) for a in (roll, pitch, yaw))
    rz = sp.Matrix([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = sp.Matrix([[cp, 0, sp_], [0, 1, 0], [-sp_, 0, cp]])
    rx = sp.Matrix([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz * ry * rx


def _origin(parent: _Element, where: str) -> tuple:
    # (pose, rpy as written) of an element's <origin>; both default to zeros
    origin = _single(parent, "origin", where)
    xyz = _numbers(origin, "xyz", where, (0, 0, 0))
    rpy = _numbers(origin, "rpy", where, (0, 0, 0))
    return _Pose(rpy_matrix(*rpy), sp.Matrix(xyz)), rpy


def _single(parent: _Element, tag: str, where: str) -> _Element | None:
    found = parent.all(tag)
    if len(found) > 1:
        raise ModelError(f"{where}: two <{tag}> elements (lines {found[0].line} and {found[1].line})")
    return found[0] if found else None


# ---------------------------------------------------------------------------- the tree

@dataclass(frozen=True)
class _Inertial:
    """A URDF link's own <inertial>: mass, centre of mass in the link frame, the tensor as written
    (Ixx, Ixy, Ixz, Iyy, Iyz, Izz about the centre of mass, in the axes `rotation` turns into the
    link frame's) and `where`, how messages name it."""

    m: sp.Rational
    com: sp.Matrix
    rotation: sp.Matrix
    written: tuple
    where: str

    @property
    def inertia(self) -> sp.Matrix:
        """The inertia about the centre of mass in link-frame axes: I_link = R I R^T."""
        ixx, ixy, ixz, iyy, iyz, izz = self.written
        tensor = sp.Matrix([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        return tensor if self.rotation == sp.eye(3) else self.rotation * tensor * self.rotation.T

    def is_massless(self) -> bool:
        """No mass and no inertia: nothing to lump."""
        return self.m == 0 and not any(self.written)

    def defect(self) -> tuple | None:
        """(field, reason) of what makes the data no rigid body's (model.inertial_defect), or None."""
        return inertial_defect(float(self.m), [float(v) for v in self.written])


@dataclass(frozen=True)
class _Link:
    name: str
    line: int
    inertial: _Inertial | None


@dataclass(frozen=True)
class _Joint:
    name: str
    type: str
    line: int
    parent: str
    child: str
    origin: _Pose
    rpy: tuple
    axis: tuple
    damping: sp.Rational
    friction: sp.Rational
    mimic: bool
    limits: tuple | None = None

    @property
    def where(self) -> str:
        """How a message names this joint."""
        return f"line {self.line}: joint '{_shown(self.name)}'"


@dataclass
class _Tree:
    """A URDF's kinematic tree: links and joints by name, each link's parent joint and child joints."""

    where: str
    links: dict
    joints: dict
    parent_of: dict = field(default_factory=dict)      # link name -> the joint whose child it is
    children_of: dict = field(default_factory=dict)    # link name -> its child joints, in document order

    def subtree(self, link: str) -> list:
        """The links below `link` (itself first), depth first, children in document order."""
        out, todo = [], [link]
        while todo:
            name = todo.pop()
            out.append(name)
            todo.extend(reversed([j.child for j in self.children_of[name]]))
        return out

    def path(self, base: str, tip: str) -> list:
        """The joints from `base` down to `tip` (tip below base)."""
        joints = []
        while tip != base:
            joint = self.parent_of[tip]
            joints.append(joint)
            tip = joint.parent
        return joints[::-1]


def _name(element: _Element, where: str) -> str:
    name = element.attrs.get("name")
    if not name:
        raise ModelError(f"{where}: line {element.line}: <{element.tag}> without a name")
    if len(name) > MAX_NAME:
        raise ModelError(f"{where}: line {element.line}: <{element.tag}> name longer than {MAX_NAME} characters")
    return name


def _read_link(element: _Element, where: str) -> _Link:
    name = _name(element, where)
    here = f"{where}: line {element.line}: link '{_shown(name)}'"
    inertial = _single(element, "inertial", here)
    return _Link(name, element.line, None if inertial is None else _read_inertial(inertial, here))


def _read_inertial(element: _Element, where: str) -> _Inertial:
    mass, tensor = _single(element, "mass", where), _single(element, "inertia", where)
    missing = [f"<{t}>" for t, e in (("mass", mass), ("inertia", tensor)) if e is None]
    if mass is not None and "value" not in mass.attrs:
        missing.append("<mass value>")
    if tensor is not None:
        missing += [f"<inertia {a}>" for a in _INERTIA_ATTRIBUTES if a not in tensor.attrs]
    if missing:
        raise ModelError(f"{where}: missing inertial data: {', '.join(missing)} (line {element.line})")
    assert mass is not None and tensor is not None
    m = _scalar(mass, "value", f"{where} inertial")
    written = tuple(_scalar(tensor, a, f"{where} inertial") for a in _INERTIA_ATTRIBUTES)
    # whether it is physical is judged only if the chain uses it (_judged)
    pose, _ = _origin(element, f"{where} inertial")
    # URDF's <inertial><origin rpy> turns the tensor's axes: I_link = R I R^T about the centre of mass
    return _Inertial(m, pose.p, pose.R, written, f"{where} inertial")


def _read_joint(element: _Element, where: str) -> _Joint:
    name = _name(element, where)
    here = f"{where}: line {element.line}: joint '{_shown(name)}'"
    kind = element.attrs.get("type")
    if kind not in _JOINT_TYPES:
        raise ModelError(f"{here}: unknown joint type {kind!r} (known: {', '.join(_JOINT_TYPES)})")
    ends = []
    for tag in ("parent", "child"):
        end = _single(element, tag, here)
        if end is None or not end.attrs.get("link"):
            raise ModelError(f"{here}: missing <{tag} link=...>")
        ends.append(end.attrs["link"])
    origin, rpy = _origin(element, here)
    axis = _numbers(_single(element, "axis", here), "xyz", here, (1, 0, 0))
    if kind in _MOVING and not any(axis):
        raise ModelError(f"{here}: <axis xyz>: the axis is zero; a {kind} joint needs a direction")
    dynamics = _single(element, "dynamics", here)
    damping, friction = ((_scalar(dynamics, a, here, default=0) for a in ("damping", "friction"))
                         if dynamics is not None else (sp.S.Zero, sp.S.Zero))
    for field_name, value in (("damping", damping), ("friction", friction)):
        if value < 0:
            raise ModelError(f"{here}: <dynamics {field_name}> cannot be negative, got {value}")
    return _Joint(name, kind, element.line, ends[0], ends[1], origin, rpy, axis, damping, friction,
                  bool(element.all("mimic")), _limits(element, kind, here))


def _limits(element: _Element, kind: str, where: str) -> tuple | None:
    # <limit lower upper> of a revolute or prismatic joint, where either bound is written (a missing
    # one is 0, as the URDF specification has it); a continuous joint turns freely whatever it says
    limit = _single(element, "limit", where)
    if kind not in ("revolute", "prismatic") or limit is None or not {"lower", "upper"} & set(limit.attrs):
        return None
    lower, upper = (float(_scalar(limit, bound, where, default=0)) for bound in ("lower", "upper"))
    if lower > upper:
        raise ModelError(f"{where} (line {limit.line}) <limit>: lower {lower!r} is above upper {upper!r}")
    return (lower, upper)


def _read_tree(root: _Element, where: str) -> _Tree:
    links: dict = _read_all(root, "link", _read_link, where)
    joints: dict = _read_all(root, "joint", _read_joint, where)
    if not links:
        raise ModelError(f"{where}: no <link> elements")
    tree = _Tree(where, links, joints, children_of={name: [] for name in links})
    for joint in joints.values():
        _connect(tree, joint)
    _check_rooted(tree)
    return tree


def _read_all(root: _Element, tag: str, read, where: str) -> dict:
    # the <robot>'s own <link> or <joint> elements by name (those inside <transmission>, <gazebo>
    # are other things of the same tag)
    elements = root.all(tag)
    if len(elements) > MAX_TREE:
        raise ModelError(f"{where}: more than {MAX_TREE} <{tag}> elements")
    table: dict = {}
    for element in elements:
        item = read(element, where)
        if item.name in table:
            raise ModelError(f"{where}: line {element.line}: duplicate {tag} name '{_shown(item.name)}' "
                             f"(first at line {table[item.name].line})")
        table[item.name] = item
    return table


def _connect(tree: _Tree, joint: _Joint) -> None:
    for end in (joint.parent, joint.child):
        if end not in tree.links:
            raise ModelError(f"{tree.where}: {joint.where}: link '{_shown(end)}' does not exist"
                             f"{_suggestion(end, tree.links)}")
    if joint.parent == joint.child:
        raise ModelError(f"{tree.where}: {joint.where}: joins link '{_shown(joint.child)}' to itself (a loop)")
    other = tree.parent_of.get(joint.child)
    if other is not None:
        raise ModelError(f"{tree.where}: {joint.where}: link '{_shown(joint.child)}' already has the parent joint "
                         f"'{_shown(other.name)}' (line {other.line}); a link with two parents closes a loop, "
                         f"which a URDF tree cannot have")
    tree.parent_of[joint.child] = joint
    tree.children_of[joint.parent].append(joint)


def _check_rooted(tree: _Tree) -> None:
    # one link without a parent joint, and every link below it (otherwise the rest is a cycle)
    roots = [name for name in tree.links if name not in tree.parent_of]
    if len(roots) != 1:
        if not roots:
            raise ModelError(f"{tree.where}: no root link: every link has a parent joint, so the joints form a "
                             f"cycle (a loop)")
        raise ModelError(f"{tree.where}: {len(roots)} root links ({_listed(roots)}); the joints must connect all "
                         f"links into one tree")
    reached = set(tree.subtree(roots[0]))
    cycle = [j.name for j in tree.joints.values() if j.child not in reached]
    if cycle:
        raise ModelError(f"{tree.where}: the joints {_listed(cycle)} form a cycle (a loop) not connected to the "
                         f"root link '{_shown(roots[0])}'")


def _listed(names, limit: int = 12) -> str:
    shown = [f"'{_shown(n)}'" for n in list(names)[:limit]]
    return ", ".join(shown) + (f" and {len(names) - limit} more" if len(names) > limit else "")


def _lock_options(names) -> str:
    """Every name as one `--lock NAME ...` list, quoted for a shell, ready to paste."""
    return " ".join(f"--lock {shlex.quote(n) if n.isprintable() else _shown(n)}" for n in names)


def _suggestion(name: str, known) -> str:
    close = difflib.get_close_matches(name, list(known), n=3)
    return f"; did you mean {_listed(close)}?" if close else ""


# ---------------------------------------------------------------------------- the chain

def _root(tree: _Tree) -> str:
    return next(name for name in tree.links if name not in tree.parent_of)


def _check_names(tree: _Tree, base, tip, lock) -> None:
    for option, names, table, kind in (("--base", [base], tree.links, "link"), ("--tip", [tip], tree.links, "link"),
                                       ("--lock", lock, tree.joints, "joint")):
        for name in names:
            if name is not None and name not in table:
                raise ModelError(f"{tree.where}: {option}: no {kind} named '{_shown(str(name))}'"
                                 f"{_suggestion(str(name), table)}")


def _moving(tree: _Tree, links: list, locked: set) -> list:
    """The joints below `links` that move: every non-fixed joint not locked, those the chain cannot
    take (floating, planar, mimic: `_check_joint`) included, so that a branch off the chain names
    them with the rest."""
    return [j for name in links for j in tree.children_of[name] if j.type != "fixed" and j.name not in locked]


def _check_joint(tree: _Tree, joint: _Joint) -> None:
    """Refuse a moving joint that is no 1-dof joint of the chain (floating, planar, mimic)."""
    if joint.type in ("floating", "planar"):
        raise ModelError(f"{tree.where}: {joint.where}: a {joint.type} joint is not a 1-dof joint of a serial "
                         f"chain; lock it (--lock {_shown(joint.name)}) or choose a base below it")
    if joint.mimic:
        raise ModelError(f"{tree.where}: {joint.where}: a mimic joint (it follows another joint) is not "
                         f"an independent joint of the chain; lock it (--lock {_shown(joint.name)})")


def _default_tip(tree: _Tree, base: str, moving: list) -> str:
    # the bodies are headed by the child links of the moving joints; a leaf body carries no moving
    # joint; the chain's tip is the head of the only leaf body
    if not moving:
        raise ModelError(f"{tree.where}: no moving joint below the base link '{_shown(base)}'")
    for joint in moving:
        _check_joint(tree, joint)
    heads = {j.child for j in moving}
    carrying = {_body_head(tree, j.parent, heads, base) for j in moving}
    leaves = [j.child for j in moving if j.child not in carrying]
    if len(leaves) != 1:
        raise ModelError(f"{tree.where}: the tree below '{_shown(base)}' has {len(leaves)} leaf bodies "
                         f"({_listed(leaves)}); pass --tip to choose the chain's end (and --lock the joints off it)")
    return leaves[0]


def _body_head(tree: _Tree, link: str, heads: set, base: str) -> str:
    # the head of the rigid body `link` belongs to: up through fixed and locked joints
    while link not in heads and link != base:
        link = tree.parent_of[link].parent
    return link


def _chain(tree: _Tree, base: str, tip: str, moving: list) -> list:
    """The moving joints from base to tip; refuses a tip not below the base and moving joints off
    the chain."""
    below = tree.subtree(base)
    if tip == base or tip not in below:
        raise ModelError(f"{tree.where}: --tip '{_shown(tip)}' is not below the base link '{_shown(base)}'")
    path = tree.path(base, tip)
    on_path = {j.name for j in path}
    chain = [j for j in path if j in moving]
    off = [j.name for j in moving if j.name not in on_path]
    if off:
        # every joint, not the first few: the user pastes the list rather than rerunning to learn the rest
        raise ModelError(f"{tree.where}: a moving branch off the chain '{_shown(base)}' -> '{_shown(tip)}' that is "
                         f"not locked: {len(off)} joint(s); hold them at 0 with {_lock_options(off)} "
                         f"(or choose another base or tip)")
    if not chain:
        raise ModelError(f"{tree.where}: no moving joint between '{_shown(base)}' and '{_shown(tip)}'")
    for joint in chain:
        _check_joint(tree, joint)
    if len(chain) > MAX_LINKS:
        raise ModelError(f"{tree.where}: {len(chain)} moving joints; at most {MAX_LINKS} are supported")
    return chain


def _rigid_body(tree: _Tree, head: str, moving: set) -> dict:
    """{link: pose in head's frame} of `head` and every link rigidly attached below it (through
    fixed and locked joints), in depth-first order."""
    poses: dict = {}
    todo = [(head, _Pose.identity())]
    while todo:
        name, pose = todo.pop()
        poses[name] = pose
        todo.extend((j.child, pose * j.origin) for j in reversed(tree.children_of[name]) if j.name not in moving)
    return poses


def _lumped(body: dict, inertials: dict) -> tuple:
    """(m, com, inertia about com) of the links of `body` ({link: pose in the head's frame}) with
    their `inertials` ({link: _Inertial or None}) in the head's frame, by the parallel-axis theorem;
    massless (zeros) when none of them has mass or inertia."""
    parts = []
    for name, pose in body.items():
        inertial = inertials[name]
        if inertial is not None and not inertial.is_massless():
            com = pose.R * inertial.com + pose.p
            parts.append((inertial.m, com, pose.R * inertial.inertia * pose.R.T))
    mass = sum((m for m, _, _ in parts), sp.S.Zero)
    if mass == 0:
        return sp.S.Zero, sp.zeros(3, 1), sum((i for _, _, i in parts), sp.zeros(3, 3))
    com = sum((m * c for m, c, _ in parts), sp.zeros(3, 1)) / mass
    inertia = sp.zeros(3, 3)
    for m, c, i in parts:
        d = c - com
        inertia += about_origin(i, m, d)
    return mass, com, inertia


# ---------------------------------------------------------------------------- judging inertial data

def _judged(tree: _Tree, body: dict, head: str, strict: bool, repair: bool) -> tuple:
    """(inertials, repairs) of one body of the chain: the moving link `head` and the links lumped
    into it (`body`), each link's <inertial> as the derivation takes it ({link: _Inertial or None})
    and a Repair for each non-physical one let through. Refuses (ModelError) the head's own
    non-physical data unless `repair`, and a lumped link's when `strict`."""
    inertials = {name: tree.links[name].inertial for name in body}
    defects = {name: d for name, i in inertials.items() if i is not None and (d := i.defect()) is not None}
    if not defects:
        return inertials, []
    scale = _largest_moment(_lumped(body, inertials)[2])
    repairs = []
    for name, (field_name, reason) in defects.items():
        inertial = inertials[name]
        lumped = name != head
        if (strict and lumped) or not (lumped or repair):
            _refuse(inertial, head, lumped)
        if field_name == "m":
            inertials[name], found = _mass_repair(inertial, name, head, reason, repair)
        else:
            inertials[name], found = _inertia_repair(inertial, name, head, reason, scale, repair)
        repairs.append(found)
    return inertials, repairs


def _refuse(inertial: _Inertial, head: str, lumped: bool) -> None:
    # today's message (check_inertial's), and for a moving link the way out
    try:
        check_inertial(inertial.where, float(inertial.m), [float(v) for v in inertial.written])
    except ModelError as err:
        if lumped:
            raise
        raise ModelError(f"{err}; '{_shown(head)}' is a moving link of the chain, so this changes its dynamics: "
                         f"correct the file, or pass --repair to clamp it to the nearest physical inertia") from None


def _mass_repair(inertial: _Inertial, name: str, head: str, reason: str, repair: bool) -> tuple:
    # a mass that is not positive cannot be clamped to a nearby body; under --repair the link is left out
    if repair:
        return None, Repair(name, head, reason, "dropped")
    return inertial, Repair(name, head, reason, "kept as written")


def _inertia_repair(inertial: _Inertial, name: str, head: str, reason: str, scale: float, repair: bool) -> tuple:
    nearest, distance = nearest_physical_inertia([float(v) for v in inertial.written])
    relative = distance / scale if scale > 0 else math.inf
    defect = (f"{reason}, {distance:.3g} kg m^2 from the nearest physical inertia"
              + (f" ({relative:.2g} of the largest principal moment of '{head}')" if scale > 0 else ""))
    if repair or relative <= CLAMP_RTOL:
        clamped = replace(inertial, written=tuple(sp.Float(v) for v in nearest))
        return clamped, Repair(name, head, defect, "clamped")
    return inertial, Repair(name, head, defect, "kept as written")


def _largest_moment(inertia: sp.Matrix) -> float:
    return float(max(abs(np.linalg.eigvalsh(np.array(inertia.tolist(), dtype=float)))))


def _check_lumped(where: str, head: str, lumped: tuple, repairs: list) -> None:
    """Refuse a body whose total is no rigid body's because of the lumped data kept as written."""
    kept = [r.link for r in repairs if r.action == "kept as written"]
    if not kept:
        return
    m, _, inertia = lumped
    defect = inertial_defect(float(m), [float(inertia[r, c]) for r, c in INERTIA_ENTRIES])
    if defect is not None:
        raise ModelError(f"{where}: link '{_shown(head)}' with the non-physical data of {_listed(kept)} lumped into "
                         f"it as written: {defect[1]}; pass --repair to clamp them (or drop a mass that is not positive)")




def _unit(axis: tuple) -> sp.ImmutableMatrix:
    norm = sp.sqrt(sum(a * a for a in axis))
    return sp.ImmutableMatrix([folded(a / norm) for a in axis])


def _link(i: int, joint: _Joint, placement: _Pose, single: bool, body: dict, lumped: tuple) -> Link:
    m, com, inertia = lumped
    origin = JointOrigin(sp.ImmutableMatrix(placement.R.applyfunc(_rotation_entry)),
                         sp.ImmutableMatrix(placement.p.applyfunc(_folded)),
                         _unit(joint.axis), name=joint.name, frame=joint.child, rpy=joint.rpy if single else (),
                         merged=tuple(name for name in body if name != joint.child))
    return Link(joint=_MOVING[joint.type], q=sp.Symbol(f"q{i}", real=True), theta=None, d=None, a=None, alpha=None,
                m=_folded(m), com=tuple(_folded(c) for c in com),
                inertia=tuple(_folded(inertia[r, c]) for r, c in INERTIA_ENTRIES),
                fv=sp.Symbol(f"fv{i}", real=True), fc=sp.Symbol(f"fc{i}", real=True), Ia=sp.Symbol(f"Ia{i}", real=True),
                origin=origin, limits=joint.limits)


def _links(tree: _Tree, base: str, tip: str, chain: list, strict: bool = False, repair: bool = False) -> tuple:
    """(links, tool, repairs): each moving joint's link with its placement and lumped body, its
    inertial data judged (`_judged`); the tool is the tip link's frame in the last link's frame.
    The base's own body is fixed: its inertial data is never read."""
    moving = {j.name for j in chain}
    body = _rigid_body(tree, base, moving)
    links, repairs = [], []
    for i, joint in enumerate(chain, start=1):
        before = body[joint.parent]  # the joint's parent link in the previous link's frame
        placement = before * joint.origin
        body = _rigid_body(tree, joint.child, moving)
        inertials, found = _judged(tree, body, joint.child, strict, repair)
        lumped = _lumped(body, inertials)
        _check_lumped(f"{tree.where}: {joint.where}", joint.child, lumped, found)
        links.append(_link(i, joint, placement, before.is_identity(), body, lumped))
        repairs += found
    return links, _transform(body[tip]), repairs


def _transform(pose: _Pose) -> sp.ImmutableMatrix:
    out = sp.eye(4)
    out[:3, :3], out[:3, 3] = pose.R.applyfunc(_rotation_entry), pose.p.applyfunc(_folded)
    return sp.ImmutableMatrix(out)


# ---------------------------------------------------------------------------- the whole tree

def _tree_order(tree: _Tree, base: str, locked: set) -> list:
    """[(joint, parent)] of every moving joint below `base`, numbered as Pinocchio numbers them:
    depth first from the base, a link's child joints visited by name (Pinocchio 4 reads urdfdom's
    joints from a map sorted by name, not in file order); `parent` is the index of the nearest
    moving joint above (-1: the base). Fixed and locked joints are rigid, walked through."""
    out: list = []
    todo = [(j, -1) for j in sorted(tree.children_of[base], key=lambda j: j.name, reverse=True)]
    while todo:
        joint, parent = todo.pop()
        if joint.type != "fixed" and joint.name not in locked:
            _check_joint(tree, joint)
            out.append((joint, parent))
            parent = len(out) - 1
        todo.extend((j, parent) for j in sorted(tree.children_of[joint.child], key=lambda j: j.name, reverse=True))
    if not out:
        raise ModelError(f"{tree.where}: no moving joint below the base link '{_shown(base)}'")
    if len(out) > MAX_LINKS:
        raise ModelError(f"{tree.where}: {len(out)} moving joints; at most {MAX_LINKS} are supported")
    return out


def _tree_links(tree: _Tree, base: str, order: list, strict: bool, repair: bool) -> tuple:
    """(links, repairs) of the tree's moving joints in `order`: each placed in its parent link's
    frame (the base's for -1), with its lumped body judged as `_links` judges a chain's."""
    moving = {j.name for j, _ in order}
    bodies = [_rigid_body(tree, joint.child, moving) for joint, _ in order]
    base_body = _rigid_body(tree, base, moving)
    links, repairs = [], []
    for i, ((joint, parent), body) in enumerate(zip(order, bodies), start=1):
        before = (bodies[parent] if parent >= 0 else base_body)[joint.parent]
        inertials, found = _judged(tree, body, joint.child, strict, repair)
        lumped = _lumped(body, inertials)
        _check_lumped(f"{tree.where}: {joint.where}", joint.child, lumped, found)
        links.append(_link(i, joint, before * joint.origin, before.is_identity(), body, lumped))
        repairs += found
    return links, repairs


def _tree_frames(tree: _Tree, where: str, base: str, order: list, names: Sequence[str] | None) -> tuple:
    """(name, link, pose) of the links `names` (in that order) or by default of every leaf link that
    a moving joint carries (a link without child joints: the feet; a sensor on the base is left
    out), depth first with children by name as `_tree_order` numbers joints; `link` is the moving
    link it is rigidly attached to (-1: the base) and `pose` its constant pose in that link's frame."""
    moving = {j.name for j, _ in order}
    bodies = [(-1, _rigid_body(tree, base, moving))]
    bodies += [(i, _rigid_body(tree, joint.child, moving)) for i, (joint, _) in enumerate(order)]
    found = {name: (i, pose) for i, body in bodies for name, pose in body.items()}
    if names is None:
        names, todo = [], [base]
        while todo:
            name = todo.pop()
            children = sorted(tree.children_of[name], key=lambda j: j.name, reverse=True)
            if not children and found[name][0] >= 0:
                names.append(name)
            todo.extend(j.child for j in children)
    for name in names:
        if name not in found:
            raise ModelError(f"{where}: --frame {_shown(name)}: no link of that name below the base '{_shown(base)}'")
    if len(set(names)) != len(names) or len(names) > MAX_FRAMES:
        raise ModelError(f"{where}: --frame: {len(names)} frames, at most {MAX_FRAMES}, each named once")
    return tuple((name, found[name][0], _transform(found[name][1])) for name in names)


def _base_inertial(tree: _Tree, base: str, order: list, strict: bool, repair: bool) -> tuple:
    """(base_inertial, repairs): a floating base's lumped body (m, com, inertia about the com) in the
    base frame. Every link of it is judged as a lumped link (the base link is often a dummy with a
    placeholder inertia, HyQ's and Go1's): only the whole body must be physical."""
    body = _rigid_body(tree, base, {j.name for j, _ in order})
    head = f"{base} (the floating base)"  # no link of the body is its own head: all are lumped
    inertials, found = _judged(tree, body, head, strict, repair)
    m, com, inertia = _lumped(body, inertials)
    _check_lumped(f"{tree.where}: the floating base", head, (m, com, inertia), found)
    return (_folded(m), tuple(_folded(c) for c in com),
            tuple(_folded(inertia[r, c]) for r, c in INERTIA_ENTRIES)), found


def _load_tree(tree: _Tree, where: str, robot_id: str, base: str, lock: list, strict: bool, repair: bool,
               floating: bool, frames: Sequence[str] | None = None) -> tuple:
    """(robot, joints, repairs) of every moving joint below `base` (see `load_urdf`'s `tree`)."""
    order = _tree_order(tree, base, set(lock))
    links, repairs = _tree_links(tree, base, order, strict, repair)
    base_inertial, found = _base_inertial(tree, base, order, strict, repair) if floating else ((), [])
    g = sp.Symbol("g", real=True)
    parameters = (g, *(s for link in links for s in (link.fv, link.fc, link.Ia)))
    try:
        robot = Robot(name=robot_id, links=tuple(links), gravity=(0, 0, -g), parameters=parameters,
                      base_frame=base, parents=tuple(parent for _, parent in order), base_inertial=base_inertial,
                      frames=_tree_frames(tree, where, base, order, frames))
    except ModelError as err:
        raise ModelError(f"{where}: {err}") from None
    return robot, [j for j, _ in order], found + repairs


# ---------------------------------------------------------------------------- loading

def robot_name(text: str) -> str:
    """A URDF's <robot name> as a robot name of the generated code: lower case, runs of other
    characters to `_`, a leading digit prefixed with `robot_`, empty to `robot`."""
    name = re.sub(r"[^a-z0-9]+", "_", text.lower()).strip("_")
    if not name:
        return "robot"
    return f"robot_{name}" if name[0].isdigit() else name


def _checked_name(name: str | None, root: _Element, where: str) -> str:
    if name is None:
        name, origin = robot_name(root.attrs.get("name", "")), "the <robot name>"
    else:
        origin = "name"
    if not isinstance(name, str) or not naming.ROBOT_NAME.fullmatch(name):
        raise ModelError(f"{where}: {origin}: {name!r} must be a lower-case identifier (the generated code's prefix)")
    naming.check_robot_name_length(name, f"{where}: {origin}" + (" (pass --name)" if origin != "name" else ""))
    naming.check_robot_name(name, f"{where}: {origin}")
    return name


def _assumption(chain: list, links: list, g: sp.Symbol) -> Assumption:
    # URDF's <dynamics damping> is viscous friction, <dynamics friction> Coulomb friction
    values = {}
    for joint, link in zip(chain, links):
        for symbol, value in ((link.fv, joint.damping), (link.fc, joint.friction)):
            if value != 0:
                values[symbol] = value
    return Assumption("urdf", arguments=(g,), defaults={"g": 9.81}, values=values,
                      doc="The URDF's values: damping and friction of every joint, no armature.")


def _load_chain(tree: _Tree, where: str, robot_id: str, base: str, tip: str | None, lock: list, strict: bool,
                repair: bool) -> tuple:
    """(robot, joints, repairs) of the serial chain `base` -> `tip` (see `load_urdf`)."""
    moving = _moving(tree, tree.subtree(base), set(lock))
    tip = tip if tip is not None else _default_tip(tree, base, moving)
    chain = _chain(tree, base, tip, moving)
    links, tool, repairs = _links(tree, base, tip, chain, strict, repair)
    g = sp.Symbol("g", real=True)
    parameters = (g, *(s for link in links for s in (link.fv, link.fc, link.Ia)))
    try:
        robot = Robot(name=robot_id, links=tuple(links), gravity=(0, 0, -g), parameters=parameters,
                      tool=tool, base_frame=base, tool_frame=tip)
    except ModelError as err:
        raise ModelError(f"{where}: {err}") from None
    return robot, chain, repairs


def load_urdf(path, name: str | None = None, base: str | None = None, tip: str | None = None,
              lock: Sequence[str] = (), strict: bool = False, repair: bool = False, tree: bool = False,
              floating: bool = False, frames: Sequence[str] | None = None, free: str | None = None) -> Description:
    """Read the serial chain `base` -> `tip` of a URDF file as a Description.

    `base` defaults to the root link, `tip` to the one leaf body below it; the joints named in
    `lock` are held at 0 (rigid). `name` is the generated code's prefix (default: the <robot
    name>, made an identifier). Only the inertial data the chain uses is judged: a lumped link's
    non-physical data is let through and reported in the Description's `repairs` (refused when
    `strict`); a moving link's is refused unless `repair`, which clamps every non-physical inertia
    that enters (see the module's docstring). Raises ModelError naming the file, joint or link, and
    field.

    With `tree` (or `floating`) it reads every moving joint below `base` instead, no tip: a
    kinematic tree numbered as Pinocchio numbers it (`_tree_order`), each link's parent in the
    Robot's `parents`; `floating` makes the base a free body (Pinocchio's free-flyer), its lumped
    inertial data judged as a moving link's. `frames` names the links whose pose and Jacobians a
    tree's code computes (default: every leaf a moving joint carries, the feet).
    """
    if strict and repair:
        raise ModelError(f"{path}: --strict refuses what --repair would clamp; pass one of them")
    whole = tree or floating
    path = Path(os.fspath(path))
    where = str(path)
    data = _read_bytes(path)
    root = _parse_xml(data, where)
    robot_id = _checked_name(name, root, where)
    urdf_tree = _read_tree(root, where)
    lock = [lock] if isinstance(lock, str) else list(lock)
    _check_names(urdf_tree, base, tip, lock)
    base = base if base is not None else _root(urdf_tree)
    if whole:
        if tip is not None:
            raise ModelError(f"{where}: --tip chooses a serial chain; a tree (--tree, --floating) takes every joint")
        robot, chain, repairs = _load_tree(urdf_tree, where, robot_id, base, lock, strict, repair, floating,
                                           [frames] if isinstance(frames, str) else frames)
    else:
        if frames:
            raise ModelError(f"{where}: --frame names a tree's frames (--tree, --floating); a chain has its tip")
        robot, chain, repairs = _load_chain(urdf_tree, where, robot_id, base, tip, lock, strict, repair)
    title = root.attrs.get("name") or robot_id
    if len(title) > MAX_TEXT:
        raise ModelError(f"{where}: the <robot name> is longer than {MAX_TEXT} characters")
    g = sp.Symbol("g", real=True)
    free_number = None
    if free is not None:  # a joint's URDF name, or its number in the chain
        value = int(free) if free.isdigit() else free
        free_number = free_joint(value, [j.name for j in chain], f"{where}: --free", robot.n)
    return Description(robot, title, "urdf", (_assumption(chain, robot.links, g),), source=where,
                       sha256=hashlib.sha256(data).hexdigest(), repairs=tuple(repairs), free_joint=free_number)
