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
"""
from __future__ import annotations

from functools import lru_cache

import sympy as sp

from derive.algorithms.base_parameters import (
    INERTIAL,
    NoBaseParameters,
    base_parameters,
    standard_bodies,
    standard_regressor,
    standard_symbols,
)
from derive.algorithms.customized import Recursion, load_to_parent, program_parts
from derive.algorithms.differentiation import derivative
from derive.algorithms.placement import PRISMATIC, Chain
from derive.ir import BaseParameters
from derive.model import Robot
from derive.model.inertia import NSL


@lru_cache(maxsize=16)
def robot_base_parameters(robot: Robot) -> BaseParameters | None:
    """The robot's base parameters (derive.base_parameters), derived once per robot; None for a
    chain with float rotations and symbolic geometry, which has neither path (no regressor then)."""
    try:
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


# name -> builder(robot, chain) -> [(temporaries, outputs)] (see derive.algorithms.customized.FUNCTIONS)
FUNCTIONS = {"regressor": regressor_candidates}
