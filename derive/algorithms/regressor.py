"""The regressor: tau = Y(q, qd, qdd) phi, with phi the standard dynamic parameters, and the base
regressor Y_b = Y[:, independent] of the minimal base parameters (derive.base_parameters).

phi holds, per link i (STANDARD_FIELDS, as `derive.identification`): the mass M, the first moments
MX, MY, MZ (m c), the inertia XX ... ZZ about the origin of link frame i in its axes (DH frame i,
or the URDF link's frame), the viscous and Coulomb friction FV, FC and the armature IA. The joint
forces are linear in phi, so Y is their derivative with respect to phi. Two programs build Y_b and
the lowering keeps the cheaper:

- forward mode: the customized recursion runs with phi as symbols and its recorded program is
  differentiated forward (`derive.algorithms.base_parameters.standard_regressor`, which the base
  parameters evaluate too);
- Khalil's: the customized recursion's forward pass alone gives each link's motion; the wrench a
  kept parameter of link j needs (a column of the 6 x 10 matrix of Atkeson and Khalil: force
  m a + omegadot x MS + omega x (omega x MS), moment I omegadot + omega x (I omega) + MS x a, the
  recursion's own link load with phi as symbols) is its column, carried back to joint j - 1, ...
  and read on each joint's axis. Carrying a column costs a rotation per joint, and a cross product
  where the joint frames' origins differ; reading it on an ancestor's axis expressed in the
  column's frame (that axis's unit motion, carried out like a velocity, once for all columns) a
  dot product. So a column is carried only through joints whose frames share its origin (a wrist)
  and read in place by the other ancestors: the PUMA 560's Y_b in 393 multiplications instead of
  forward mode's 496.

A tree (fixed or floating base, derive.algorithms.tree) has the forward-mode program over its own
recursion: Y (NV rows, a floating base's wrench first) of the links' standard parameters and, on a
floating base, of the base body's ten (M0 ... ZZ0, Khalil's link 0, in the base frame about its
origin). Its base parameters are Gautier's numerical ones (`tree_base_parameters`): a tree's
geometry is numeric (URDF), and the chain's exact path reads a chain's states.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp

from derive.algorithms import tree
from derive.algorithms.base_parameters import (
    INERTIAL,
    LINK_PRIORITY,
    NoBaseParameters,
    assembled,
    base_parameters,
    greedy_columns,
    moved_barycentric,
    priority,
    standard_bodies,
    standard_regressor,
    standard_symbols,
)
from derive.algorithms.customized import Recursion, customizable_chain, load_to_parent, program_parts
from derive.algorithms.differentiation import derivative, forward_mode
from derive.algorithms.evaluation import compile_program, evaluate
from derive.algorithms.placement import PRISMATIC, REVOLUTE, Chain
from derive.ir import BaseParameters
from derive.model import Robot
from derive.model.inertia import NSL, STANDARD_FIELDS, tensor
from derive.simplification import drop_dead, trig_pairs

_SEED = 20240611  # the tree's samples: fixed, so every run selects the same columns


@lru_cache(maxsize=16)
def robot_base_parameters(robot: Robot) -> BaseParameters | None:
    """The robot's base parameters (derive.base_parameters; a tree's `tree_base_parameters`),
    derived once per robot; None for a chain with float rotations and symbolic geometry, which has
    neither path (no regressor then), and for a tree with symbolic geometry."""
    try:
        if robot.is_tree:
            tree_chain = customizable_chain(robot)
            return tree_base_parameters(tree_chain, robot) if tree_chain is not None else None
        return base_parameters(robot)
    except NoBaseParameters:
        return None


def regressor_candidates(robot: Robot, chain: Chain) -> list:
    """[(temporaries, reduced)] of the base regressor Y_b (NQ x NB, row-major): forward mode, then
    Khalil's recursion; [] without base parameters."""
    base = robot_base_parameters(robot)
    if base is None:
        return []
    rec, y = standard_regressor(chain, robot)
    rec_khalil, y_khalil = khalil_regressor(chain, robot, base.independent)
    return [program_parts(rec, list(y[:, list(base.independent)])), program_parts(rec_khalil, list(y_khalil))]


class _Axes:
    """The unit motion of each joint's axis (angular, linear velocity of the frame origin) carried
    out to the joint frames beyond it, computed once per (joint, frame)."""

    def __init__(self, recursion: Recursion, q):
        self.recursion, self.q = recursion, q
        self._motion: dict = {}

    def motion(self, i: int, m: int) -> tuple:
        """(u, v): joint i's unit motion in joint frame m >= i."""
        if (i, m) not in self._motion:
            if m == i:
                axis, zero = sp.Matrix([0, 0, 1]), sp.zeros(3, 1)
                prismatic = self.recursion.chain.placements[i].joint == PRISMATIC
                self._motion[i, m] = (zero, axis) if prismatic else (axis, zero)
            else:
                u, v = self.motion(i, m - 1)
                self._motion[i, m] = self.recursion.carried_velocity(m, u, v, self.q)
        return self._motion[i, m]


def khalil_regressor(chain: Chain, robot: Robot, independent) -> tuple:
    """(recorder, Y_b): the base regressor's NQ x NB entries (the standard columns `independent`)
    by Khalil's recursion (module docstring)."""
    n = chain.n
    recursion = Recursion(chain, robot)
    rec = recursion.rec
    links = recursion.forward(robot.q, robot.qd, robot.qdd)
    phi = standard_symbols(n)
    bodies = standard_bodies(chain, phi)
    axes = _Axes(recursion, robot.q)
    y = sp.zeros(n, len(independent))
    loads: dict = {}
    for k, c in enumerate(independent):
        j, field = divmod(c, NSL)
        if field >= INERTIAL:  # friction and armature act on their own joint alone
            y[j, k] = (robot.qd[j], sp.sign(robot.qd[j]), robot.qdd[j])[field - INERTIAL]
            continue
        if j not in loads:
            loads[j] = recursion.body_load(links[j], bodies[j])
        force, moment = (rec.vector([derivative(e, phi[c]) for e in v]) for v in loads[j])
        for i, entry in _column(recursion, axes, j, force, moment, robot.q):
            y[i, k] = rec.name(chain.placements[i].gain * entry)
    return rec, y


def _column(recursion: Recursion, axes: _Axes, j: int, force, moment, q) -> list:
    # [(joint i, the column's wrench on joint i's axis)] for i = j, j - 1, ..., 0: carried inwards
    # while the joint frames share their origin (a rotation each), then read on the remaining
    # ancestors' axes in place (a dot product each, with their unit motions carried out once for
    # all columns)
    placements, frame, out = recursion.chain.placements, j, []
    while frame and all(x == 0 for x in placements[frame].origin):
        out.append((frame, moment[2] if placements[frame].joint != PRISMATIC else force[2]))
        force, moment = load_to_parent(recursion, frame, force, moment, q)
        frame -= 1
    for i in range(frame, -1, -1):
        u, v = axes.motion(i, frame)
        out.append((i, (u.T * moment + v.T * force)[0]))
    return out


# -- trees -------------------------------------------------------------------------------------

def tree_standard_symbols(robot: Robot) -> tuple:
    """phi of a tree: each link's (standard_symbols), then a floating base's body's ten inertial
    parameters M0 ... ZZ0 (no friction: the base has no joint)."""
    base = tuple(sp.Symbol(f"{f}0", real=True) for f in STANDARD_FIELDS[:INERTIAL]) if robot.floating else ()
    return standard_symbols(robot.n) + base


@lru_cache(maxsize=8)
def tree_standard_regressor(chain: Chain, robot: Robot) -> tuple:
    """(recorder, Y): the NV x len(phi) standard regressor of a tree (columns `tree_standard_symbols`),
    forward mode over the tree's Newton-Euler program run with phi as symbols, as `standard_regressor`."""
    n, k = robot.n, robot.nv - robot.n
    phi = tree_standard_symbols(robot)
    bodies = standard_bodies(chain, phi)
    if robot.floating:  # the base body's parameters are in the base frame, about its origin
        m, *rest = phi[NSL * n:]
        bodies += (moved_barycentric(m, sp.Matrix(rest[:3]), tensor(rest[3:]), sp.eye(4)),)
    recursion = tree.TreeRecursion(chain, robot, bodies=bodies)
    rec, tau = tree.inverse_dynamics(chain, robot, friction=False, recursion=recursion)
    inertial = [s for c, s in enumerate(phi) if c >= NSL * n or c % NSL < INERTIAL]
    rigid = forward_mode(rec, tau, inertial, {s: {s: 1} for s in inertial})
    y = sp.zeros(robot.nv, len(phi))
    for c, s in enumerate(inertial):
        y[:, phi.index(s)] = rigid[:, c]
    for i in range(n):  # friction and armature act on their own joint alone
        y[k + i, NSL * i + 10], y[k + i, NSL * i + 11], y[k + i, NSL * i + 12] = \
            robot.qd[i], sp.sign(robot.qd[i]), robot.qdd[i]
    return rec, y


def tree_priority(robot: Robot) -> tuple:
    """The greedy selection's order over a tree's phi: a floating base's body first (Khalil's link 0,
    into which the links' parameters regroup), then the links as `priority` (parents first)."""
    inertial = [STANDARD_FIELDS.index(f) for f in LINK_PRIORITY if STANDARD_FIELDS.index(f) < INERTIAL]
    base = tuple(NSL * robot.n + f for f in inertial) if robot.floating else ()
    return base + priority(robot.n)


def tree_samples(robot: Robot, rng: np.random.Generator, count: int) -> dict:
    """{input atom: array of `count` random values} of a tree's programs: joint angles as their
    (cos, sin), prismatic slides, rates, sign(qd), and a floating base's unit quaternion and twist."""
    values: dict = {}
    trig = {q: (c, s) for q, c, s in trig_pairs(robot)}
    for link in robot.links:
        angle = rng.uniform(-np.pi, np.pi, count)
        if link.joint == REVOLUTE and link.q in trig:
            values[trig[link.q][0]], values[trig[link.q][1]] = np.cos(angle), np.sin(angle)
        values[link.q] = angle  # a prismatic joint's slide too: the regressor is polynomial in it
    for qd, qdd in zip(robot.qd, robot.qdd):
        values[qd], values[qdd] = rng.standard_normal(count), rng.standard_normal(count)
        values[sp.sign(qd)] = np.sign(values[qd])
    position, velocity, acceleration = tree.base_symbols(robot)
    quaternion = rng.standard_normal((4, count))
    quaternion /= np.linalg.norm(quaternion, axis=0)
    for s, x in zip(position, [*rng.standard_normal((3, count)), *quaternion]):
        values[s] = x
    for s in velocity + acceleration:
        values[s] = rng.standard_normal(count)
    return values


@lru_cache(maxsize=8)
def tree_base_parameters(chain: Chain, robot: Robot) -> BaseParameters:
    """A tree's base parameters, Gautier's numerical way: its standard regressor at random states
    (`tree_samples`, gravity symbols at random values) stacked, columns selected greedily in
    `tree_priority` (base_parameters.greedy_columns); NoBaseParameters if its geometry is symbolic."""
    rec, y = tree_standard_regressor(chain, robot)
    program = compile_program(rec.assignments, list(y))
    phi = tree_standard_symbols(robot)
    count = 3 * len(phi) // robot.nv + 10
    rng = np.random.default_rng(_SEED)
    values = tree_samples(robot, rng, count)
    gravity = set().union(*(sp.sympify(x).free_symbols for x in chain.gravity))
    values.update({s: np.full(count, rng.uniform(5, 15)) for s in sorted(gravity, key=lambda s: s.name)})
    live = drop_dead(rec.assignments, list(y))
    assigned = {name for name, _ in live}
    read = set().union(*(sp.sympify(e).free_symbols for _, e in live), *(e.free_symbols for e in y))
    unknown = sorted(s.name for s in read - assigned - set(values))
    if unknown:
        raise NoBaseParameters(f"base parameters of a tree: symbolic geometry {unknown} (the numeric path needs values)")
    entries = evaluate(program, values, float)
    table = np.array([np.broadcast_to(np.asarray(e, float), (count,)) for e in entries]).reshape(robot.nv, len(phi), count)
    independent, dependent, x = greedy_columns(table.transpose(2, 0, 1).reshape(count * robot.nv, -1), tree_priority(robot))
    return assembled(phi, independent, dependent, x, False)


def tree_regressor_candidates(robot: Robot, chain: Chain) -> list:
    """[(temporaries, reduced)] of a tree's base regressor Y_b (NV x NB, row-major), forward mode."""
    base = robot_base_parameters(robot)
    if base is None:
        return []
    rec, y = tree_standard_regressor(chain, robot)
    return [program_parts(rec, list(y[:, list(base.independent)]))]


# name -> builder(robot, chain) -> [(temporaries, outputs)] (see derive.algorithms.customized.FUNCTIONS)
FUNCTIONS = {"regressor": regressor_candidates}
TREE_FUNCTIONS = {"regressor": tree_regressor_candidates}  # a tree's (derive.lowering.catalogue.TREE)
