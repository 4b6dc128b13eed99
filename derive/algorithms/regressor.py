"""The regressor: tau = Y(q, qd, qdd) phi, with phi the standard dynamic parameters, and the base
regressor Y_b = Y[:, independent] of the minimal base parameters (derive.base_parameters).

phi holds, per link i (STANDARD_FIELDS, as `derive.identification`): the mass M, the first moments
MX, MY, MZ (m c), the inertia XX ... ZZ about the origin of link frame i in its axes (DH frame i,
or the URDF link's frame), the viscous and Coulomb friction FV, FC and the armature IA. The joint
forces are linear in phi, so Y is their derivative with respect to phi: the customized recursion
runs with phi as symbols and its recorded program is differentiated forward
(`derive.algorithms.base_parameters.standard_regressor`, which the base parameters evaluate too).
"""
from __future__ import annotations

from functools import lru_cache

from derive.algorithms.base_parameters import NoBaseParameters, base_parameters, standard_regressor
from derive.algorithms.customized import program_parts
from derive.algorithms.placement import Chain
from derive.ir import BaseParameters
from derive.model import Robot


@lru_cache(maxsize=16)
def robot_base_parameters(robot: Robot) -> BaseParameters | None:
    """The robot's base parameters (derive.base_parameters), derived once per robot; None for a
    chain with float rotations and symbolic geometry, which has neither path (no regressor then)."""
    try:
        return base_parameters(robot)
    except NoBaseParameters:
        return None


def regressor_candidates(robot: Robot, chain: Chain) -> list:
    """[(temporaries, reduced)] of the base regressor Y_b (NQ x NB, row-major); [] without base
    parameters."""
    base = robot_base_parameters(robot)
    if base is None:
        return []
    rec, y = standard_regressor(chain, robot)
    kept = y[:, list(base.independent)]
    return [program_parts(rec, list(kept))]


# name -> builder(robot, chain) -> [(temporaries, outputs)] (see derive.algorithms.customized.FUNCTIONS)
FUNCTIONS = {"regressor": regressor_candidates}
