"""The joint axes of a serial chain as lines in the base frame, and the classification of the chain
into the inverse-kinematics families whose closed forms the Paden-Kahan subproblems give.

At q = 0 joint i turns about (or slides along) the line through `point` with direction `direction`
(the z axis of joint frame i, derive.algorithms.placement); the tip's pose is `tool`. The chain is
then the product of exponentials T(q) = exp(xi_1 gain_1 q_1) ... exp(xi_n gain_n q_n) T(0).

Which consecutive axes meet or are parallel does not depend on q (the joint between two axes
turns about one of them). The decisions are exact where the geometry is exact (rationals, the
cosines of right angles, symbolic lengths: an expression is zero only when it simplifies to 0) and
within TOLERANCE where it holds floats: a URDF's 1.57079632679 leaves axes parallel to 4.9e-12.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import sympy as sp

from derive.algorithms.placement import chain, constant_cos_sin
from derive.model import REVOLUTE, Robot
from derive.model.frames import NotCustomizable, rot_z

# Angles (rad) and lengths relative to the chain's reach below which a float geometry counts as
# parallel or meeting: 1e-9, far above the 1e-12 a URDF's rounded pi/2 leaves, far below any
# designed offset.
TOLERANCE = 1e-9


@dataclass(frozen=True)
class Axis:
    """Joint `index` (1-based) at q = 0: kind R or P, a unit `direction` and a `point` on the line
    (3x1 sympy matrices in the base frame), and `gain`, the joint angle (or slide) per unit of q."""

    index: int
    kind: str
    direction: sp.Matrix
    point: sp.Matrix
    gain: sp.Expr


def zero_configuration(robot: Robot) -> tuple:
    """(axes, tool): every joint's axis at q = 0 and the tip's pose there (4x4), in the base frame."""
    c = chain(robot)
    frame = sp.eye(4)
    axes = []
    for i, placement in enumerate(c.placements, start=1):
        placed = frame * _homogeneous(placement.rotation, placement.origin)
        axes.append(Axis(i, placement.joint, placed[:3, 2].applyfunc(_tidy), placed[:3, 3].applyfunc(_tidy),
                         placement.gain))
        turn = sp.eye(4)
        if placement.joint == REVOLUTE:
            turn[:3, :3] = rot_z(*constant_cos_sin(placement.offset))
        frame = (placed * turn).applyfunc(_tidy)
    return tuple(axes), (frame * sp.Matrix(c.tool)).applyfunc(_tidy)


def _homogeneous(rotation, origin) -> sp.Matrix:
    m = sp.eye(4)
    m[:3, :3] = sp.Matrix(rotation)
    m[:3, 3] = sp.Matrix(origin)
    return m


def _tidy(e):
    return sp.expand(e)


def is_zero(value, scale=1) -> bool:
    """Whether `value` vanishes: exactly for exact or symbolic values, within TOLERANCE * scale for
    floats."""
    value = sp.expand(sp.sympify(value))
    if value.free_symbols:
        return sp.simplify(value) == 0
    if value.atoms(sp.Float):
        return abs(float(value)) <= TOLERANCE * float(scale)
    return value == 0


def magnitude(value) -> str:
    """A measure of how far a test missed, for the reasons printed: a number, or the expression."""
    value = sp.expand(sp.sympify(value))
    return f"{float(value):.3g}" if value.is_number else sp.sstr(value)


def reach(axes, tool) -> sp.Expr:
    """A length scale of the chain: the sum of the distances between consecutive axis points and
    the tip (lengths are judged relative to it)."""
    points = [a.point for a in axes] + [tool[:3, 3]]
    total = sum((_norm(points[k + 1] - points[k]) for k in range(len(points) - 1)), sp.S.Zero)
    return total if not total.is_number or total > 0 else sp.S.One


def _norm(v) -> sp.Expr:
    return sp.sqrt(_squared(v))


def _squared(v) -> sp.Expr:
    return sp.expand((v.T * v)[0])


def parallel_gap(a: Axis, b: Axis) -> sp.Expr:
    """|h_a x h_b|, the sine of the angle between the two directions (0: parallel)."""
    return _norm(a.direction.cross(b.direction))


def line_distance(a: Axis, b: Axis) -> sp.Expr:
    """The distance between the two lines, for lines that are not parallel."""
    n = a.direction.cross(b.direction)
    return sp.Abs(sp.expand(((b.point - a.point).T * n)[0])) / _norm(n)


def intersection(a: Axis, b: Axis) -> sp.Matrix:
    """The point of line a nearest to line b (their intersection when they meet); a and b are not
    parallel."""
    n = a.direction.cross(b.direction)
    t = sp.expand(((b.point - a.point).cross(b.direction).T * n)[0]) / sp.expand((n.T * n)[0])
    return (a.point + t * a.direction).applyfunc(lambda e: sp.nsimplify(e) if not e.atoms(sp.Float) else sp.expand(e))


def are_parallel(a: Axis, b: Axis) -> bool:
    """Whether two axes are parallel (exactly, or within TOLERANCE)."""
    return is_zero(sp.expand((lambda v: (v.T * v)[0])(a.direction.cross(b.direction))), TOLERANCE)


def meet(a: Axis, b: Axis, scale) -> bool:
    """Whether two non-parallel axes intersect (exactly, or within TOLERANCE * scale)."""
    n = a.direction.cross(b.direction)
    return not are_parallel(a, b) and is_zero(sp.expand(((b.point - a.point).T * n)[0]), scale * _norm(n))


@dataclass(frozen=True)
class Classification:
    """What the axes say about a chain's inverse kinematics: `family` names the closed-form solver
    (a module of derive.algorithms.ik) or is None; `facts` are the relations found (for the
    summary and the document: "axes 4, 5, 6 meet at (...)"), `reasons` why each family fails."""

    family: str | None
    facts: tuple
    reasons: tuple
    free: int | None = None  # the free joint (1-based) whose locking leaves the chain in the family

    def summary(self) -> str:
        """One line for the command line."""
        if self.family:
            return f"closed-form family {self.family}: " + "; ".join(self.facts)
        return "no closed-form family: " + "; ".join(self.reasons)


def classify(robot: Robot, free: int | None = None) -> Classification:
    """The chain's family: `spherical_wrist` (6 joints, revolute 4, 5, 6 meeting in a point, and
    either revolute 2 and 3 parallel, 1 not parallel to 2: PUMA-, KUKA KR-, ABB IRB-type arms, or
    revolute 1 and 2 meeting with joint 3 prismatic or a revolute axis missing their point and the
    wrist centre: the Stanford arm), `three_parallel`
    (6 revolute joints, 2, 3, 4 parallel, 5 and 6 meeting, 1 and 5 not parallel to 2: the UR
    family), or None with the reasons. A spherical shoulder (1, 2, 3 meeting) is `spherical_wrist`
    when the reversed chain (`reverse`) has one of its position parts (the Panda with joint 7 held)."""
    if free is None and robot.n != 6:
        return Classification(None, (), (f"{robot.n} joints: the closed-form families are of 6-joint arms"
                                         + _free_hint(robot),))
    if free is not None and robot.n != 7:
        return Classification(None, (), (f"{robot.n} joints, joint {free} free: a free joint is for 7-joint arms",))
    try:
        axes, tool = zero_configuration(robot)
    except NotCustomizable as err:  # a constant angle that is a parameter: no numbers to test the axes with
        return Classification(None, (), (f"the axes are not fixed numbers ({err})",))
    if free is None:
        return _classify_axes(axes, tool)
    if free not in (1, robot.n):
        return Classification(None, (), (f"joint {free} free: only the first or the last joint may be free (the "
                                         "others' axes would move with it)",))
    found = _classify_axes(locked(axes, free), tool)
    return replace(found, facts=(*found.facts, f"joint {free} free"), free=free if found.family else None)


def _free_hint(robot: Robot) -> str:
    # a 7-joint arm: which free joint (the last, then the first) would leave a chain in a family
    if robot.n != 7:
        return ""
    for free in (7, 1):
        found = classify(robot, free)
        if found.family:
            return f"; with joint {free} free (inverse_kinematics.free, --free) it is {found.family}"
    return "; neither the first nor the last joint free leaves a chain in a family"


def locked(axes, free: int) -> tuple:
    """The axes without the free joint `free` (the first or the last): with T = E_1(f) E_2 ... E_n T0
    or E_1 ... E_n(f) T0, the other joints reach E_1(f)^-1 T, or T T0^-1 E_n(f)^-1 T0, through the
    same T0."""
    return tuple(a for a in axes if a.index != free)


def _classify_axes(axes, tool) -> Classification:
    scale = reach(axes, tool)
    tests = {"spherical_wrist": _spherical_wrist, "three_parallel": _three_parallel}
    reasons, facts = [], []
    shoulder = _meeting(axes[0:3], scale)
    if shoulder[0]:
        facts.append(shoulder[1])
    for name, test in tests.items():
        found, words = test(axes, scale)
        if found:
            return Classification(name, tuple(words) + tuple(facts), ())
        reasons.append(f"not {name.replace('_', ' ')}: {words}")
    if not shoulder[0]:
        reasons.append(f"not spherical shoulder: {shoulder[1]}")
        return Classification(None, tuple(facts), tuple(reasons))
    found, words = _spherical_wrist(*_reversed_for_test(axes, tool))
    if found:
        return Classification("spherical_wrist", (shoulder[1], f"{REVERSED}: " + "; ".join(words)), ())
    reasons.append(f"spherical shoulder, but not a spherical wrist reversed: {words}")
    return Classification(None, tuple(facts), tuple(reasons))


# How the facts name a chain solved backwards; its points are in the tip frame at q = 0
REVERSED = "solved as the reversed chain (pose T^-1, axes in the tip frame at q = 0)"


def _reversed_for_test(axes, tool) -> tuple:
    back, back_tool = reverse(axes, tool)
    return back, reach(back, back_tool)


def reverse(axes, tool) -> tuple:
    """(axes, tool) of the reversed chain: T(q)^-1 = T0^-1 E_n^-1 ... E_1^-1 is the product of
    exponentials of the axes n, ..., 1 moved by T0^-1 (each keeping its joint's index, its gain
    negated) with the tool T0^-1. A spherical shoulder becomes a spherical wrist."""
    r0, p0 = sp.Matrix(tool[:3, :3]), sp.Matrix(tool[:3, 3])
    moved = tuple(Axis(a.index, a.kind, (r0.T * a.direction).applyfunc(_tidy), (r0.T * (a.point - p0)).applyfunc(_tidy),
                       -a.gain) for a in reversed(axes))
    return moved, _homogeneous(r0.T, (-r0.T * p0).applyfunc(_tidy))


def wrist_chain(robot: Robot, free: int | None = None) -> tuple:
    """(axes, tool, reversed) as the spherical_wrist family solves the robot (without its `free`
    joint, `locked`): its own chain, or (a spherical shoulder) the reversed one (`reverse`), whose
    tip pose is T^-1."""
    axes, tool = zero_configuration(robot)
    axes = locked(axes, free) if free else axes
    if _spherical_wrist(axes, reach(axes, tool))[0]:
        return axes, tool, False
    return (*reverse(axes, tool), True)


def _revolute(axes, indices) -> str:
    prismatic = [str(axes[i - 1].index) for i in indices if axes[i - 1].kind != REVOLUTE]
    return f"joint(s) {', '.join(prismatic)} prismatic" if prismatic else ""


def _meeting(three, scale) -> tuple:
    # (True, fact) when three consecutive axes meet in one point, else (False, why not)
    a, b, c = three
    names = f"{a.index}, {b.index}, {c.index}"
    for x, y in ((a, b), (b, c)):
        if are_parallel(x, y):
            return False, f"axes {x.index}, {y.index} are parallel"
        if not meet(x, y, scale):
            return False, f"axes {x.index}, {y.index} are {magnitude(line_distance(x, y))} apart"
    gap = intersection(a, b) - intersection(c, b)
    if not is_zero(sp.expand((gap.T * gap)[0]), scale ** 2 * TOLERANCE):
        return False, f"axes {a.index}, {b.index} and {b.index}, {c.index} meet {magnitude(_norm(gap))} apart"
    point = ", ".join(magnitude(e) for e in intersection(a, b))
    return True, f"axes {names} meet at ({point})"


def _parallel_fact(x: Axis, y: Axis) -> str:
    return "" if are_parallel(x, y) else f"axes {x.index}, {y.index} are at {magnitude(sp.asin(parallel_gap(x, y)))} rad"


def _spherical_wrist(axes, scale) -> tuple:
    kinds = _revolute(axes, (4, 5, 6))
    if kinds:
        return False, kinds
    wrist = _meeting(axes[3:6], scale)
    if not wrist[0]:
        return False, wrist[1]
    kinds = _revolute(axes, (1, 2))
    if kinds:
        return False, f"{wrist[1]}, but {kinds} (the position part needs revolute {axes[0].index}, {axes[1].index})"
    if axes[2].kind == REVOLUTE and are_parallel(axes[1], axes[2]):
        if are_parallel(axes[0], axes[1]):
            return False, f"{wrist[1]}, but axes {axes[0].index}, {axes[1].index} are parallel"
        return True, [wrist[1], f"axes {axes[1].index}, {axes[2].index} parallel"]
    found, words = _meeting_shoulder(axes, intersection(axes[3], axes[4]), scale)
    if not found:
        return False, f"{wrist[1]}, but {_parallel_fact(axes[1], axes[2]) or f'joint {axes[2].index} prismatic'} and {words}"
    return True, [wrist[1], words]


def _meeting_shoulder(axes, wrist, scale) -> tuple:
    # The other position part: axes 1, 2 meeting at X, joint 3 setting the distance from X to the
    # wrist centre (a prismatic joint, or a revolute one whose axis misses both X and the centre)
    one, two, three = axes[0:3]
    pair = f"axes {one.index}, {two.index}"
    if are_parallel(one, two) or not meet(one, two, scale):
        return False, f"{pair} do not meet (the position part needs {two.index} parallel to {three.index}, or {pair} meeting)"
    shoulder = intersection(one, two)
    if three.kind != REVOLUTE:
        return True, f"{pair} meet, joint {three.index} prismatic"
    for point, what in ((shoulder, f"the point where {pair} meet"), (wrist, "the wrist centre")):
        if is_zero(_squared((point - three.point).cross(three.direction)), scale ** 2 * TOLERANCE):
            return False, f"{pair} meet, but axis {three.index} passes through {what}"
    return True, f"{pair} meet"


def _three_parallel(axes, scale) -> tuple:
    kinds = _revolute(axes, (1, 2, 3, 4, 5, 6))
    if kinds:
        return False, kinds
    for x, y in ((axes[1], axes[2]), (axes[2], axes[3])):
        words = _parallel_fact(x, y)
        if words:
            return False, words
    if are_parallel(axes[0], axes[1]) or are_parallel(axes[4], axes[1]):
        return False, "axes 2, 3, 4 parallel, but axis 1 or 5 is parallel to them too"
    if not meet(axes[4], axes[5], scale):
        return False, f"axes 2, 3, 4 parallel, but axes 5, 6 are {magnitude(line_distance(axes[4], axes[5]))} apart"
    return True, ["axes 2, 3, 4 parallel", "axes 5, 6 meet"]
