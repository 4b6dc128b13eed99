"""Symbolic base parameters: the minimal set of combinations of the standard parameters that the joint
torques determine, in closed form, with the robot's geometric parameters left symbolic.

Conventions are those of `derive.identification`: the standard vector phi has, per link i,
STANDARD_FIELDS = (M, MX, MY, MZ, XX, XY, XZ, YY, YZ, ZZ, FV, FC, IA) (names M1, MX1, ...): mass, first
moments m c, inertia about the origin of link frame i (DH frame i, or a URDF link's own frame) in its axes,
viscous and Coulomb friction and armature of joint i. tau = Y_std(q, qd, qdd) phi = Y_b beta with
Y_b = Y_std[:, independent] and beta_k = phi_{independent[k]} + sum_j X_kj phi_j.

Method (exact linear algebra, Gautier's numerical method made exact):

1. Y_std is the customized recursion's own (`standard_regressor`: the derivatives of its recorded
   joint forces with respect to phi, on `derive.algorithms.placement.chain(robot)`, so DH rows and
   URDF joints alike), recorded once and evaluated (derive.algorithms.evaluation) with each entry in
   the polynomial ring QQ[geometric parameters], at exact states: each revolute joint's (cos, sin) a
   rational point ((1 - t^2)/(1 + t^2), 2t/(1 + t^2)) of the unit circle, every prismatic q, qd, qdd
   rational. Rows of many states are stacked.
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
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

import numpy as np
import sympy as sp
from sympy.polys.domains import GF, QQ
from sympy.polys.matrices import DomainMatrix
from sympy.polys.rings import ring

from derive.algorithms.customized import Recorder, Recursion
from derive.algorithms.differentiation import forward_mode
from derive.algorithms.evaluation import CompiledProgram, compile_program, evaluate
from derive.algorithms.placement import Chain, chain
from derive.ir import BaseParameters
from derive.model import REVOLUTE, Robot
from derive.model.inertia import NSL, STANDARD_FIELDS, moved_inertia, standard_names, tensor
from derive.simplification import trig_pairs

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
# the standard regressor: the customized recursion, recorded once, evaluated over any number type
# ---------------------------------------------------------------------------------------------

INERTIAL = 10  # the first ten fields of each link: the rigid body's own


def standard_symbols(n: int) -> tuple:
    """phi as symbols M1, MX1, ..., IA<n>, link by link."""
    return tuple(sp.Symbol(name, real=True) for name in standard_names(n))


def moved_barycentric(m, h, inertia, pose) -> tuple:
    """(m, h', I') of a body given in frame F by its mass, first moment h and inertia about F's
    origin, in a frame J where F has `pose` (4x4, x_J = E x_F + t): h' = E h + m t and
    I' = E I E^T + 2 (t . Eh) 1 - (Eh t^T + t Eh^T) + m (|t|^2 1 - t t^T) (parallel axes)."""
    pose = sp.Matrix(pose)
    first, about = moved_inertia(m, sp.Matrix(h), sp.Matrix(inertia), pose[:3, :3], pose[:3, 3])
    return m, first.applyfunc(sp.expand), about.applyfunc(sp.expand)


def standard_bodies(chain: Chain, phi: tuple) -> tuple:
    # each link's standard parameters (in its frame) as the engine's barycentric body (joint frame)
    bodies = []
    for i, pose in enumerate(chain.frames):
        m, mx, my, mz, xx, xy, xz, yy, yz, zz = phi[NSL * i:NSL * i + INERTIAL]
        bodies.append(moved_barycentric(m, sp.Matrix([mx, my, mz]), tensor((xx, xy, xz, yy, yz, zz)), pose))
    return tuple(bodies)


@lru_cache(maxsize=16)
def standard_regressor(chain: Chain, robot: Robot) -> tuple:
    """(recorder, Y): the n x 13n standard regressor of the robot's q, qd, qdd as names of one
    recorded program of the customized recursion (columns in `standard_symbols` order): the
    derivatives of its joint forces with respect to the standard parameters (forward mode). Built
    once per robot, for the generated regressor and for the base parameters; read it, don't add to
    its recorder."""
    n = chain.n
    phi = standard_symbols(n)
    recursion = Recursion(chain, robot, Recorder(), barycentric=True, bodies=standard_bodies(chain, phi))
    tau = recursion.joint_forces(robot.q, robot.qd, robot.qdd, friction=False)
    inertial = [s for k, s in enumerate(phi) if k % NSL < INERTIAL]
    rigid = forward_mode(recursion.rec, tau, inertial, {s: {s: 1} for s in inertial})
    y = sp.zeros(n, len(phi))
    for k, s in enumerate(inertial):
        y[:, phi.index(s)] = rigid[:, k]
    for i in range(n):  # friction and armature act on their own joint alone
        base = NSL * i
        y[i, base + 10], y[i, base + 11], y[i, base + 12] = robot.qd[i], sp.sign(robot.qd[i]), robot.qdd[i]
    return recursion.rec, y


@dataclass(frozen=True)
class _Regressor:
    """The standard regressor as a compiled program, its geometric symbols (sorted by name), the
    symbols of the gravity vector alone (g), and whether the chain's constant rotations have floats."""

    program: CompiledProgram
    robot: Robot
    geometric: tuple
    gravity_only: tuple
    float_rotation: bool


@lru_cache(maxsize=16)
def _regressor_program(robot: Robot) -> _Regressor:
    c = chain(robot)
    rec, y = standard_regressor(c, robot)
    program = compile_program(rec.assignments, list(y))
    constants = [x for p in c.placements for x in (*p.rotation, *p.origin, p.offset, p.gain)]
    constants += [x for frame in c.frames for x in frame]
    geometric = set().union(*(sp.sympify(x).free_symbols for x in constants))
    gravity = set().union(*(sp.sympify(x).free_symbols for x in c.gravity)) - geometric
    rotations = [x for p in c.placements for x in (*p.rotation, p.offset)] + [x for f in c.frames for x in f[:3, :3]]
    floats = any(sp.sympify(x).atoms(sp.Float) for x in rotations)
    return _Regressor(program, robot, tuple(sorted(geometric, key=lambda s: s.name)),
                      tuple(sorted(gravity, key=lambda s: s.name)), floats)


def _rows(reg: _Regressor, state, symbol_value, number) -> list:
    """Y_std (n rows of 13 n entries) at one state: per joint the (cos, sin) of a revolute q or the
    prismatic q, then the qd, qdd and sign(qd) lists, all in the number type; `symbol_value` gives
    each geometric or gravity symbol's value, `number` each constant's."""
    robot = reg.robot
    pos, qd, qdd, sgn = state
    values = {s: symbol_value(s) for s in (*reg.geometric, *reg.gravity_only)}
    trig = {q: (c, s) for q, c, s in trig_pairs(robot)}
    for k, link in enumerate(robot.links):
        if link.q in trig:
            c, s = trig[link.q]
            values[c], values[s] = pos[k]
        else:
            values[link.q] = pos[k]
        values[robot.qd[k]], values[robot.qdd[k]], values[sp.sign(robot.qd[k])] = qd[k], qdd[k], sgn[k]
    flat = evaluate(reg.program, values, number)
    n = robot.n
    return [flat[i * n * NSL:(i + 1) * n * NSL] for i in range(n)]


# ---------------------------------------------------------------------------------------------
# exact path
# ---------------------------------------------------------------------------------------------


def _rational(expr: sp.Expr) -> tuple:
    """(expr with every Float replaced by its decimal's exact rational, whether there was one)."""
    expr = sp.sympify(expr)
    floats = expr.atoms(sp.Float)
    return expr.xreplace({f: sp.Rational(str(f)) for f in floats}), bool(floats)


_TANGENTS = tuple(Fraction(a, b) for a, b in ((0, 1), (1, 1), (-1, 1), (2, 1), (-2, 1), (1, 2), (-1, 2), (3, 1), (-3, 1),
                                              (1, 3), (-1, 3)))


def _exact_states(robot: Robot, rng: random.Random) -> tuple:
    # per joint: (cos, sin) of a revolute q, or q of a prismatic joint; qd, qdd, sign(qd)
    pos: list[tuple | Fraction] = []
    qd, qdd, sgn = [], [], []
    for link in robot.links:
        if link.joint == REVOLUTE:
            t = rng.choice(_TANGENTS)
            pos.append(((1 - t * t) / (1 + t * t), 2 * t / (1 + t * t)))
        else:
            pos.append(Fraction(rng.randint(-9, 9), rng.choice((1, 2, 5))))
        v = rng.choice([-1, 1]) * rng.randint(1, 9)
        qd.append(Fraction(v))
        qdd.append(Fraction(rng.randint(-9, 9)))
        sgn.append(1 if v > 0 else -1)
    return pos, qd, qdd, sgn


def _exact(reg: _Regressor) -> tuple:
    """(independent, dependent, X as sympy rows): the exact path of the module docstring.

    The recorded recursion is evaluated on the same exact states twice: modulo PRIME with the geometry at a random
    rational point (cheap integers: the rank, the greedy pivots, and X at that point, whose zero pattern is
    the support of each dependent column's combination), one in QQ[geometry] (only for the rows needed). Each
    dependent column is then solved on its own support over QQ(geometry): small systems, not one NB x NB one."""
    robot, geometric, others = reg.robot, reg.geometric, reg.gravity_only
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

    def ring_rows_at(state) -> list:
        return _rows(reg, _state_in(to_ring, state), to_ring, to_ring)

    n, ns = robot.n, robot.n * NSL
    states: list = []
    gf_rows: list = []

    def sample(count):
        for _ in range(count):
            states.append(_exact_states(robot, rng))
            gf_rows.extend(_rows(reg, _state_in(to_gf, states[-1]), to_gf, to_gf))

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
            ring_rows[state] = ring_rows_at(states[state])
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
        row_set = ring_rows_at(_exact_states(robot, rng))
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


def _float_states(robot: Robot, rng: np.random.Generator) -> tuple:
    pos: list[tuple | float] = []
    for link in robot.links:
        if link.joint == REVOLUTE:
            angle = rng.uniform(-np.pi, np.pi)
            pos.append((float(np.cos(angle)), float(np.sin(angle))))
        else:
            pos.append(float(rng.uniform(-1, 1)))
    qd = [float(v) for v in rng.standard_normal(robot.n)]
    qdd = [float(v) for v in rng.standard_normal(robot.n)]
    return pos, qd, qdd, [float(np.sign(v)) for v in qd]


def _stacked(reg: _Regressor, states: list, values: Mapping) -> np.ndarray:
    """Y_std of every state, stacked state by state (rows n k .. n k + n - 1 for state k): one
    evaluation of the program over numpy arrays of all the states at once."""
    def column(entries):
        return np.array(entries, float)

    pos = [tuple(column(x) for x in zip(*p)) if isinstance(p[0], tuple) else column(p) for p in zip(*[s[0] for s in states])]
    batch = (pos, *([column(x) for x in zip(*[s[k] for s in states])] for k in (1, 2, 3)))
    rows = _rows(reg, batch, values.__getitem__, float)
    count = len(states)
    # an entry the program leaves constant (0, or qd_i alone) is a number: broadcast it to every state
    table = np.array([[np.broadcast_to(np.asarray(e, float), (count,)) for e in row] for row in rows])  # (n, ns, count)
    return table.transpose(2, 0, 1).reshape(count * reg.robot.n, -1)


def _numeric(reg: _Regressor) -> tuple:
    robot, geometric, others = reg.robot, reg.geometric, reg.gravity_only
    if geometric:
        raise NoBaseParameters(f"base parameters: the chain has float rotations and symbolic geometry "
                         f"{[s.name for s in geometric]}: give them values first (no exact path, see the module doc)")
    rng = np.random.default_rng(_SEED)
    values = {s: float(rng.uniform(5, 15)) for s in others}
    n, ns = robot.n, robot.n * NSL
    a = _stacked(reg, [_float_states(robot, rng) for _ in range(3 * ns // n + 10)], values)
    return greedy_columns(a, priority(n))


def greedy_columns(a: np.ndarray, order: Sequence[int]) -> tuple:
    """(independent, dependent, X as sympy rows) of a stacked float regressor `a` (rows: samples,
    columns: standard parameters): Gautier's numerical method, the greedy selection of the module
    docstring in `order` with the float fallback's tolerances, X by least squares."""
    ns = a.shape[1]
    norms = np.linalg.norm(a, axis=0)
    # a column of rounding noise (cos(pi/2) = 6e-17 where 0 is meant) is a zero column, not a direction
    norms[norms <= ZERO_COLUMN * norms.max()] = 0.0
    scaled = a / np.where(norms > 0, norms, 1.0) * (norms > 0)
    basis: list = []
    kept = []
    for c in order:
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


def _state_in(convert, state) -> tuple:
    """A state of Fractions with every number passed through `convert` (into the ring or modulo the prime)."""
    pos = [tuple(convert(x) for x in p) if isinstance(p, tuple) else convert(p) for p in state[0]]
    return pos, [convert(x) for x in state[1]], [convert(x) for x in state[2]], [convert(x) for x in state[3]]


def base_parameters(robot: Robot) -> BaseParameters:
    """The base parameters of `robot` (see the module docstring for the method and the selection rule):
    exact, with the geometric parameters symbolic, unless the chain's rotations have float entries (then the
    numerical fallback, `exact` False)."""
    reg = _regressor_program(robot)
    exact = not reg.float_rotation
    independent, dependent, x = (_exact if exact else _numeric)(reg)
    return assembled(standard_symbols(robot.n), independent, dependent, x, exact)


def assembled(standard: tuple, independent, dependent, x, exact: bool) -> BaseParameters:
    """The BaseParameters of the selection (independent, dependent, X) over the symbols `standard`:
    beta_k = phi_{independent[k]} + sum_j X_kj phi_{dependent[j]}."""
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
    reg = _regressor_program(robot)
    missing = [s.name for s in (*reg.geometric, *reg.gravity_only) if s.name not in values]
    if missing:
        raise ValueError(f"standard_regressor_numeric: no value for {missing}")
    pos = [(float(np.cos(qi)), float(np.sin(qi))) if link.joint == REVOLUTE else float(qi) for link, qi in zip(robot.links, q)]
    state = (pos, [float(v) for v in qd], [float(v) for v in qdd], [float(np.sign(v)) for v in qd])
    return np.array(_rows(reg, state, lambda s: float(values[s.name]), float), float)
