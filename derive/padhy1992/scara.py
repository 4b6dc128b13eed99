"""The SCARA of Padhy (1992), exactly as in `docs/conventions.md`, read from scara.toml.

Standard DH, q = (theta1, theta2, d3, theta4), with d_3 = -q3 so that d3 > 0 lowers the tool. The
symbols below are the ones the file's names denote, for the modules that write the paper's
equations (derive.padhy1992.paper, derive.padhy1992.errata).
"""
from functools import cache

import sympy as sp

from derive.ir import Assumption, Description
from derive.model import Robot
from derive.padhy1992 import PARAM_NAMES  # noqa: F401  (the contract's names, for the tests)
from derive.readers.toml import ROBOTS, load

l1, l2, d2, g = sp.symbols("l1 l2 d2 g", real=True)
# Only the paper's assumptions use the length of link 3 (it places link 3's centre of mass).
l3 = sp.Symbol("l3", real=True)
q1, q2, q3, q4 = sp.symbols("q1 q2 q3 q4", real=True)


@cache
def description() -> Description:
    """The parsed derive/robots/scara.toml."""
    return load(ROBOTS / "scara.toml")


def scara() -> Robot:
    """The paper's 2R-P-R SCARA with the contract's 56 symbolic parameters."""
    return description().robot


def substitution(assumption: Assumption) -> dict:
    """An assumption as a substitution {parameter: value}: listed values, arguments kept, every
    other parameter 0."""
    robot = description().robot
    return {p: assumption.values.get(p, sp.S.Zero) for p in robot.parameters
            if p in assumption.values or p not in assumption.arguments}


def paper_assumptions() -> dict:
    """The paper's assumptions (contract, "The paper's assumptions") as {parameter symbol: value}:
    thin rods for links 1 and 2, point masses for links 3 and 4, no friction, no armature."""
    (paper,) = (a for a in description().assumptions if a.name == "paper")
    return substitution(paper)

