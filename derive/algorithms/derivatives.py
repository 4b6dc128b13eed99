"""Derivatives and energies from the customized recursion: d tau / d q, d tau / d qd, the Coriolis
matrix in Christoffel form, and the kinetic and potential energies.

Each is built on the recorded program of the recursion it comes from (inverse dynamics, the mass
matrix, the link velocities) and differentiated forward (`derive.differentiation`), so that it
shares that program's sines, cosines and intermediates. The engine builds these only: the
expanded closed forms are not differentiated.
"""
from __future__ import annotations

from functools import lru_cache

import sympy as sp

from derive.algorithms import tree
from derive.algorithms.customized import Recorder, Recursion, body_variants, joint_frames, mass_matrix_composite, program_parts
from derive.algorithms.differentiation import forward_mode
from derive.algorithms.placement import PRISMATIC, Chain
from derive.model import Robot
from derive.simplification import trig_pairs


def joint_seeds(robot: Robot) -> dict:
    """The derivatives of the recursion's inputs with respect to q: d C_i = -S_i, d S_i = C_i
    (revolute joints), d q_i = 1 (a prismatic joint's slide)."""
    seeds: dict = {q: {q: 1} for q in robot.q}
    for q, c, s in trig_pairs(robot):
        seeds[c], seeds[s] = {q: -s}, {q: c}
    return seeds


@lru_cache(maxsize=4)
def _differentiated(chain: Chain, robot: Robot) -> tuple:
    # per body form (recorder, tau, d tau / d q, d tau / d qd), recorded once for the two functions
    # that print them; without Gauss's 3-multiplication rotations: they save a product in the
    # recursion, but their sums are differentiated too (the PUMA: 987 mul with the plain
    # rotations, 1078 with Gauss's)
    out = []
    for barycentric, bodies in body_variants(chain, robot):
        recursion = Recursion(chain, robot, barycentric=barycentric, bodies=bodies)
        recursion.gauss = False
        tau = recursion.joint_forces(robot.q, robot.qd, robot.qdd)
        out.append(_jacobians(recursion.rec, tau, robot.q, joint_seeds(robot), robot.qd))
    return tuple(out)


def _jacobians(rec: Recorder, tau: list, positions: tuple, seeds: dict, velocities: tuple) -> tuple:
    # (recorder, tau, d tau / d positions, d tau / d velocities), both row-major, by forward_mode
    by_q = forward_mode(rec, tau, positions, seeds)
    by_qd = forward_mode(rec, tau, velocities, {v: {v: 1} for v in velocities})
    return rec, list(tau), list(by_q), list(by_qd)


@lru_cache(maxsize=4)
def _tree_differentiated(chain: Chain, robot: Robot) -> tuple:
    # as _differentiated over a tree's recursion (one body form: the barycentric one); on a
    # floating base d tau / d q is taken along the base's tangent directions (tree.base_tangent,
    # Pinocchio's convention), so it is NV x NV, and d tau / d qd is by v's NV entries
    recursion = tree.TreeRecursion(chain, robot)
    recursion.gauss = False
    rec, tau = tree.inverse_dynamics(chain, robot, recursion=recursion)
    directions, base_seeds = tree.base_tangent(robot)
    velocities = tree.base_symbols(robot)[1] + tuple(robot.qd)
    return (_jacobians(rec, tau, directions + tuple(robot.q), {**joint_seeds(robot), **base_seeds}, velocities),)


def inverse_dynamics_derivatives(chain: Chain, robot: Robot) -> list:
    """[(recorder, outputs)] per body form: d tau / d q then d tau / d qd (row-major, [i, j] =
    d tau_i / d x_j), friction included (d sign(qd) / d qd is taken as 0); over a tree if the
    robot is one (`_tree_differentiated`)."""
    return [(rec, by_q + by_qd) for rec, _, by_q, by_qd in _programs(chain, robot)]


def inverse_dynamics_and_derivatives(chain: Chain, robot: Robot) -> list:
    """[(recorder, outputs)] per body form: tau, then its derivatives as `inverse_dynamics_derivatives`:
    one program, the joint forces nearly free beside their derivatives (iLQR and DDP need both)."""
    return [(rec, tau + by_q + by_qd) for rec, tau, by_q, by_qd in _programs(chain, robot)]


def _programs(chain: Chain, robot: Robot) -> tuple:
    return _tree_differentiated(chain, robot) if robot.is_tree else _differentiated(chain, robot)


def coriolis_matrix(chain: Chain, robot: Robot) -> list:
    """[(recorder, C)]: C_ij = sum_k Gamma_ijk qd_k with the Christoffel symbols of the first kind
    Gamma_ijk = (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) / 2 of the composite-body mass matrix, so
    that c = C qd and dM/dt - 2 C is skew-symmetric."""
    bodies = body_variants(chain, robot)[0][1]
    rec, m = mass_matrix_composite(chain, robot, bodies)
    n = chain.n
    dm = forward_mode(rec, list(m), robot.q, joint_seeds(robot))  # row i*n + j, column k

    def d(i, j, k):
        return dm[i * n + j, k]
    c = sp.Matrix(n, n, lambda i, j: rec.name(sp.Add(*[(d(i, j, k) + d(i, k, j) - d(j, k, i)) * robot.qd[k]
                                                         for k in range(n)]) / 2))
    return [(rec, list(c))]


def kinetic_energy(chain: Chain, robot: Robot) -> list:
    """[(recorder, [T])]: T = sum over links of (m v.v + 2 v.(w x h) + w.I w) / 2, with v, w the
    velocity of the joint-frame origin and the angular velocity, and m, h, I the barycentric body
    (first moment, inertia about that origin), from a velocity recursion of its own; armature adds
    Ia qd^2 / 2."""
    bodies = body_variants(chain, robot)[0][1]
    recursion = Recursion(chain, robot, barycentric=True, bodies=bodies)
    rec = recursion.rec
    omega, v, total = sp.zeros(3, 1), sp.zeros(3, 1), []
    for i, p in enumerate(chain.placements):
        rate = p.gain * robot.qd[i]
        omega, v = recursion.carried_velocity(i, omega, v, robot.q)
        if p.joint == PRISMATIC:
            v = rec.vector(v + sp.Matrix([0, 0, rate]))
        else:
            omega = rec.vector(omega + sp.Matrix([0, 0, rate]))
        m, h, inertia = recursion.bodies[i]
        twice = (m * (v.T * v)[0] + 2 * (v.T * omega.cross(h))[0] + (omega.T * inertia * omega)[0]
                 + chain.bodies[i].Ia * robot.qd[i] ** 2)
        total.append(rec.name(twice))
    return [(rec, [rec.name(sp.Add(*total) / 2)])]


def potential_energy(chain: Chain, robot: Robot) -> list:
    """[(recorder, [V])]: V = -g . sum over links of (m o + R h) in the base frame (o, R the joint
    frame's origin and rotation), minus its value at q = 0, so that V(0) = 0."""
    bodies = body_variants(chain, robot)[0][1]
    rec = Recorder()
    frames = joint_frames(chain, robot, rec)
    gravity = sp.Matrix(chain.gravity)
    terms = [rec.name(-(gravity.T * (sp.Matrix(r) * sp.Matrix(h) + m * sp.Matrix(o)))[0])
             for (r, o), (m, h, _) in zip(frames, bodies)]
    energy = sp.Add(*terms)
    return [(rec, [rec.name(energy - _at_zero(rec, energy, robot))])]


def _at_zero(rec: Recorder, expr: sp.Expr, robot: Robot) -> sp.Expr:
    # the recorded expr at q = 0 (C_i = 1, S_i = 0), replaying the recorder's assignments: a
    # constant in the parameters
    values: dict = {q: 0 for q in robot.q}
    for _, c, s in trig_pairs(robot):
        values[c], values[s] = 1, 0
    for symbol, value in rec.assignments:
        values[symbol] = sp.expand(value.xreplace(values))
    return sp.expand(expr.xreplace(values))


def _candidates(build):
    return lambda robot, chain: [program_parts(rec, outputs) for rec, outputs in build(chain, robot)]


# name -> builder(robot, chain) -> [(temporaries, outputs)] (see derive.algorithms.customized.FUNCTIONS)
FUNCTIONS = {"inverse_dynamics_derivatives": _candidates(inverse_dynamics_derivatives),
             "inverse_dynamics_and_derivatives": _candidates(inverse_dynamics_and_derivatives),
             "coriolis_matrix": _candidates(coriolis_matrix), "kinetic_energy": _candidates(kinetic_energy),
             "potential_energy": _candidates(potential_energy)}
# a tree's (fixed or floating base) derivatives, beside derive.algorithms.tree.FUNCTIONS
TREE_FUNCTIONS = {name: FUNCTIONS[name] for name in ("inverse_dynamics_derivatives", "inverse_dynamics_and_derivatives")}
