"""Forward dynamics without a numeric factorization: the articulated-body algorithm, M^-1 in
closed form, and the derivatives of forward dynamics, all recorded as customized straight-line code.

Three generated functions, each a list of candidate programs in the form of
`derive.customized.function_candidates` ((temporaries, reduced) after one CSE), for the lowering to
cost and choose:

- `forward_dynamics` (q, qd, tau -> qdd): Featherstone's articulated-body algorithm (RBDA ch. 7) in
  Khalil's classical form (*Modeling, Identification and Control of Robots*, ch. 9: accelerations
  of the joint-frame origins, so that only the angular velocities are needed, as in the inverse
  dynamics); or the composite-body M and the bias forces h of the engine, factored M = L^T D L by
  Featherstone's LTDL (RBDA ch. 6) in closed form and solved; or M^-1 (tau - h).
- `mass_matrix_inverse` (q -> M^-1): L^-1 D^-1 L^-T of the LTDL factors.
- `forward_dynamics_derivatives` (q, qd, tau -> dqdd/dq, dqdd/dqd, M^-1): Carpentier and Mansard's
  identities dqdd/dx = -M^-1 dtau/dx at qdd = FD(q, qd, tau), the inverse-dynamics derivatives
  differentiated forward on the same recorder (`derive.differentiation`).

Every entry is a named intermediate (`derive.customized.Recorder`): zeros and ones propagate,
numeric constants fold, and the inertial parameters are the engine's regrouped ones (which leave
tau(q, qd, qdd), hence M, h, their factors and qdd, unchanged).

Singular M: each program's reduced outputs end with the n pivots D_i (`PIVOTS`). For the
articulated-body algorithm D_i = S_i^T I^A_i S_i + Ia_i, the articulated inertia about joint i's
axis; for the LTDL the diagonal factor. Both are the same numbers: the pivots of M = L^T D L,
eliminating from the tool inwards (D_n = M_nn). M is singular (or too ill-conditioned to solve)
when some D_i is not above PIVOT_TOLERANCE times the largest |D_j|; the generated code checks the
pivots before it writes any output (a zero pivot makes later temporaries inf or NaN, which the
check also refuses) and then returns SINGULAR.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import sympy as sp

from derive.algorithms.customized import Recorder, Recursion, body_variants, mass_matrix_composite, program_parts
from derive.algorithms.derivatives import joint_seeds
from derive.algorithms.differentiation import forward_mode
from derive.algorithms.placement import PRISMATIC, Chain
from derive.ir import Candidate
from derive.model import Robot

PIVOTS = "D"  # the trailing n reduced outputs of every candidate: the pivots of M = L^T D L
METHODS = {"forward_dynamics": ("articulated_body", "ltdl_solve", "inverse_times_forces"),
           "mass_matrix_inverse": ("ltdl",),
           "forward_dynamics_derivatives": ("ltdl_solve", "inverse_times_forces")}
# Each method in words, for the generated code's documentation ("cholesky": the code templates' own
# factorization over the generated mass_matrix and nonlinear_effects, where it is cheaper)
METHOD_WORDS = {"articulated_body": "the articulated-body algorithm in closed form",
                "ltdl_solve": "an LTDL solve (M = L^T D L factored in closed form)",
                "inverse_times_forces": "M^-1 (tau - h) with M^-1 in closed form",
                "ltdl": "M^-1 = L^-1 D^-1 L^-T of M = L^T D L factored in closed form",
                "cholesky": "a Cholesky solve over mass_matrix and nonlinear_effects",
                "cholesky_inverse": "Cholesky solves over mass_matrix",
                "cholesky_derivatives": "Cholesky solves over mass_matrix, nonlinear_effects and "
                                        "inverse_dynamics_derivatives"}


class Factor(NamedTuple):
    """M = L^T D L: L unit lower triangular (n x n), the pivots D_i and their reciprocals."""

    L: sp.Matrix
    D: list
    Dinv: list


def tau_symbols(robot: Robot) -> tuple:
    """The joint forces, forward dynamics' input (symbols ``<q>_tau``)."""
    return tuple(sp.Symbol(f"{q.name}_tau", real=True) for q in robot.q)


def _regrouped(chain: Chain, robot: Robot) -> tuple:
    # the engine's regrouped barycentric bodies: the same tau(q, qd, qdd), fewer non-zero parameters
    return body_variants(chain, robot)[0][1]


# -- spatial algebra in (angular; linear) coordinates, joint frames --------------------------------

def _skew(v) -> sp.Matrix:
    return sp.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def _named_symmetric(rec: Recorder, m: sp.Matrix) -> sp.Matrix:
    # the upper triangle named, the lower one its mirror
    size = m.rows
    names = {}
    for r in range(size):
        for c in range(r, size):
            names[r, c] = names[c, r] = rec.name(m[r, c])
    return sp.Matrix(size, size, lambda r, c: names[r, c])


def _named(rec: Recorder, m: sp.Matrix) -> sp.Matrix:
    return sp.Matrix(m.rows, m.cols, [rec.name(e) for e in m])


def rigid_inertia(body: tuple) -> sp.Matrix:
    """The 6x6 spatial inertia [[I, H], [H^T, m 1]] about the joint-frame origin of a body given
    barycentrically (m, first moment h, inertia I about the origin), H = skew(h)."""
    m, h, inertia = body
    big = sp.zeros(6, 6)
    big[:3, :3], big[:3, 3:], big[3:, :3], big[3:, 3:] = inertia, _skew(h), _skew(h).T, m * sp.eye(3)
    return big


def _conjugated(rotate, block: sp.Matrix, symmetric: bool) -> sp.Matrix:
    # E X E^T with E applied to 3-vectors by `rotate`: E (E X)^T, transposed unless X is symmetric
    once = sp.Matrix.hstack(*[rotate(block[:, k]) for k in range(3)])
    twice = sp.Matrix.hstack(*[rotate(once[k, :].T) for k in range(3)])
    return twice if symmetric else twice.T


def _shifted(rec: Recorder, big: sp.Matrix, p) -> sp.Matrix:
    # the inertia about a point from which the old origin is at p (same axes): with P = skew(p),
    # C stays, B + P C, and A - (B + P C) P + P B^T
    p = sp.Matrix(p)
    if p == sp.zeros(3, 1):
        return big
    a, b, c, skew = big[:3, :3], big[:3, 3:], big[3:, 3:], _skew(p)
    y = _named(rec, b + skew * c)
    out = sp.zeros(6, 6)
    out[:3, :3] = _named_symmetric(rec, a - y * skew + skew * b.T)
    out[:3, 3:], out[3:, :3], out[3:, 3:] = y, y.T, c
    return out


def inertia_to_parent(recursion: Recursion, i: int, big: sp.Matrix, q: Sequence) -> sp.Matrix:
    """X^T I X: a 6x6 inertia (or articulated inertia) of joint frame i about its origin, in
    frame i-1 about its origin (a prismatic joint's slide, the joint's rotation, the placement's
    constant rotation and origin)."""
    rec, p = recursion.rec, recursion.chain.placements[i]
    if p.joint == PRISMATIC:
        big = _shifted(rec, big, (0, 0, p.gain * q[i]))
    else:
        big = _turned_inertia(recursion, i, big)
    rotation = sp.Matrix(p.rotation)

    def rotate(v):
        return rec.vector(rotation * sp.Matrix(v))
    out = sp.zeros(6, 6)
    out[:3, :3] = _named_symmetric(rec, _conjugated(rotate, big[:3, :3], True))
    out[:3, 3:] = _named(rec, _conjugated(rotate, big[:3, 3:], False))
    out[3:, :3] = out[:3, 3:].T
    out[3:, 3:] = _named_symmetric(rec, _conjugated(rotate, big[3:, 3:], True))
    return _shifted(rec, out, p.origin)


def _turned_inertia(recursion: Recursion, i: int, big: sp.Matrix) -> sp.Matrix:
    # Rz X Rz^T of each 3x3 block by joint i's angle: the xy block's symmetric part turns by the
    # double angle (its antisymmetric part not at all), the z column and row by the angle
    rec = recursion.rec
    c, s = recursion.joint_trig(i)
    double = (rec.name((c - s) * (c + s)), rec.name(2 * c * s))
    out = sp.zeros(6, 6)
    for rows, cols in ((slice(0, 3), slice(0, 3)), (slice(0, 3), slice(3, 6)), (slice(3, 6), slice(3, 6))):
        block = big[rows, cols]
        turned = _turned_block(recursion, i, double, block)
        out[rows, cols] = turned
        out[cols, rows] = turned.T
    return out


def _turned_block(recursion: Recursion, i: int, double: tuple, block: sp.Matrix) -> sp.Matrix:
    rec, name = recursion.rec, recursion.rec.name
    half = name((block[0, 0] - block[1, 1]) / 2)
    mean = name((block[0, 1] + block[1, 0]) / 2)
    twist = name((block[1, 0] - block[0, 1]) / 2)  # the antisymmetric part, which a rotation keeps
    t, m = _rotated(rec, double, half, mean)
    out = sp.zeros(3, 3)
    out[0, 0], out[1, 1] = name(block[0, 0] - half + t), name(block[1, 1] + half - t)
    out[0, 1], out[1, 0] = name(m - twist), name(m + twist)
    out[0, 2], out[1, 2] = (name(e) for e in recursion.turned(i, block[0, 2], block[1, 2], 1))
    out[2, 0], out[2, 1] = (name(e) for e in recursion.turned(i, block[2, 0], block[2, 1], 1))
    out[2, 2] = block[2, 2]
    return out


def _rotated(rec: Recorder, cos_sin: tuple, x, y) -> tuple:
    # (x, y) turned by the angle of (cos, sin); with both non-zero in Gauss's 3 multiplications
    c, s = cos_sin
    if x == 0 or y == 0:
        return c * x - s * y, s * x + c * y
    k = rec.name(c * (x + y))
    return k - y * rec.name(c + s), k + x * rec.name(s - c)


def force_to_parent(recursion: Recursion, i: int, wrench: sp.Matrix, q: Sequence) -> sp.Matrix:
    """X^T f: a wrench (moment; force) at joint i's origin in frame i, at joint i-1's in frame i-1."""
    rec, p = recursion.rec, recursion.chain.placements[i]
    moment, force = rec.vector(wrench[:3, 0]), rec.vector(wrench[3:, 0])
    if p.joint == PRISMATIC:
        slide = p.gain * q[i]
        moment = rec.vector(moment + sp.Matrix([-slide * force[1], slide * force[0], 0]))
    force, moment = recursion.outward(i, force), recursion.outward(i, moment)
    return sp.Matrix.vstack(rec.vector(moment + sp.Matrix(p.origin).cross(force)), force)


def motion_to_child(recursion: Recursion, i: int, accel: sp.Matrix, q: Sequence) -> sp.Matrix:
    """X a: an acceleration (omegadot; vdot of the origin) of frame i-1, as frame i's, without
    the velocity-product terms (those are `velocity_products`' gamma)."""
    rec, p = recursion.rec, recursion.chain.placements[i]
    alpha, vdot = accel[:3, 0], accel[3:, 0]
    vdot = recursion.inward(i, rec.vector(vdot + alpha.cross(sp.Matrix(p.origin))))
    alpha = recursion.inward(i, alpha)
    if p.joint == PRISMATIC:
        slide = p.gain * q[i]
        vdot = rec.vector(vdot + alpha.cross(sp.Matrix([0, 0, slide])))
    return sp.Matrix.vstack(alpha, vdot)


def _centripetal(recursion: Recursion, w: sp.Matrix, r) -> sp.Matrix:
    # w x (w x r) from w's quadratic monomials (the engine's, shared with omega x I omega)
    if w == sp.zeros(3, 1) or sp.Matrix(r) == sp.zeros(3, 1):
        return sp.zeros(3, 1)
    xx, yy, zz, xy, xz, yz = recursion.products(w)
    square = sp.Matrix([[-yy - zz, xy, xz], [xy, -xx - zz, yz], [xz, yz, -xx - yy]])
    return recursion.rec.vector(square * sp.Matrix(r))


# -- the articulated-body algorithm -----------------------------------------------------------------

class _Joint(NamedTuple):
    gamma: sp.Matrix  # velocity-product acceleration of frame i (omegadot; vdot)
    bias: sp.Matrix  # bias wrench omega x I omega, omega x (omega x h) (moment; force)


def velocity_products(recursion: Recursion, q: Sequence, qd: Sequence) -> list:
    """Pass 1: per joint the velocity-product acceleration gamma_i (Khalil's; Featherstone's c_i
    in classical accelerations: the acceleration of frame i when every qdd is 0 and frame i-1 does
    not accelerate) and the bias wrench of link i, from the angular velocities only."""
    rec, chain = recursion.rec, recursion.chain
    omega, out = sp.zeros(3, 1), []
    for i, p in enumerate(chain.placements):
        rate = p.gain * qd[i]
        linear = recursion.inward(i, _centripetal(recursion, omega, p.origin))
        turned = recursion.inward(i, omega)
        if p.joint == PRISMATIC:
            omega = turned
            slide = sp.Matrix([0, 0, p.gain * q[i]])
            angular = sp.zeros(3, 1)
            linear = rec.vector(linear + _centripetal(recursion, omega, slide)
                                + 2 * sp.Matrix([omega[1] * rate, -omega[0] * rate, 0]))
        else:
            omega = rec.vector(turned + sp.Matrix([0, 0, rate]))
            angular = rec.vector(sp.Matrix([turned[1] * rate, -turned[0] * rate, 0]))
        m, h, inertia = recursion.bodies[i]
        bias = sp.Matrix.vstack(rec.vector(recursion.gyroscopic(omega, inertia)), _centripetal(recursion, omega, h))
        out.append(_Joint(sp.Matrix.vstack(angular, linear), bias))
    return out


class _Pivot(NamedTuple):
    U: sp.Matrix  # I^A S (S the joint's axis, scaled by its gain)
    D: sp.Expr  # S^T I^A S + Ia
    Dinv: sp.Expr
    u: sp.Expr  # tau - friction - S^T p^A


def articulated_inertias(recursion: Recursion, q: Sequence, qd: Sequence, tau: Sequence, joints: list) -> list:
    """Pass 2, tool to base: the articulated inertia I^A_i and bias force p^A_i of every link,
    reduced at joint i to U_i, D_i, u_i, and the rest passed to the parent,
    I^a = I^A - U U^T / D, p^a = p^A + I^a gamma + U u / D."""
    rec, chain = recursion.rec, recursion.chain
    n = chain.n
    inertias = [_named_symmetric(rec, rigid_inertia(b)) for b in recursion.bodies]
    biases = [j.bias for j in joints]
    pivots: list[_Pivot | None] = [None] * n
    for i in reversed(range(n)):
        p, body = chain.placements[i], chain.bodies[i]
        k = 5 if p.joint == PRISMATIC else 2
        big, bias = inertias[i], biases[i]
        u_col = rec.vector(p.gain * big[:, k])
        d = rec.name(p.gain ** 2 * big[k, k] + body.Ia)
        dinv = rec.name(1 / d)
        u = rec.name(tau[i] - body.fv * qd[i] - body.fc * sp.sign(qd[i]) - p.gain * bias[k])
        pivots[i] = _Pivot(u_col, d, dinv, u)
        if i == 0:
            break
        gain = rec.vector(u_col * dinv)
        reduced = big - gain * u_col.T
        if body.Ia == 0 and p.gain ** 2 == 1:  # I^a S = 0 exactly: no armature beside the link
            reduced[k, :], reduced[:, k] = sp.zeros(1, 6), sp.zeros(6, 1)
        reduced = _named_symmetric(rec, reduced)
        passed = rec.vector(bias + reduced * joints[i].gamma + gain * u)
        inertias[i - 1] = _named_symmetric(rec, inertias[i - 1] + inertia_to_parent(recursion, i, reduced, q))
        biases[i - 1] = rec.vector(biases[i - 1] + force_to_parent(recursion, i, passed, q))
    return pivots


def joint_accelerations(recursion: Recursion, q: Sequence, joints: list, pivots: list) -> list:
    """Pass 3, base to tool: a'_i = X_i a_{i-1} + gamma_i, qdd_i = (u_i - U_i^T a'_i) / D_i,
    a_i = a'_i + S_i qdd_i; the base accelerates by -gravity."""
    rec, chain = recursion.rec, recursion.chain
    accel = sp.Matrix.vstack(sp.zeros(3, 1), rec.vector(-sp.Matrix(chain.gravity)))
    qdd = []
    for i, p in enumerate(chain.placements):
        accel = rec.vector(motion_to_child(recursion, i, accel, q) + joints[i].gamma)
        pivot = pivots[i]
        value = rec.name((pivot.u - (pivot.U.T * accel)[0]) * pivot.Dinv)
        k = 5 if p.joint == PRISMATIC else 2
        accel = accel.copy()
        accel[k] = rec.name(accel[k] + p.gain * value)
        qdd.append(value)
    return qdd


def articulated_body_algorithm(chain: Chain, robot: Robot, recursion: Recursion | None = None,
                               tau: Sequence | None = None) -> tuple:
    """(recorder, qdd, pivots D): forward dynamics by the articulated-body algorithm for the
    robot's q, qd and joint forces `tau` (default `tau_symbols`), friction and armature included,
    on the regrouped bodies unless `recursion` brings others."""
    recursion = recursion or Recursion(chain, robot, bodies=_regrouped(chain, robot))
    tau = tau_symbols(robot) if tau is None else tau
    joints = velocity_products(recursion, robot.q, robot.qd)
    pivots = articulated_inertias(recursion, robot.q, robot.qd, tau, joints)
    qdd = joint_accelerations(recursion, robot.q, joints, pivots)
    return recursion.rec, qdd, [pv.D for pv in pivots]


# -- M = L^T D L (Featherstone's LTDL, a serial chain: every joint the parent of the next) ---------

def ltdl(rec: Recorder, mass: sp.Matrix) -> Factor:
    """M = L^T D L, eliminating from the last joint inwards (RBDA 6.3; the sparsity a branched
    tree would give is the zeros that propagate): in closed form, each entry a name."""
    n = mass.rows
    h = sp.Matrix(n, n, lambda r, c: rec.name(mass[max(r, c), min(r, c)]))
    d, dinv = [sp.S.Zero] * n, [sp.S.Zero] * n
    for k in reversed(range(n)):
        d[k] = h[k, k]
        dinv[k] = rec.name(1 / d[k])
        for i in reversed(range(k)):
            a = rec.name(h[k, i] * dinv[k])
            for j in range(i + 1):
                h[i, j] = rec.name(h[i, j] - a * h[k, j])
            h[k, i] = a
    lower = sp.Matrix(n, n, lambda r, c: h[r, c] if r > c else int(r == c))
    return Factor(lower, d, dinv)


def ltdl_solve(rec: Recorder, factor: Factor, rhs: Sequence) -> list:
    """x = M^-1 b = L^-1 D^-1 L^-T b, by substitution with the factors."""
    lower, n = factor.L, len(rhs)
    y = [sp.S.Zero] * n
    for j in reversed(range(n)):
        y[j] = rec.name(rhs[j] - sp.Add(*[lower[i, j] * y[i] for i in range(j + 1, n)]))
    x: list = []
    for i in range(n):
        x.append(rec.name(y[i] * factor.Dinv[i] - sp.Add(*[lower[i, j] * x[j] for j in range(i)])))
    return x


def ltdl_inverse(rec: Recorder, factor: Factor) -> sp.Matrix:
    """M^-1 = N D^-1 N^T with N = L^-1 (unit lower triangular), symmetric."""
    lower, n = factor.L, factor.L.rows
    inv = sp.eye(n)
    for c in range(n):
        for r in range(c + 1, n):
            inv[r, c] = rec.name(-sp.Add(*[lower[r, k] * inv[k, c] for k in range(c, r)]))
    scaled = sp.Matrix(n, n, lambda r, k: rec.name(inv[r, k] * factor.Dinv[k]) if k <= r else 0)
    return _named_symmetric(rec, sp.Matrix(n, n, lambda r, c: sp.Add(*[scaled[r, k] * inv[c, k]
                                                                          for k in range(min(r, c) + 1)])))


def _mass_and_bias(chain: Chain, robot: Robot, gauss: bool = True) -> tuple:
    # (recorder, recursion, M, h): the composite-body M and the bias forces in one recorder
    bodies = _regrouped(chain, robot)
    rec, mass = mass_matrix_composite(chain, robot, bodies)
    recursion = Recursion(chain, robot, rec, barycentric=True, bodies=bodies)
    recursion.gauss = gauss
    bias = recursion.joint_forces(robot.q, robot.qd, [0] * chain.n)
    return rec, recursion, mass, bias


def _composite_in(rec: Recorder, chain: Chain, robot: Robot, bodies: tuple) -> sp.Matrix:
    # the composite-body M replayed into `rec`, its steps named there (shared where they repeat)
    own, mass = mass_matrix_composite(chain, robot, bodies)
    return replayed(rec, own, mass)


def replayed(rec: Recorder, other: Recorder, value: sp.Matrix) -> sp.Matrix:
    """`value` of the program recorded in `other`, with that program's steps named in `rec`."""
    table: dict = {}
    for symbol, expr in other.assignments:
        table[symbol] = rec.name(expr.xreplace(table))
    return value.xreplace(table)


# -- the generated functions -------------------------------------------------------------------------

def forward_dynamics(chain: Chain, robot: Robot, method: str) -> tuple:
    """(recorder, qdd + D) for `method`: "articulated_body", "ltdl_solve" (M and h factored and
    solved) or "inverse_times_forces" (M^-1 (tau - h))."""
    if method == "articulated_body":
        rec, qdd, pivots = articulated_body_algorithm(chain, robot)
        return rec, list(qdd) + list(pivots)
    rec, _, mass, bias = _mass_and_bias(chain, robot)
    factor = ltdl(rec, mass)
    forces = [rec.name(t - b) for t, b in zip(tau_symbols(robot), bias)]
    if method == "ltdl_solve":
        return rec, ltdl_solve(rec, factor, forces) + factor.D
    inverse = ltdl_inverse(rec, factor)
    return rec, [rec.name((inverse[r, :] * sp.Matrix(forces))[0]) for r in range(chain.n)] + factor.D


def mass_matrix_inverse(chain: Chain, robot: Robot, method: str = "ltdl") -> tuple:
    """(recorder, M^-1 row-major + D): the inverse of the composite-body mass matrix by its LTDL."""
    rec, mass = mass_matrix_composite(chain, robot, _regrouped(chain, robot))
    factor = ltdl(rec, mass)
    return rec, list(ltdl_inverse(rec, factor)) + factor.D


def forward_dynamics_derivatives(chain: Chain, robot: Robot, method: str) -> tuple:
    """(recorder, dqdd/dq + dqdd/dqd + M^-1 (row-major) + D): -M^-1 dtau/dq and -M^-1 dtau/dqd
    at qdd = forward_dynamics (by `method`: "ltdl_solve" or "inverse_times_forces", sharing M's
    factors with M^-1). The inverse-dynamics derivatives are differentiated forward first, at
    opaque accelerations, so that no derivative runs through M, its factors or the solve; the
    forward dynamics recorded after them shares their names (sines, cosines, angular velocities),
    and the opaque accelerations are assigned its qdd in the returned program."""
    n = chain.n
    bodies = _regrouped(chain, robot)
    accel = [sp.Symbol(f"_a{i}") for i in range(n)]
    rec = Recorder()
    recursion = Recursion(chain, robot, rec, barycentric=True, bodies=bodies)
    recursion.gauss = False  # as derive.derivatives: Gauss's sums would be differentiated too
    tau = recursion.joint_forces(robot.q, robot.qd, accel)
    by_q = forward_mode(rec, tau, robot.q, joint_seeds(robot))
    by_qd = forward_mode(rec, tau, robot.qd, {v: {v: 1} for v in robot.qd})
    mass = _composite_in(rec, chain, robot, bodies)
    bias = Recursion(chain, robot, rec, barycentric=True, bodies=bodies)
    bias.gauss = False
    forces = [rec.name(t - b) for t, b in zip(tau_symbols(robot), bias.joint_forces(robot.q, robot.qd, [0] * n))]
    factor = ltdl(rec, mass)
    inverse = ltdl_inverse(rec, factor)
    if method == "ltdl_solve":
        qdd = ltdl_solve(rec, factor, forces)
    else:
        qdd = [rec.name((inverse[r, :] * sp.Matrix(forces))[0]) for r in range(n)]
    outputs = [rec.name(-(inverse[r, :] * by[:, c])[0]) for by in (by_q, by_qd) for r in range(n) for c in range(n)]
    program = Recorder(rec.prefix)
    program.assignments = in_dependency_order(rec.assignments + list(zip(accel, qdd)))
    return program, outputs + list(inverse) + factor.D


def in_dependency_order(assignments: Sequence) -> list:
    """The assignments (symbol, expr) reordered so that each comes after those it reads, otherwise
    in their order (a depth-first walk, without recursion: programs have thousands of steps)."""
    table = dict(assignments)
    done: set = set()
    out = []
    for symbol, _ in assignments:
        stack = [symbol]
        while stack:
            top = stack[-1]
            if top in done:
                stack.pop()
                continue
            waiting = sorted((s for s in table[top].free_symbols if s in table and s not in done), key=str)
            if waiting:
                stack.extend(waiting)
            else:
                done.add(top)
                out.append((top, table[top]))
                stack.pop()
    return out


BUILDERS = {"forward_dynamics": forward_dynamics, "mass_matrix_inverse": mass_matrix_inverse,
            "forward_dynamics_derivatives": forward_dynamics_derivatives}


def candidates(name: str, robot: Robot, chain: Chain) -> list:
    """[Candidate] of the generated function `name` (one of FUNCTIONS, else []), one per method."""
    if name not in BUILDERS:
        return []
    return [_candidate(method, *BUILDERS[name](chain, robot, method)) for method in METHODS[name]]


def _candidate(method: str, rec: Recorder, outputs: list) -> Candidate:
    temporaries, reduced = program_parts(rec, outputs)
    return Candidate(temporaries, reduced, method)


def function_candidates(name: str, robot: Robot, chain: Chain) -> list:
    """[(temporaries, reduced)] as `derive.customized.function_candidates`: the reduced outputs are
    the function's (row-major), then the n pivots D_i (see the module's docstring)."""
    return [(c.temporaries, c.reduced) for c in candidates(name, robot, chain)]


def _builder(name: str):
    return lambda robot, chain: candidates(name, robot, chain)


# The generated functions this module builds: name -> builder(robot, chain) -> [Candidate], one per
# method (derive.lowering.catalogue collects the tables, the lowering costs them). Their programs are
# kernels: the code templates' forward_dynamics, mass_matrix_inverse and forward_dynamics_derivatives
# check the trailing pivots before they write any output.
FUNCTIONS = {name: _builder(name) for name in BUILDERS}
