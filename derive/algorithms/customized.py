"""The customized Newton-Euler recursion (Khalil and Kleinfinger; SYMORO): code that grows
linearly with the number of joints.

The recursion runs on a `derive.placement.Chain` in joint frames, in its textbook structure
(forward pass omega, omegadot, vdot; link loads F, N; backward pass f, n; joint forces), but every
non-trivial entry of every vector is given its own name as soon as it is built (`Recorder`), so
each step is a few products of names and constants: zeros and ones vanish by sympy's own
arithmetic, numeric constants are already folded in the chain, and nothing is ever expanded.
What is built and not read is dropped later (`derive.specs.lowering`); one CSE per generated
function, over all its outputs, finds the products the steps share (`program_parts`).
"""
from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import cache, lru_cache
from typing import Any

import sympy as sp
from sympy.simplify.cse_main import tree_cse

from derive.algorithms.placement import PRISMATIC, Body, Chain, chain
from derive.model import Robot
from derive.model.frames import NotCustomizable, constant_cos_sin, folded
from derive.model.inertia import INERTIA_ENTRIES, moved_inertia, shifted_inertia
from derive.simplification import drop_dead, factor_common, to_trig_symbols


class Recorder:
    """Named intermediates in evaluation order: `name(expr)` returns expr itself when it is a
    number, a symbol or a negated symbol, else a symbol standing for it (the same one for the same
    expression, its negation for the negated one)."""

    def __init__(self, prefix: str = "_v"):
        self.prefix = prefix
        self.assignments: list[tuple[sp.Symbol, sp.Expr]] = []
        self._names: dict[sp.Expr, sp.Symbol] = {}

    def name(self, expr: sp.Expr) -> sp.Expr:
        """A name (or the atom itself) for `expr`, recording the assignment if it is new."""
        expr = _integral_floats(sp.sympify(expr))
        if expr.is_Atom or (expr.is_Mul and len(expr.args) == 2 and expr.args[0] is sp.S.NegativeOne
                            and expr.args[1].is_Atom):
            return expr
        if expr in self._names:
            return self._names[expr]
        negated = -expr if expr.is_Mul else None  # negating a sum is dear; CSE shares those later
        if negated is not None and negated in self._names:
            return -self._names[negated]
        symbol = sp.Symbol(f"{self.prefix}{len(self.assignments)}")  # no assumptions: cheaper arithmetic
        self._names[expr] = symbol
        self.assignments.append((symbol, expr))
        return symbol

    def vector(self, entries: Iterable[sp.Expr]) -> sp.Matrix:
        """A column of names for `entries`."""
        return sp.Matrix([self.name(e) for e in entries])


def _integral_floats(expr):
    # 1.0*x and 0.0*x come from folded floats: make them x and 0
    floats = {f: sp.Integer(int(f)) for f in expr.atoms(sp.Float) if f == int(f)}
    return expr.xreplace(floats) if floats else expr


_INERTIA = sp.symbols("_Ixx _Ixy _Ixz _Iyy _Iyz _Izz")


@cache
def _gyroscopic() -> tuple:
    # w x (I w) for a generic symmetric I: per entry, (coefficient in I, index of the monomial
    # among w_x^2, w_y^2, w_z^2, w_x w_y, w_x w_z, w_y w_z)
    x, y, z = sp.symbols("_wx _wy _wz")
    ixx, ixy, ixz, iyy, iyz, izz = _INERTIA
    tensor = sp.Matrix([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    w = sp.Matrix([x, y, z])
    monomials = (x ** 2, y ** 2, z ** 2, x * y, x * z, y * z)
    rows = []
    for e in w.cross(tensor * w).applyfunc(sp.expand):
        poly = sp.Poly(e, x, y, z)
        rows.append(tuple((sp.factor_terms(c), monomials.index(sp.Mul(*[v ** k for v, k in zip((x, y, z), m)])))
                          for m, c in poly.terms()))
    return tuple(rows)


def body_form(body: Body, barycentric: bool) -> tuple:
    """(m, h, I about the joint origin) if barycentric, else (m, centre of mass, I about it)."""
    if barycentric:
        return body.barycentric()
    return body.m, sp.Matrix(body.com), sp.Matrix(body.inertia)


@dataclass
class _Link:
    """Forward-pass results of one link, all in its joint frame (columns of names)."""

    omega: sp.Matrix
    omegad: sp.Matrix
    vdot: sp.Matrix
    u: sp.Matrix  # skew(omegad) + skew(omega)^2, shared by vdot of the next link and the loads


class Recursion:
    """Newton-Euler on a chain, recorded in `self.recorder`. `joint_symbols` are (q, qd, qdd)
    columns; `robot` names the trig symbols C_i, S_i; `barycentric` picks the form of the link
    loads (first moments and inertia about the joint origin, or centre of mass and inertia about it);
    `bodies` may replace the chain's (the grouped function passes symbols for them)."""

    def __init__(self, chain: Chain, robot: Robot, recorder: Recorder | None = None, barycentric: bool = True,
                 bodies: tuple | None = None):
        self.chain, self.robot = chain, robot
        self.rec = recorder or Recorder()
        self.barycentric = barycentric
        self.gauss = True
        self.bodies = tuple(self._named_body(b) for b in (bodies or tuple(body_form(b, barycentric)
                                                                          for b in chain.bodies)))
        self._trig: dict[sp.Expr, tuple] = {}
        # for the document (derive.algorithms.listing): where each pass's link ends in the recording
        # and what each named entry is; None while generating code
        self.marks: list | None = None
        self.labels: dict | None = None

    def _mark(self, kind: str, i: int, **quantities) -> None:
        # the recording's length after link i of a pass, and the entries of its quantities by name
        if self.marks is None or self.labels is None:
            return
        self.marks.append((kind, i, len(self.rec.assignments)))
        for quantity, value in quantities.items():
            for k, entry in enumerate(value):
                if entry.is_Symbol:
                    self.labels.setdefault(entry, (quantity, i, k))

    def _named_body(self, body) -> tuple:
        # parameter expressions (a regrouped inertia in symbols) become names: the recursion then
        # multiplies atoms only, and each expression is computed once
        m, h, inertia = body
        name = self.rec.name
        return name(m), sp.Matrix(h).applyfunc(name), _symmetric(self.rec, sp.Matrix(inertia))

    # -- rotations between joint frames ---------------------------------------------------------
    def joint_trig(self, i: int) -> tuple:
        """(cos, sin) of joint i's rotation angle offset + gain q, as names of C_i, S_i."""
        if i not in self._trig:
            p = self.chain.placements[i]
            cq = to_trig_symbols(sp.cos(p.gain * p.q), self.robot)
            sq = to_trig_symbols(sp.sin(p.gain * p.q), self.robot)
            co, so = constant_cos_sin(p.offset)
            self._trig[i] = (self.rec.name(cq * co - sq * so), self.rec.name(sq * co + cq * so))
        return self._trig[i]

    def inward(self, i: int, v: sp.Matrix) -> sp.Matrix:
        """A vector of frame i-1 expressed in joint frame i: Rz(angle)^T R^T v."""
        p = self.chain.placements[i]
        u = self.rec.vector(p.rotation.T * v)
        if p.joint == PRISMATIC:
            return u
        return self.rec.vector([*self.turned(i, u[0], u[1], -1), u[2]])

    def turned(self, i: int, x, y, sense: int) -> tuple:
        """(x, y) turned by joint i's angle (sense 1) or back (sense -1). With both entries
        non-zero, Gauss's product in 3 multiplications: k = c (x + y), then x' = k -+ y (c +- s),
        y' = k + x (+-s - c), the two sums named once per joint."""
        c, s = self.joint_trig(i)
        s = sense * s
        if x == 0 or y == 0 or not self.gauss:
            return c * x - s * y, s * x + c * y
        k = self.rec.name(c * (x + y))
        return k - y * self.rec.name(c + s), k + x * self.rec.name(s - c)

    def outward(self, i: int, v: sp.Matrix) -> sp.Matrix:
        """A vector of joint frame i expressed in frame i-1: R Rz(angle) v."""
        p = self.chain.placements[i]
        if p.joint != PRISMATIC:
            v = self.rec.vector([*self.turned(i, v[0], v[1], 1), v[2]])
        return self.rec.vector(p.rotation * v)

    # -- the two passes ---------------------------------------------------------------------------
    def forward(self, q: Sequence, qd: Sequence, qdd: Sequence, gravity: bool = True) -> list:
        """omega, omegadot, vdot (gravity as the base acceleration -g) and U of every link."""
        zero = sp.zeros(3, 1)
        vdot = self.rec.vector(-sp.Matrix(self.chain.gravity)) if gravity else zero
        parent, links = _Link(zero, zero, vdot, sp.zeros(3, 3)), []
        for i in range(self.chain.n):
            parent = self.link_motion(i, parent, q, qd, qdd)
            links.append(parent)
        return links

    def link_motion(self, i: int, parent: _Link, q: Sequence, qd: Sequence, qdd: Sequence) -> _Link:
        """omega, omegadot, vdot and U of link i from those of the link it is carried by."""
        p = self.chain.placements[i]
        omega, omegad, vdot, u = parent.omega, parent.omegad, parent.vdot, parent.u
        rate, accel = p.gain * qd[i], p.gain * qdd[i]
        vdot = self.inward(i, self.rec.vector(vdot + u * sp.Matrix(p.origin)))
        if p.joint == PRISMATIC:
            omega, omegad = self.inward(i, omega), self.inward(i, omegad)
            u = self._u(omega, omegad)
            slide = p.gain * q[i]
            vdot = self.rec.vector(vdot + u[:, 2] * slide + 2 * sp.Matrix([omega[1] * rate, -omega[0] * rate, 0])
                                   + sp.Matrix([0, 0, accel]))
        else:
            turned = self.inward(i, omega)
            omegad = self.inward(i, omegad)
            omegad = self.rec.vector(omegad + sp.Matrix([turned[1] * rate, -turned[0] * rate, accel]))
            omega = self.rec.vector(turned + sp.Matrix([0, 0, rate]))
            u = self._u(omega, omegad)
        self._mark("forward", i, omega=omega, omegad=omegad, vdot=vdot, u=u)
        return _Link(omega, omegad, vdot, u)

    def _u(self, w, wd) -> sp.Matrix:
        # skew(wd) + skew(w) skew(w): vdot of a point r of the link is vdot_origin + U r
        n = self.rec.name
        xx, yy, zz, xy, xz, yz = self.products(w)
        return sp.Matrix([[n(-yy - zz), n(xy - wd[2]), n(xz + wd[1])],
                          [n(xy + wd[2]), n(-xx - zz), n(yz - wd[0])],
                          [n(xz - wd[1]), n(yz + wd[0]), n(-xx - yy)]])

    def products(self, w) -> tuple:
        # the quadratic monomials of omega, named once: U and omega x (I omega) both use them
        n = self.rec.name
        return n(w[0] ** 2), n(w[1] ** 2), n(w[2] ** 2), n(w[0] * w[1]), n(w[0] * w[2]), n(w[1] * w[2])

    def gyroscopic(self, w: sp.Matrix, inertia: sp.Matrix) -> sp.Matrix:
        """omega x (I omega) as combinations of omega's quadratic monomials: with a diagonal I
        one product per entry instead of three."""
        entries = dict(zip(_INERTIA, (inertia[r, c] for r, c in INERTIA_ENTRIES)))
        products = self.products(w)
        return sp.Matrix([sp.Add(*[coeff.xreplace(entries) * products[k] for coeff, k in row]) for row in _gyroscopic()])

    def loads(self, i: int, link: _Link) -> tuple:
        """The force and the moment about the joint origin that link i needs (inertial loads)."""
        return self.body_load(link, self.bodies[i], self.rec.vector)

    def body_load(self, link: _Link, body: tuple, vector=sp.Matrix) -> tuple:
        """(force, moment about the joint origin) that `body` (in this recursion's form) needs to
        move with `link`; `vector` names each column (the default leaves them expressions: the
        regressor takes their coefficients in symbolic parameters)."""
        m, h, inertia = body
        w, wd, vdot, u = link.omega, link.omegad, link.vdot, link.u
        if self.barycentric:
            force = vector(m * vdot + u * h)
            moment = vector(inertia * wd + self.gyroscopic(w, inertia) + h.cross(vdot))
            return force, moment
        c = vector(h)
        acom = vector(vdot + u * c)
        force = vector(m * acom)
        moment = vector(inertia * wd + self.gyroscopic(w, inertia) + c.cross(force))
        return force, moment

    def carried_velocity(self, i: int, omega: sp.Matrix, v: sp.Matrix, q: Sequence) -> tuple:
        """(omega, v) of a motion of the link before joint i (angular velocity, velocity of that
        link's origin) in joint frame i, v at joint i's origin, joint i itself not moving."""
        p = self.chain.placements[i]
        v = self.inward(i, self.rec.vector(v + omega.cross(sp.Matrix(p.origin))))
        omega = self.inward(i, omega)
        if p.joint == PRISMATIC:
            v = self.rec.vector(v + omega.cross(sp.Matrix([0, 0, p.gain * q[i]])))
        return omega, v

    def backward(self, q: Sequence, links: Sequence) -> list:
        """f_i, n_i (force and moment on link i at its joint origin, joint frame i)."""
        out: list[tuple | None] = [None] * self.chain.n
        f_next = n_next = None
        for i in reversed(range(self.chain.n)):
            force, moment = self.loads(i, links[i])
            self._mark("loads", i, F=force, N=moment)
            if f_next is not None:
                force, moment = self.with_child(q, i + 1, (force, moment), (f_next, n_next))
            out[i] = (force, moment)
            self._mark("backward", i, f=force, n=moment)
            f_next, n_next = force, moment
        return out

    def with_child(self, q: Sequence, c: int, load: tuple, child_load: tuple) -> tuple:
        """(force, moment) `load` on a link at its origin, plus the load f_c, n_c that its child
        link c transmits (carried from joint frame c to the link's)."""
        (force, moment), (f_next, n_next) = load, child_load
        child = self.chain.placements[c]
        if child.joint == PRISMATIC:  # the child's origin slides along its axis
            slide = child.gain * q[c]
            n_next = self.rec.vector(n_next + sp.Matrix([-slide * f_next[1], slide * f_next[0], 0]))
        f_out, n_out = self.outward(c, f_next), self.outward(c, n_next)
        force = self.rec.vector(force + f_out)
        moment = self.rec.vector(moment + n_out + sp.Matrix(child.origin).cross(f_out))
        return force, moment

    def joint_forces(self, q: Sequence, qd: Sequence, qdd: Sequence, gravity: bool = True, friction: bool = True) -> list:
        """tau_i = gain (axis . n_i or axis . f_i), plus friction and armature."""
        loads = self.backward(q, self.forward(q, qd, qdd, gravity))
        tau = []
        for i, (p, (f, n)) in enumerate(zip(self.chain.placements, loads)):
            value = p.gain * (f[2] if p.joint == PRISMATIC else n[2])
            if friction:
                body = self.chain.bodies[i]
                value = value + body.fv * qd[i] + body.fc * sp.sign(qd[i]) + body.Ia * qdd[i]
            tau.append(value)
        return tau


def inverse_dynamics(chain: Chain, robot: Robot, recursion: Recursion | None = None, **kw: Any) -> tuple:
    """(recorder, tau) for the robot's q, qd, qdd; keywords as `Recursion.joint_forces`
    (`qd`, `qdd` may be given as zeros)."""
    recursion = recursion or Recursion(chain, robot)
    qd = kw.pop("qd", robot.qd)
    qdd = kw.pop("qdd", robot.qdd)
    tau = recursion.joint_forces(robot.q, qd, qdd, **kw)
    return recursion.rec, tau


def mass_matrix_composite(chain: Chain, robot: Robot, bodies: tuple | None = None,
                          recursion: Recursion | None = None) -> tuple:
    """(recorder, M) by the composite-rigid-body algorithm: the inertia of links i..n about joint
    i's origin, accumulated from the tool inwards; M_ij is joint j's unit motion against it,
    carried from frame i to frame j. Cheaper than n recursions for long chains. `recursion` (with
    its recorder) may be given, as the document's listing does to mark the passes."""
    recursion = recursion or Recursion(chain, robot, Recorder(), barycentric=True, bodies=bodies)
    rec = recursion.rec
    n = chain.n
    composite: list[tuple | None] = [None] * n
    mass, first, inertia = None, None, None
    for i in reversed(range(n)):
        m, h, j = recursion.bodies[i]
        if mass is not None:
            mass, first, inertia = _carried(recursion, i + 1, mass, first, inertia, robot.q)
            m, h, j = rec.name(m + mass), rec.vector(h + first), _symmetric(rec, j + inertia)
        composite[i] = (m, h, j)
        recursion._mark("composite", i, mc=[m], hc=h, Ic=j)
        mass, first, inertia = m, h, j
    out = sp.zeros(n, n)
    for j in range(n):
        force, moment = _unit_load(chain.placements[j], composite[j])
        for i in range(j, -1, -1):
            p = chain.placements[i]
            out[j, i] = out[i, j] = p.gain * (force[2] if p.joint == PRISMATIC else moment[2]) + (
                chain.bodies[i].Ia if i == j else 0)
            if i:
                force, moment = _to_parent(recursion, i, force, moment, robot.q)
        recursion._mark("column", j)
    return rec, out


def _symmetric(rec, matrix):
    names = {}
    for r in range(3):
        for c in range(r, 3):
            names[r, c] = names[c, r] = rec.name(matrix[r, c])
    return sp.Matrix(3, 3, lambda r, c: names[r, c])


def _unit_load(placement, body) -> tuple:
    # the load of the composite body for a unit acceleration of joint j, about its origin, frame j
    m, h, inertia = body
    g = placement.gain
    if placement.joint == PRISMATIC:
        return sp.Matrix([0, 0, m * g]), h.cross(sp.Matrix([0, 0, g]))
    axis = sp.Matrix([0, 0, g])
    return axis.cross(h), inertia * axis


def _to_parent(recursion, i, force, moment, q):
    # a load at joint i's origin (frame i) to joint i-1's origin (frame i-1)
    rec, p = recursion.rec, recursion.chain.placements[i]
    force, moment = rec.vector(force), rec.vector(moment)
    if p.joint == PRISMATIC:
        slide = p.gain * q[i]
        moment = rec.vector(moment + sp.Matrix([-slide * force[1], slide * force[0], 0]))
    f_out, n_out = recursion.outward(i, force), recursion.outward(i, moment)
    return f_out, rec.vector(n_out + sp.Matrix(p.origin).cross(f_out))


def _carried(recursion, i, mass, first, inertia, q):
    # composite (m, h, I about the origin) of links i.. moved to frame i-1 about its origin:
    # h' = R h + m r, I' = R I R^T + the parallel-axis terms of r = origin of joint i
    rec, p = recursion.rec, recursion.chain.placements[i]
    if p.joint == PRISMATIC:
        slide = p.gain * q[i]
        shift = sp.Matrix([0, 0, slide])
        inertia = _symmetric(rec, shifted_inertia(inertia, first, mass, shift))
        first = rec.vector(first + mass * shift)
    columns = [recursion.outward(i, inertia[:, k]) for k in range(3)]
    rows = sp.Matrix.hstack(*columns).T
    turned = sp.Matrix.hstack(*[recursion.outward(i, rows[:, k]) for k in range(3)])
    turned = _symmetric(rec, turned)
    h = recursion.outward(i, first)
    r = sp.Matrix(p.origin)
    return mass, rec.vector(h + mass * r), _symmetric(rec, shifted_inertia(turned, h, mass, r))


FULL_CSE_LIMIT = 1500  # expressions per function beyond which CSE looks for repeated trees only


def program_parts(recorder: Recorder, outputs: Sequence[sp.Expr], thorough: bool = False) -> tuple:
    """(temporaries, reduced): the live assignments and the outputs after one CSE over all of them
    (temporaries placed before their first use), common factors pulled out of each sum."""
    live = drop_dead(recorder.assignments, outputs)
    exprs = [e for _, e in live] + [sp.sympify(e) for e in outputs]
    if len(exprs) > FULL_CSE_LIMIT:  # sympy's commutative subset matching is quadratic: repeated trees only
        found, reduced = tree_cse(exprs, sp.numbered_symbols("_c"), order="none")
    else:
        found, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("_c"), order="none",
                                optimizations="basic" if thorough else None)
    named = [(s, e) for (s, _), e in zip(live, reduced[:len(live)])]
    ordered = _without_aliases(_before_first_use(found, named + [(None, e) for e in reduced[len(live):]]))
    return ([(s, factor_common(e)) for s, e in ordered if s is not None],
            [factor_common(e) for s, e in ordered if s is None])


def _without_aliases(ordered) -> list:
    # an assignment of a name, a negated name or an expression already named is a copy: read
    # the original instead
    table: dict[sp.Symbol, sp.Expr] = {}
    seen: dict[sp.Expr, sp.Symbol] = {}
    out = []
    for s, e in ordered:
        e = sp.sympify(e).xreplace(table)
        negated = -e if not e.is_Add or len(e.args) <= 4 else None  # negating a long sum is dear
        if s is not None and negated is not None and negated in seen:
            table[s] = -seen[negated]
        elif s is not None and (e.is_Atom or (negated is not None and negated.is_Atom) or e in seen):
            table[s] = seen.get(e, e)
        else:
            out.append((s, e))
            if s is not None:  # the outputs (s None) come last: nothing reads them
                seen.setdefault(e, s)
    return out


def _before_first_use(found, named) -> list:
    # CSE's temporaries come first in its answer, but may read names assigned later: emit each
    # just before the first assignment (or output, named None) that needs it
    pending = dict(found)
    out = []

    def emit(expr):
        for s in sorted(expr.free_symbols & set(pending), key=lambda x: int(x.name[2:])):
            if s in pending:
                value = pending.pop(s)
                emit(value)
                out.append((s, value))

    for s, e in named:
        emit(e)
        out.append((s, e))
    return out


def regrouped(chain: Chain, bodies: tuple) -> tuple:
    """Barycentric link data (m, h, I about the joint origin) with the parameters that cannot
    change a joint force moved to the parent link (Khalil and Kleinfinger's grouping, joint frames):
    for a revolute joint the part of its link that a rotation about the axis leaves unchanged
    (mass, first moment along the axis, inertia YY diag(1, 1, 0)), for a prismatic joint the
    whole inertia about the origin (its rotation is the parent's). What reaches the fixed base is
    dropped. The joint forces are the same; the recursion reads fewer non-zero parameters."""
    out = [(b[0], sp.Matrix(b[1]), sp.Matrix(b[2])) for b in bodies]
    for j in reversed(range(chain.n)):
        m, h, inertia = out[j]
        p = chain.placements[j]
        if p.joint == PRISMATIC:
            moved = (sp.S.Zero, sp.zeros(3, 1), inertia)
            out[j] = (m, h, sp.zeros(3, 3))
        else:
            yy = inertia[1, 1]
            moved = (m, sp.Matrix([0, 0, h[2]]), sp.diag(yy, yy, 0))
            kept = inertia - sp.diag(yy, yy, 0)
            out[j] = (sp.S.Zero, sp.Matrix([h[0], h[1], 0]), kept)
        if j:
            pm, ph, pi = out[j - 1]
            mm, mh, mi = moved
            moved_h, shifted = moved_inertia(mm, mh, mi, sp.Matrix(p.rotation), sp.Matrix(p.origin))
            out[j - 1] = (_tidy(pm + mm), (ph + moved_h).applyfunc(_tidy), (pi + shifted).applyfunc(_tidy))
    return tuple((_tidy(m), h.applyfunc(_tidy), i.applyfunc(_tidy)) for m, h, i in out)


def _tidy(e):
    return _integral_floats(folded(sp.expand(e)))


# -- the generated functions the engine builds ----------------------------------------------------



def joint_frames(chain: Chain, robot: Robot, rec: Recorder, base: tuple | None = None) -> list:
    """(R, o) of every joint frame in the base frame, as names: R_i = R_{i-1} R Rz(angle),
    o_i = o_{i-1} + R_{i-1} p (+ the slide of a prismatic joint along its axis). On a tree the
    parent's frame takes the place of frame i-1; `base` is the base frame's (R, o) in the world
    (default: the identity, the base frame itself)."""
    recursion = Recursion(chain, robot, rec, barycentric=False, bodies=((0, sp.zeros(3, 1), sp.zeros(3, 3)),) * chain.n)
    start = base or (sp.eye(3), sp.zeros(3, 1))
    frames: list = []
    for i, p in enumerate(chain.placements):
        parent = chain.parents[i] if chain.parents else i - 1
        rotation, origin = frames[parent] if parent >= 0 else start
        origin = rec.vector(origin + rotation * sp.Matrix(p.origin))
        rotation = named_matrix(rec, rotation * sp.Matrix(p.rotation))
        if p.joint == PRISMATIC:
            origin = rec.vector(origin + rotation[:, 2] * p.gain * robot.q[i])
        else:
            c, s = recursion.joint_trig(i)
            rotation = sp.Matrix.hstack(rec.vector(c * rotation[:, 0] + s * rotation[:, 1]),
                                        rec.vector(c * rotation[:, 1] - s * rotation[:, 0]), rotation[:, 2])
        frames.append((rotation, origin))
    return frames


def named_matrix(rec, m):
    """The matrix m with every entry a named intermediate of `rec`."""
    return sp.Matrix(m.rows, m.cols, [rec.name(e) for e in m])


def forward_kinematics(chain: Chain, robot: Robot) -> tuple:
    """(recorder, T): the tool pose in the base frame, a product of named factors."""
    rec = Recorder()
    rotation, origin = joint_frames(chain, robot, rec)[-1]
    tool = sp.Matrix(chain.tool)
    pose = sp.eye(4)
    pose[:3, :3] = named_matrix(rec, rotation * tool[:3, :3])
    pose[:3, 3] = rec.vector(origin + rotation * tool[:3, 3])
    return rec, pose


def jacobian(chain: Chain, robot: Robot) -> tuple:
    """(recorder, J): the geometric Jacobian [J_v; J_omega] of the tool origin in the base frame;
    joint j moves along or about the z axis of its joint frame."""
    rec = Recorder()
    frames = joint_frames(chain, robot, rec)
    rotation, origin = frames[-1]
    tool = rec.vector(origin + rotation * sp.Matrix(chain.tool)[:3, 3])
    out = sp.zeros(6, chain.n)
    for j, (p, (r, o)) in enumerate(zip(chain.placements, frames)):
        z = r[:, 2] * p.gain
        if p.joint == PRISMATIC:
            out[:3, j] = z
        else:
            out[:3, j] = rec.vector(z.cross(rec.vector(tool - o)))
            out[3:, j] = z
    return rec, out


@lru_cache(maxsize=16)
def customizable_chain(robot: Robot) -> Chain | None:
    """The robot's chain, or None when the engine cannot take it (a parameter as an angle)."""
    try:
        return chain(robot)
    except NotCustomizable:
        return None


def _symbolic_inertia(chain: Chain) -> bool:
    return any(not sp.sympify(x).is_number for b in chain.bodies for x in (b.m, *b.com, *b.inertia))


@lru_cache(maxsize=16)
def body_variants(chain: Chain, robot: Robot) -> tuple:
    """(barycentric, bodies) forms worth trying: regrouped barycentric data always; with symbolic
    inertial parameters also the centre-of-mass form, which reads the parameters as they are."""
    bary = tuple(body_form(b, True) for b in chain.bodies)
    variants: list[tuple[bool, tuple | None]] = [(True, regrouped(chain, bary))]
    if _symbolic_inertia(chain):
        variants.append((False, None))
    return tuple(variants)


def function_candidates(name: str, robot: Robot, chain: Chain) -> list:
    """[(temporaries, reduced)] for the generated function `name` (inverse_dynamics, mass_matrix,
    nonlinear_effects, gravity), one per variant; [] for other functions."""
    zeros = [0] * chain.n
    calls: dict[str, dict[str, Any]] = {"inverse_dynamics": {}, "nonlinear_effects": {"qdd": zeros},
             "gravity": {"qd": zeros, "qdd": zeros, "friction": False}}
    if name in ("forward_kinematics", "jacobian"):
        rec, value = (forward_kinematics if name == "forward_kinematics" else jacobian)(chain, robot)
        return [program_parts(rec, list(value))]
    out = []
    for barycentric, bodies in body_variants(chain, robot):
        if name in calls:
            recursion = Recursion(chain, robot, barycentric=barycentric, bodies=bodies)
            rec, tau = inverse_dynamics(chain, robot, recursion, **calls[name])
            out.append(program_parts(rec, tau))
        elif name == "mass_matrix":
            rec, m = _columns(chain, robot, barycentric, bodies)
            out.append(program_parts(rec, list(m)))
            if barycentric:
                rec, m = mass_matrix_composite(chain, robot, bodies)
                out.append(program_parts(rec, list(m)))
    return out


def _columns(chain, robot, barycentric, bodies):
    rec, n = Recorder(), chain.n
    columns = []
    for j in range(n):
        recursion = Recursion(chain, robot, rec, barycentric, bodies)
        columns.append(recursion.joint_forces(robot.q, [0] * n, [int(k == j) for k in range(n)], gravity=False))
    return rec, sp.Matrix(n, n, lambda i, j: columns[min(i, j)][max(i, j)])


def _builder(name: str):
    return lambda robot, chain: function_candidates(name, robot, chain)


# The generated functions this module builds: name -> builder(robot, chain) -> [(temporaries, outputs)],
# one candidate per variant (derive.lowering.catalogue collects the tables, the lowering costs them).
FUNCTIONS = {name: _builder(name) for name in ("forward_kinematics", "jacobian", "inverse_dynamics", "mass_matrix",
                                               "nonlinear_effects", "gravity")}
ENGINE_FUNCTIONS = tuple(FUNCTIONS)

# The link-level steps the tree's recursion (derive.algorithms.tree) shares with the chain's
LinkMotion = _Link
named_symmetric = _symmetric
unit_load = _unit_load
load_to_parent = _to_parent
carried_composite = _carried
