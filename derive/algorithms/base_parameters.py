"""Symbolic base parameters: the minimal set of combinations of the standard parameters that the joint
torques determine, in closed form, with the robot's geometric parameters left symbolic.

Conventions are those of `derive.identification`: the standard vector phi has, per link i,
STANDARD_FIELDS = (M, MX, MY, MZ, XX, XY, XZ, YY, YZ, ZZ, FV, FC, IA) (names M1, MX1, ...): mass, first
moments m c, inertia about the origin of link frame i (DH frame i, or a URDF link's own frame) in its axes,
viscous and Coulomb friction and armature of joint i. tau = Y_std(q, qd, qdd) phi = Y_b beta with
Y_b = Y_std[:, independent] and beta_k = phi_{independent[k]} + sum_j X_kj phi_j.

Method (exact linear algebra, Gautier's numerical method made exact):

1. Y_std is evaluated by a Newton-Euler recursion on `derive.placement.chain(robot)` (so DH rows and
   URDF joints alike), with each entry in the polynomial ring QQ[geometric parameters], at exact
   states: each revolute joint's (cos, sin) a rational point ((1 - t^2)/(1 + t^2), 2t/(1 + t^2)) of the
   unit circle, every prismatic q, qd, qdd rational. Rows of many states are stacked.
2. The independent columns are chosen at a random rational value of the geometric parameters by exact
   Gaussian elimination, greedily in a fixed priority order (`priority`): links from the base to the
   tool, within a link ZZ, XX, XY, XZ, YZ, MX, MY, MZ, YY, M, IA, FV, FC. A column is kept when it is
   independent of the columns kept before it (the pivots of the reduced row echelon form). So a
   parameter of a later link is grouped into those of earlier links (M2 into ZZ1, as in Khalil and
   Dombre's rules), YY, MZ and M are the first to go within a link, and armature is grouped into an
   inertia (ZZ1R = ZZ1 + IA1 + ...). The rank is the generic one (Schwartz-Zippel: a random point is
   generic with probability 1; states are added until the rank stops growing).
3. X solves Y_std[:, dependent] = Y_b X exactly over the fraction field QQ(geometric parameters). Steps 1
   and 2 run modulo a 61-bit prime (PRIME) at the random point, which also gives X there, so the support of
   each dependent column's combination; each column is then solved on its support alone (small systems), on
   rows independent at the point. X is checked exactly on fresh states before it is returned, so a bad
   draw (a non-generic point or prime) raises instead of answering wrongly.

Symbols in the gravity vector that are not geometric (g) are set to a nonzero rational: the gravity terms
are linear in the gravity vector and of degree 0 in qd, qdd, so the dependencies cannot depend on them.
Numeric lengths written as decimals (0.4318) are taken as the decimal's exact rational and the resulting
coefficients are given back as floats.

Fallback: a chain whose constant rotations or joint offsets have float entries (a calibrated or URDF
robot: 4.9e-12 where a 0 is meant) has no exact rationals; it is treated numerically (random float states,
the same greedy order with a relative residual tolerance RANK_TOLERANCE on unit-norm columns, X by least
squares, entries below COEFFICIENT_TOLERANCE of their scale set to zero). Its geometry must be numeric.
"""
from __future__ import annotations

import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from fractions import Fraction

import numpy as np
import sympy as sp
from sympy.polys.domains import GF, QQ
from sympy.polys.matrices import DomainMatrix
from sympy.polys.rings import ring

from derive.algorithms.placement import Placement, chain
from derive.ir import BaseParameters
from derive.model import REVOLUTE, Robot
from derive.model.frames import constant_cos_sin, folded, rot_x
from derive.model.inertia import NSL, STANDARD_FIELDS, standard_names

# the within-link order in which columns are offered to the greedy selection (first = kept if possible)
LINK_PRIORITY = ("ZZ", "XX", "XY", "XZ", "YZ", "MX", "MY", "MZ", "YY", "M", "IA", "FV", "FC")
RANK_TOLERANCE = 1e-8  # float fallback: a unit-norm column whose residual is below this is dependent
ZERO_COLUMN = 1e-10  # float fallback: a column of norm below this times the largest one's is zero
COEFFICIENT_TOLERANCE = 1e-10  # float fallback: |X_kj| (columns scaled to unit norm) below this is 0
PRIME = 2 ** 61 - 1  # a Mersenne prime: the modulus of the rank computation
_SEED = 20240611  # states and the generic point: fixed, so every run gives the same answer


class NoBaseParameters(ValueError):
    """A chain whose base parameters are not derived: float rotations (no exact path) with symbolic
    geometry (which the numeric path cannot take)."""


def priority(nq: int) -> tuple:
    """The standard indices in the order the greedy selection takes them: links base to tool, within a link
    LINK_PRIORITY."""
    return tuple((i * NSL + STANDARD_FIELDS.index(f)) for i in range(nq) for f in LINK_PRIORITY)


# ---------------------------------------------------------------------------------------------
# the chain's constants, and a Newton-Euler recursion over any number type
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Joint:
    """One joint and link with sympy constants: placement (R, p), joint type and gain, the constant
    (cos, sin) of the offset, and link frame = joint frame * (E, t)."""

    joint: str
    gain: sp.Expr
    rotation: tuple  # 3x3, row-major
    origin: tuple
    offset: tuple  # (cos, sin) of the revolute offset
    e: tuple  # 3x3, row-major
    t: tuple


def _joints(robot: Robot) -> tuple:
    c = chain(robot)
    out = []
    for link, placement in zip(robot.links, c.placements):
        if link.is_dh:
            # DH frame i = joint frame i * Tx(a) Rx(alpha) (derive.placement._standard_row)
            e = rot_x(*constant_cos_sin(link.alpha))
            t = sp.Matrix([folded(link.a), 0, 0])
        else:
            # the link frame is the joint frame turned back by Q (axis = Q z) (derive.placement._joint_origin)
            _, q = Placement(link.joint, link.q, sp.S.One, sp.ImmutableMatrix(sp.eye(3)), sp.ImmutableMatrix([0, 0, 0]),
                             sp.S.Zero, sp.ImmutableMatrix(link.origin.axis)).along_z()
            e, t = q.T, sp.zeros(3, 1)
        out.append(_Joint(placement.joint, placement.gain, tuple(placement.rotation), tuple(placement.origin),
                          constant_cos_sin(placement.offset) if placement.joint == REVOLUTE else (1, 0),
                          tuple(folded(x) for x in e), tuple(folded(x) for x in t)))
    return tuple(out), c.gravity


def _matvec(m, v):
    return [m[3 * r] * v[0] + m[3 * r + 1] * v[1] + m[3 * r + 2] * v[2] for r in range(3)]


def _tmatvec(m, v):  # m^T v
    return [m[c] * v[0] + m[3 + c] * v[1] + m[6 + c] * v[2] for c in range(3)]


def _matmul(a, b):
    return [sum((a[3 * r + k] * b[3 * k + c] for k in range(1, 3)), a[3 * r] * b[c]) for r in range(3) for c in range(3)]


def _cross(u, v):
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]


def _add(u, v):
    return [a + b for a, b in zip(u, v)]


def _sub(u, v):
    return [a - b for a, b in zip(u, v)]


def _scale(u, k):
    return [a * k for a in u]


def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


# unit symmetric matrices of XX, XY, XZ, YY, YZ, ZZ (row-major index pairs)
_UNIT_INERTIA = (((0, 0),), ((0, 1), (1, 0)), ((0, 2), (2, 0)), ((1, 1),), ((1, 2), (2, 1)), ((2, 2),))


def _link_wrenches(u, ud, a, zero):
    """(f, n) of a link about its frame's origin, in its axes, per unit barycentric parameter (M, MX, MY, MZ,
    XX, XY, XZ, YY, YZ, ZZ): f = m a + ud x h + u x (u x h), n = I ud + u x (I u) + h x a."""
    out = [(list(a), [zero, zero, zero])]
    for k in range(3):
        h = [zero, zero, zero]
        h[k] = zero + 1
        out.append((_add(_cross(ud, h), _cross(u, _cross(u, h))), _cross(h, a)))
    for pairs in _UNIT_INERTIA:
        iud, iu = [zero, zero, zero], [zero, zero, zero]
        for r, c in pairs:
            iud[r] = iud[r] + ud[c]
            iu[r] = iu[r] + u[c]
        out.append(([zero, zero, zero], _add(iud, _cross(u, iu))))
    return out


def _regressor(joints, gravity, state, zero) -> list:
    """Y_std (n rows of 13 n entries) at one state: `joints` with entries in the number type, `state` per
    joint (c, s) of the revolute angle or q of the prismatic one, then qd, qdd, sign(qd) lists.

    Vectors in base axes; w, wd and a (acceleration of the joint frame's origin, gravity as the base's
    acceleration -g) are propagated outward; each link's wrench per parameter is projected on the axes of
    the joints before it: tau_i = gain_i z_i . (n + (O - o_i) x f) (revolute) or gain_i z_i . f."""
    pos, qd, qdd, sgn = state
    n = len(joints)
    rot = [zero + 1, zero, zero, zero, zero + 1, zero, zero, zero, zero + 1]
    o, w, wd, acc = [zero] * 3, [zero] * 3, [zero] * 3, [-g for g in gravity]
    axes, origins = [], []
    rows = [[zero] * (n * NSL) for _ in range(n)]
    for k, jt in enumerate(joints):
        rk = _matmul(rot, jt.rotation)
        ok = _add(o, _matvec(rot, jt.origin))
        z = [rk[2], rk[5], rk[8]]
        if jt.joint == REVOLUTE:
            c, s = pos[k]
            r = _sub(ok, o)
            acc = _add(acc, _add(_cross(wd, r), _cross(w, _cross(w, r))))
            wd = _add(_add(wd, _scale(z, jt.gain * qdd[k])), _cross(w, _scale(z, jt.gain * qd[k])))
            w = _add(w, _scale(z, jt.gain * qd[k]))
            # (c, s) is of the whole angle offset + gain q: Rz(offset) Rz(gain q) in one
            rk = _matmul(rk, [c, -s, zero, s, c, zero, zero, zero, zero + 1])
        else:
            ok = _add(ok, _scale(z, jt.gain * pos[k]))
            r = _sub(ok, o)
            acc = _add(_add(acc, _add(_cross(wd, r), _cross(w, _cross(w, r)))),
                       _add(_scale(_cross(w, z), 2 * jt.gain * qd[k]), _scale(z, jt.gain * qdd[k])))
        rot, o = rk, ok
        axes.append(z)
        origins.append(o)
        rl = _matmul(rot, jt.e)
        arm = _matvec(rot, jt.t)  # link-frame origin - joint-frame origin
        big_o = _add(o, arm)
        al = _tmatvec(rl, _add(acc, _add(_cross(wd, arm), _cross(w, _cross(w, arm)))))
        ul, udl = _tmatvec(rl, w), _tmatvec(rl, wd)
        wrenches = _link_wrenches(ul, udl, al, zero)
        for i in range(k + 1):
            zl = _tmatvec(rl, axes[i])
            gain = joints[i].gain
            if joints[i].joint == REVOLUTE:
                lever = _cross(zl, _tmatvec(rl, _sub(big_o, origins[i])))
                values = [(_dot(zl, nn) + _dot(f, lever)) * gain for f, nn in wrenches]
            else:
                values = [_dot(zl, f) * gain for f, _ in wrenches]
            rows[i][k * NSL:k * NSL + 10] = values
        rows[k][k * NSL + 10] = zero + qd[k]
        rows[k][k * NSL + 11] = zero + sgn[k]
        rows[k][k * NSL + 12] = zero + qdd[k]
    return rows


# ---------------------------------------------------------------------------------------------
# exact path
# ---------------------------------------------------------------------------------------------


def _has_float_rotation(joints) -> bool:
    return any(sp.sympify(x).atoms(sp.Float) for jt in joints for x in (*jt.rotation, *jt.offset, *jt.e))


def _rational(expr: sp.Expr) -> tuple:
    """(expr with every Float replaced by its decimal's exact rational, whether there was one)."""
    expr = sp.sympify(expr)
    floats = expr.atoms(sp.Float)
    return expr.xreplace({f: sp.Rational(str(f)) for f in floats}), bool(floats)


def _geometry(joints, gravity) -> tuple:
    """(geometric symbols sorted by name, gravity-only symbols sorted by name)."""
    geometric: set = set()
    for jt in joints:
        for x in (*jt.rotation, *jt.origin, *jt.offset, *jt.e, *jt.t, jt.gain):
            geometric |= sp.sympify(x).free_symbols
    other: set = set()
    for g in gravity:
        other |= sp.sympify(g).free_symbols - geometric
    return tuple(sorted(geometric, key=lambda s: s.name)), tuple(sorted(other, key=lambda s: s.name))


# tangents of half angles whose points of the unit circle ((1 - t^2)/(1 + t^2), 2t/(1 + t^2)) have denominators
# 1, 2, 5, 10 only: with decimal lengths the rationals stay short (elimination cost grows with their size)
_TANGENTS = tuple(Fraction(a, b) for a, b in ((0, 1), (1, 1), (-1, 1), (2, 1), (-2, 1), (1, 2), (-1, 2), (3, 1), (-3, 1),
                                              (1, 3), (-1, 3)))


def _exact_states(joints, rng: random.Random) -> tuple:
    # per joint: (cos, sin) of a revolute angle, or q of a prismatic joint
    pos: list[tuple | Fraction] = []
    qd, qdd, sgn = [], [], []
    for jt in joints:
        if jt.joint == REVOLUTE:
            t = rng.choice(_TANGENTS)
            pos.append(((1 - t * t) / (1 + t * t), 2 * t / (1 + t * t)))
        else:
            pos.append(Fraction(rng.randint(-9, 9), rng.choice((1, 2, 5))))
        v = rng.choice([-1, 1]) * rng.randint(1, 9)
        qd.append(Fraction(v))
        qdd.append(Fraction(rng.randint(-9, 9)))
        sgn.append(1 if v > 0 else -1)
    return pos, qd, qdd, sgn


def _state_in(convert, state) -> tuple:
    """A state of Fractions with every number passed through `convert` (into the ring or modulo the prime)."""
    pos = [tuple(convert(x) for x in p) if isinstance(p, tuple) else convert(p) for p in state[0]]
    return pos, [convert(x) for x in state[1]], [convert(x) for x in state[2]], [convert(x) for x in state[3]]


def _joints_in(convert, joints) -> list:
    return [replace(jt, gain=convert(jt.gain), rotation=tuple(map(convert, jt.rotation)),
                    origin=tuple(map(convert, jt.origin)), offset=tuple(map(convert, jt.offset)),
                    e=tuple(map(convert, jt.e)), t=tuple(map(convert, jt.t))) for jt in joints]


def _exact(robot: Robot, joints, gravity) -> tuple:
    """(independent, dependent, X as sympy rows): the exact path of the module docstring.

    Two copies of the recursion run on the same exact states: one modulo PRIME with the geometry at a random
    rational point (cheap integers: the rank, the greedy pivots, and X at that point, whose zero pattern is
    the support of each dependent column's combination), one in QQ[geometry] (only for the rows needed). Each
    dependent column is then solved on its own support over QQ(geometry): small systems, not one NB x NB one."""
    geometric, others = _geometry(joints, gravity)
    rng = random.Random(_SEED)
    gravity_values = {s: sp.Rational(rng.randint(1, 50), rng.randint(1, 7)) for s in others}
    point = {s: sp.Rational(rng.randint(2, 97), rng.randint(1, 13)) for s in geometric}
    had_float = False

    def rational(x) -> sp.Expr:
        nonlocal had_float
        x, f = _rational(sp.sympify(x).xreplace(gravity_values))
        had_float |= f
        return x

    # the ring's generators are the robot's own symbols (a ring needs one: a dummy for numeric geometry)
    r, *_ = ring(list(geometric) or [sp.Dummy("unused")], QQ)
    gf = GF(PRIME)

    def to_ring(x):
        if isinstance(x, Fraction):
            return r(QQ(x.numerator, x.denominator))
        x = rational(x)
        return r.from_expr(x) if x.free_symbols else r(QQ(int(sp.numer(x)), int(sp.denom(x))))

    def to_gf(x):
        x = sp.Rational(x.numerator, x.denominator) if isinstance(x, Fraction) else rational(x).xreplace(point)
        return gf(int(sp.numer(x))) / gf(int(sp.denom(x)))

    ring_joints, ring_gravity = _joints_in(to_ring, joints), [to_ring(x) for x in gravity]
    gf_joints, gf_gravity = _joints_in(to_gf, joints), [to_gf(x) for x in gravity]
    n, ns = robot.n, robot.n * NSL
    states: list = []
    gf_rows: list = []

    def sample(count):
        for _ in range(count):
            states.append(_exact_states(joints, rng))
            gf_rows.extend(_regressor(gf_joints, gf_gravity, _state_in(to_gf, states[-1]), gf(0)))

    def rref(matrix_rows, columns):
        m = DomainMatrix([[row[c] for c in columns] for row in matrix_rows], (len(matrix_rows), len(columns)), gf)
        return m.rref()

    # rank and pivots modulo the prime: a wrong answer (probability about rows / PRIME) could only make the
    # exact check below fail, never pass wrongly
    order = list(priority(n))
    sample(ns // n + 3)
    pivots = rref(gf_rows, order)[1]
    while True:  # add states until the generic rank stops growing
        sample(3)
        more = rref(gf_rows, order)[1]
        if len(more) == len(pivots):
            break
        pivots = more
    independent = sorted(order[p] for p in pivots)
    dependent = [c for c in range(ns) if c not in set(independent)]
    nb = len(independent)
    reduced, _ = rref(gf_rows, independent + dependent)  # [I X_p; 0 0]: X at the point, modulo the prime
    field = r.to_domain().get_field() if geometric else QQ

    ring_rows: dict = {}

    def ring_row(k: int) -> list:
        state = k // n
        if state not in ring_rows:
            ring_rows[state] = _regressor(ring_joints, ring_gravity, _state_in(to_ring, states[state]), r(0))
        return ring_rows[state][k % n]

    def lift(x):
        return field.convert(x) if geometric else QQ.convert(x.coeff(1)) if x else QQ(0)

    x = [[field.zero] * len(dependent) for _ in range(nb)]
    for j, d in enumerate(dependent):
        support = [k for k in range(nb) if reduced.rep.getitem(k, nb + j)]
        if not support:
            continue  # a zero column
        columns = [independent[k] for k in support]
        chosen = rref([[row[c] for row in gf_rows] for c in columns], range(len(gf_rows)))[1]
        a = DomainMatrix([[lift(ring_row(k)[c]) for c in columns] for k in chosen], (len(support),) * 2, field)
        b = DomainMatrix([[lift(ring_row(k)[d])] for k in chosen], (len(support), 1), field)
        solution = a.lu_solve(b)
        for i, k in enumerate(support):
            x[k][j] = solution.rep.getitem(i, 0)
    # the exact check, on states not used: Y_dep = Y_b X
    for _ in range(3):
        row_set = _regressor(ring_joints, ring_gravity, _state_in(to_ring, _exact_states(joints, rng)), r(0))
        for row in row_set:
            yb = [lift(row[c]) for c in independent]
            for j, d in enumerate(dependent):
                total = sum((yb[k] * x[k][j] for k in range(nb) if x[k][j]), field.zero)
                if total != lift(row[d]):
                    raise RuntimeError("base parameters: an exact dependency fails on a fresh state (rank not generic?)")
    coefficients = [[_tidy(sp.sympify(field.to_sympy(c)), had_float) if c else sp.S.Zero for c in row] for row in x]
    return independent, dependent, coefficients


def _tidy(c: sp.Expr, as_float: bool) -> sp.Expr:
    c = sp.cancel(c)
    if as_float:
        c = c.xreplace({x: sp.Float(x, 15) for x in c.atoms(sp.Rational) if not x.is_Integer})
    return c


# ---------------------------------------------------------------------------------------------
# float fallback
# ---------------------------------------------------------------------------------------------


def _float_joints(joints, values: Mapping) -> list:
    def num(x):
        x = sp.sympify(sp.sympify(x).xreplace(values))  # xreplace may hand back the value itself (a float)
        if x.free_symbols:
            raise ValueError(f"base parameters: no value for {sorted(s.name for s in x.free_symbols)} "
                             f"(a chain with float rotations is treated numerically: its geometry must be numbers)")
        return float(x)
    return [replace(jt, gain=num(jt.gain), rotation=tuple(map(num, jt.rotation)), origin=tuple(map(num, jt.origin)),
                    offset=tuple(map(num, jt.offset)), e=tuple(map(num, jt.e)), t=tuple(map(num, jt.t)))
            for jt in joints]


def _float_states(joints, rng: np.random.Generator) -> tuple:
    pos: list[tuple | float] = []
    for jt in joints:
        if jt.joint == REVOLUTE:
            angle = rng.uniform(-np.pi, np.pi)
            pos.append((float(np.cos(angle)), float(np.sin(angle))))
        else:
            pos.append(float(rng.uniform(-1, 1)))
    qd = [float(v) for v in rng.standard_normal(len(joints))]
    qdd = [float(v) for v in rng.standard_normal(len(joints))]
    return pos, qd, qdd, [float(np.sign(v)) for v in qd]


def _numeric(robot: Robot, joints, gravity) -> tuple:
    geometric, others = _geometry(joints, gravity)
    if geometric:
        raise NoBaseParameters(f"base parameters: the chain has float rotations and symbolic geometry "
                         f"{[s.name for s in geometric]}: give them values first (no exact path, see the module doc)")
    rng = np.random.default_rng(_SEED)
    values = {s: float(rng.uniform(5, 15)) for s in others}
    fj = _float_joints(joints, values)
    g = [float(sp.sympify(x).xreplace(values)) for x in gravity]
    n, ns = robot.n, robot.n * NSL
    a = np.array([row for _ in range(3 * ns // n + 10) for row in _regressor(fj, g, _float_states(fj, rng), 0.0)])
    norms = np.linalg.norm(a, axis=0)
    # a column of rounding noise (cos(pi/2) = 6e-17 where 0 is meant) is a zero column, not a direction
    norms[norms <= ZERO_COLUMN * norms.max()] = 0.0
    scaled = a / np.where(norms > 0, norms, 1.0) * (norms > 0)
    basis: list = []
    kept = []
    for c in priority(n):
        v = scaled[:, c].copy()
        for _ in range(2):  # Gram-Schmidt, twice (reorthogonalisation)
            for b in basis:
                v -= (b @ v) * b
        if norms[c] > 0 and np.linalg.norm(v) > RANK_TOLERANCE:
            basis.append(v / np.linalg.norm(v))
            kept.append(c)
    independent = sorted(kept)
    dependent = [c for c in range(ns) if c not in set(independent)]
    x_scaled, *_ = np.linalg.lstsq(scaled[:, independent], scaled[:, dependent], rcond=None)
    x_scaled[np.abs(x_scaled) < COEFFICIENT_TOLERANCE] = 0.0
    x = x_scaled * norms[dependent] / np.where(norms[independent] > 0, norms[independent], 1.0)[:, None]
    return independent, dependent, [[sp.Float(float(v)) if v else sp.S.Zero for v in row] for row in x]


# ---------------------------------------------------------------------------------------------
# public
# ---------------------------------------------------------------------------------------------


def base_parameters(robot: Robot) -> BaseParameters:
    """The base parameters of `robot` (see the module docstring for the method and the selection rule):
    exact, with the geometric parameters symbolic, unless the chain's rotations have float entries (then the
    numerical fallback, `exact` False)."""
    joints, gravity = _joints(robot)
    exact = not _has_float_rotation(joints)
    independent, dependent, x = (_exact if exact else _numeric)(robot, joints, gravity)
    standard = tuple(sp.Symbol(name, real=True) for name in standard_names(robot.n))
    beta, names = [], []
    for k, c in enumerate(independent):
        terms = [coef * standard[d] for coef, d in zip(x[k], dependent) if coef != 0]
        beta.append(sp.Add(standard[c], *terms))
        names.append(standard[c].name + ("R" if terms else ""))
    used = set().union(*(b.free_symbols for b in beta)) if beta else set()
    unidentifiable = tuple(s.name for s in standard if s not in used)
    return BaseParameters(standard, tuple(independent), tuple(names), tuple(beta), unidentifiable, exact)


def standard_regressor_numeric(robot: Robot, values: Mapping[str, float], q: Sequence[float], qd: Sequence[float],
                               qdd: Sequence[float]) -> np.ndarray:
    """Y_std (n, 13 n) at one state, in floats: tau = Y_std phi (phi in `derive.identification`'s order).
    `values` gives the robot's geometric parameters and g by name (others are ignored)."""
    joints, gravity = _joints(robot)
    subs = {p: float(values[p.name]) for p in robot.parameters if p.name in values}
    fj = _float_joints(joints, subs)
    g = [float(sp.sympify(x).xreplace(subs)) for x in gravity]
    pos: list[tuple | float] = []
    for jt, qi in zip(fj, q):
        if jt.joint == REVOLUTE:
            c0, s0 = jt.offset
            angle = jt.gain * float(qi)
            pos.append((c0 * np.cos(angle) - s0 * np.sin(angle), s0 * np.cos(angle) + c0 * np.sin(angle)))
        else:
            pos.append(float(qi))
    qd, qdd = [float(v) for v in qd], [float(v) for v in qdd]
    return np.array(_regressor(fj, g, (pos, qd, qdd, [float(np.sign(v)) for v in qd]), 0.0), float)


__all__ = [
    "BaseParameters",
    "COEFFICIENT_TOLERANCE",
    "NoBaseParameters",
    "LINK_PRIORITY",
    "RANK_TOLERANCE",
    "ZERO_COLUMN",
    "base_parameters",
    "priority",
    "standard_regressor_numeric",
]
