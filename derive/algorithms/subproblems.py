"""The Paden-Kahan subproblems in SymPy, and a recorder that turns a decomposition into named
steps with binary branches (derive.ir.Branch), the shape in which generated code evaluates every
solution of a closed-form inverse kinematics.

rot(k, theta) is the rotation by theta about the unit vector k (Rodrigues):
rot(k, theta) v = cos(theta) v + sin(theta) k x v + (1 - cos(theta)) (k . v) k.

- Subproblem 1: rot(k, theta) p = q. theta = atan2(k . (p x q), p . q - (k . p)(k . q)); at p or q
  on the axis every theta does and atan2(0, 0) = 0 is taken.
- Subproblem 4 (IK-Geo's numbering): h . rot(k, theta) p = d, i.e. A cos(theta) + B sin(theta) = C
  with A = h . p - (k . h)(k . p), B = h . (k x p), C = d - (k . h)(k . p): theta =
  atan2(B, A) +- atan2(sqrt(A^2 + B^2 - C^2), C), two solutions when the radicand is positive, one
  (both branches equal) on its boundary, none below. No division, so no branch ever gives NaN.
- Subproblem 3: |q - rot(k, theta) p| = delta, i.e. q . rot(k, theta) p = (|q|^2 + |p|^2 - delta^2)/2,
  a subproblem 4.
- Subproblem 2: rot(k1, theta1) rot(k2, theta2) p = q (axes meeting at the origin): theta2 from
  subproblem 4, k1 . rot(k2, theta2) p = k1 . q, then theta1 from subproblem 1 on
  rot(k1, theta1) (rot(k2, theta2) p) = q; two solutions, one, or none (q's circle about k1 and
  p's about k2 do not cross).
"""
from __future__ import annotations

import sympy as sp

from derive.algorithms.axes import classify, zero_configuration
from derive.ir import Branch, Decomposition, FoldAngle, WrapAngle
from derive.model import REVOLUTE, ModelError, Robot


def dot(a, b) -> sp.Expr:
    """a . b of two 3-vectors (sympy matrices)."""
    return sp.expand(sum((x * y for x, y in zip(a, b)), sp.S.Zero))


def rotate(k, cos_sin: tuple, v) -> sp.Matrix:
    """rot(k, theta) v for theta given by (cos theta, sin theta); (c, -s) rotates back."""
    c, s = cos_sin
    k, v = sp.Matrix(k), sp.Matrix(v)
    return (c * v + s * k.cross(v) + (1 - c) * dot(k, v) * k).applyfunc(sp.expand)





class Recorder:
    """Collects named steps (symbol, expression): scalars and vectors that are not constants get a
    symbol `prefix + name`; `branch` opens a binary choice (its steps are recorded into it from then
    on). `program()` gives (steps before the first choice, branches)."""

    def __init__(self, prefix: str = "ik_"):
        self.prefix = prefix
        self.prelude: list = []
        self.open: list = []  # (radicand, scale, root, sign, steps) of the branches opened so far
        self.names: set = set()

    def _steps(self) -> list:
        return self.open[-1][4] if self.open else self.prelude

    def symbol(self, name: str) -> sp.Symbol:
        """A fresh real symbol `prefix + name` (each name once)."""
        if name in self.names:
            raise ValueError(f"step {name} recorded twice")
        self.names.add(name)
        return sp.Symbol(self.prefix + name, real=True)

    def scalar(self, name: str, value) -> sp.Expr:
        """value, recorded as the step `name` unless it is a number or a symbol already."""
        value = sp.expand(sp.sympify(value))
        if value.is_number or value.is_Symbol:
            return value
        s = self.symbol(name)
        self._steps().append((s, value))
        return s

    def define(self, symbol: sp.Symbol, value) -> None:
        """Record the step symbol = value as it is (a result the code must name, such as a joint)."""
        self._steps().append((symbol, value))

    def vector(self, name: str, value) -> sp.Matrix:
        """A 3-vector, each entry recorded as `name` + x, y or z."""
        return sp.Matrix([self.scalar(name + axis, e) for axis, e in zip("xyz", value)])

    def angle(self, name: str, value) -> tuple:
        """The angle `name` (recorded) and its cosine and sine (recorded as c + name, s + name)."""
        theta = self.scalar(name, value)
        return theta, (self.scalar("c" + name, sp.cos(theta)), self.scalar("s" + name, sp.sin(theta)))

    def branch(self, name: str, radicand, scale) -> tuple:
        """Open the binary choice `name` on the square root of radicand: (root, sign) symbols."""
        radicand = self.scalar("rad_" + name, radicand)
        scale = self.scalar("scale_" + name, scale)
        root, sign = self.symbol("root_" + name), self.symbol("sign_" + name)
        self.open.append((radicand, scale, root, sign, []))
        return root, sign

    def program(self) -> tuple:
        """(steps before the first choice, the branches in nesting order)."""
        return tuple(self.prelude), tuple(Branch(r, sc, root, sign, tuple(steps)) for r, sc, root, sign, steps in self.open)


def subproblem1(k, p, q, rec: Recorder | None = None, name: str = "") -> sp.Expr:
    """theta with rot(k, theta) p = q (p, q with equal components along and across k); with a
    recorder, atan2's two arguments are recorded as Y_name and X_name."""
    k, p, q = sp.Matrix(k), sp.Matrix(p), sp.Matrix(q)
    y, x = dot(k, p.cross(q)), dot(p, q) - dot(k, p) * dot(k, q)
    if rec is not None:
        y, x = rec.scalar(f"Y_{name}", y), rec.scalar(f"X_{name}", x)
    return sp.atan2(y, x)


def subproblem4(rec: Recorder, name: str, h, k, p, d, units: tuple | None = None) -> sp.Expr:
    """theta with h . rot(k, theta) p = d, both branches: records A, B, C and the branch `name`;
    returns the angle atan2(B, A) + sign atan2(root, C) in terms of the branch's symbols.

    `units` = (u, v): d = u . v of two unit vectors. Where h and p are unit vectors across k (a
    wrist: A^2 + B^2 = 1, C = d), the radicand 1 - (u . v)^2 is taken as |u x v|^2, which has no
    cancellation: near a stretched wrist (theta -> 0) 1 - d^2 would leave theta only to sqrt(eps)."""
    h, k, p = sp.Matrix(h), sp.Matrix(k), sp.Matrix(p)
    a = rec.scalar(f"A_{name}", dot(h, p) - dot(k, h) * dot(k, p))
    b = rec.scalar(f"B_{name}", dot(h, k.cross(p)))
    c = rec.scalar(f"C_{name}", d - dot(k, h) * dot(k, p))
    radicand = a ** 2 + b ** 2 - c ** 2
    if units is not None and _wrist_like(h, k, p, a, b):
        u, v = (sp.Matrix(x) for x in units)
        n = rec.vector(f"n{name}_", u.cross(v))
        radicand = dot(n, n)
    centre = sp.atan2(b, a)
    if centre.is_number and not centre.is_Rational:  # constant A, B: the angle as the nearest double
        centre = sp.Float(centre.evalf(30), 17)
    centre = rec.scalar(f"phi_{name}", centre)  # before the choice: both branches share it
    root, sign = rec.branch(name, radicand, a ** 2 + b ** 2 + c ** 2)
    return centre + sign * sp.atan2(root, c)


def _wrist_like(h, k, p, a, b) -> bool:
    # h, p unit and across k: A^2 + B^2 = 1 and C = d (exactly, or to rounding for float geometry)
    values = (dot(k, h), dot(k, p), sp.expand(a ** 2 + b ** 2 - 1))
    return all(v.is_number and abs(float(v)) <= 1e-12 for v in values)


def subproblem3(rec: Recorder, name: str, k, p, q, distance_squared) -> sp.Expr:
    """theta with |q - rot(k, theta) p|^2 = distance_squared, both branches (a subproblem 4)."""
    return subproblem4(rec, name, q, k, p, (dot(q, q) + dot(p, p) - distance_squared) / 2)


def subproblem2(rec: Recorder, names: tuple, k1, k2, p, q) -> tuple:
    """((theta1, (c1, s1)), (theta2, (c2, s2))) with rot(k1, theta1) rot(k2, theta2) p = q, the two
    rotations about axes meeting at the origin (|p| = |q|), both branches: theta2 by subproblem 4
    (the component along k1 survives rot(k1, theta1)), the branch and angle `names[1]`; then theta1
    by subproblem 1 on rot(k1, theta1) (rot(k2, theta2) p) = q, the angle `names[0]`."""
    first, second = names
    theta2, cs2 = rec.angle(f"th{second}", subproblem4(rec, second, k1, k2, p, dot(sp.Matrix(k1), sp.Matrix(q))))
    turned = rec.vector(f"r{second}_", rotate(k2, cs2, p))
    theta1, cs1 = rec.angle(f"th{first}", subproblem1(k1, turned, q, rec, first))
    return (theta1, cs1), (theta2, cs2)


def foot(point, axis_point, direction) -> sp.Matrix:
    """The point of the line (axis_point, unit direction) nearest to `point`."""
    a, u = sp.Matrix(axis_point), sp.Matrix(direction)
    return (a + dot(sp.Matrix(point) - a, u) * u).applyfunc(sp.expand)


def pose_symbols(prefix: str = "ik_") -> tuple:
    """(R, p, entries): the tip pose's rotation and position as symbols T_ij, and the 12 entries of
    rows 0-2 in row-major order (the generated code reads them from T[4 i + j])."""
    entries = tuple(sp.Symbol(f"{prefix}T{i}{j}", real=True) for i in range(3) for j in range(4))
    m = sp.Matrix(3, 4, entries)
    return m[:, :3], m[:, 3], entries


def joint_values(rec: Recorder, axes, thetas) -> tuple:
    """Record q_i = theta_i / gain_i (revolute ones wrapped to [-pi, pi]) as the last steps; their
    symbols. Each theta_i lies in [-2 pi, 2 pi] (an atan2, or the sum of two), so a joint of gain
    +-1 needs one fold, not a remainder."""
    out = []
    for axis, theta in zip(axes, thetas):
        q = rec.symbol(f"q{axis.index}")
        value = sp.expand(theta / axis.gain)
        wrap = FoldAngle if abs(axis.gain) == 1 else WrapAngle
        rec.define(q, wrap(value) if axis.kind == "R" else value)
        out.append(q)
    return tuple(out)


def parameters_read(robot: Robot, prelude, branches) -> tuple:
    """The robot's parameters the steps of a decomposition read (symbolic lengths), in the parameter
    vector's order."""
    used = set().union(*(e.free_symbols for _, e in prelude),
                       *(e.free_symbols for b in branches for _, e in b.steps),
                       *(b.radicand.free_symbols | b.scale.free_symbols for b in branches))
    return tuple(p for p in robot.parameters if p in used)


FREE = sp.Symbol("free", real=True)  # the free joint's value, the generated functions' argument `free`


def without_free(rec: Recorder, robot: Robot, free: int, rot, pos) -> tuple:
    """(R, p) of the pose the six joints other than `free` (the first or the last) reach, for the
    tip pose (rot, pos) and the free joint's value FREE."""
    # The pose the other six joints reach (axes.locked): E_1(f)^-1 T for the first joint free,
    # T T0^-1 E_n(f)^-1 T0 for the last; E(f)^-1 turns by -gain f about the axis (or slides back)
    all_axes, tool = zero_configuration(robot)
    axis = all_axes[free - 1]
    angle = -axis.gain * FREE
    back = sp.eye(4)
    if axis.kind == REVOLUTE:
        cs = (rec.scalar("cfree", sp.cos(angle)), rec.scalar("sfree", sp.sin(angle)))
        turn = sp.Matrix.hstack(*(rotate(axis.direction, cs, sp.eye(3)[:, k]) for k in range(3)))
        back[:3, :3], back[:3, 3] = turn, axis.point - turn * axis.point
    else:
        back[:3, 3] = angle * axis.direction
    pose = sp.Matrix.vstack(sp.Matrix.hstack(rot, pos), sp.Matrix([[0, 0, 0, 1]]))
    tool = sp.Matrix(tool)
    pose = back * pose if free == 1 else pose * tool.inv() * back * tool
    pose = pose.applyfunc(sp.expand)
    return pose[:3, :3], pose[:3, 3]


def with_free(joints: tuple, free: int | None) -> tuple:
    """The joint values of a solution: the six solved ones with FREE at the free joint's place."""
    if not free:
        return joints
    return (FREE, *joints) if free == 1 else (*joints, FREE)


def decomposition(robot: Robot, family: str, solved: tuple, build, free: int | None = None) -> Decomposition:
    """The family's decomposition of `robot` with its joint `free` (1-based) given, if any
    (`build(robot, free)` its program); ModelError unless the axes put the robot in `family`."""
    found = classify(robot, free)
    if found.family != family:
        raise ModelError(f"robot {robot.name!r}: not of the {family} family ({found.summary()})")
    return Decomposition(family, found.facts, solved, build(robot, free))
