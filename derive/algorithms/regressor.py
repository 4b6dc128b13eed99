"""The regressor: tau = Y(q, qd, qdd) phi, with phi the standard dynamic parameters, and the base
regressor Y_b = Y[:, independent] of the minimal base parameters (derive.base_parameters).

phi holds, per link i (STANDARD_FIELDS, as `derive.identification`): the mass M, the first moments
MX, MY, MZ (m c), the inertia XX ... ZZ about the origin of link frame i in its axes (DH frame i,
or the URDF link's frame), the viscous and Coulomb friction FV, FC and the armature IA. The joint
forces are linear in phi, so Y is their derivative with respect to phi: the customized recursion
runs with phi as symbols (moved into the joint frames, `moved_barycentric`), and its recorded
program is differentiated forward (`derive.differentiation`), which keeps the kinematics it shares.
"""
from __future__ import annotations

from functools import lru_cache

import sympy as sp

from derive.algorithms.base_parameters import NoBaseParameters, base_parameters
from derive.algorithms.customized import Recorder, Recursion, program_parts
from derive.algorithms.differentiation import forward_mode
from derive.algorithms.placement import Chain
from derive.ir import BaseParameters
from derive.model import Robot
from derive.model.inertia import STANDARD_FIELDS, moved_inertia, standard_names

INERTIAL = 10  # the first ten fields of each link: the rigid body's own


def standard_symbols(n: int) -> tuple:
    """phi as symbols M1, MX1, ..., IA<n>, link by link."""
    return tuple(sp.Symbol(name, real=True) for name in standard_names(n))


@lru_cache(maxsize=16)
def robot_base_parameters(robot: Robot) -> BaseParameters | None:
    """The robot's base parameters (derive.base_parameters), derived once per robot; None for a
    chain with float rotations and symbolic geometry, which has neither path (no regressor then)."""
    try:
        return base_parameters(robot)
    except NoBaseParameters:
        return None


def moved_barycentric(m, h, inertia, pose) -> tuple:
    """(m, h', I') of a body given in frame F by its mass, first moment h and inertia about F's
    origin, in a frame J where F has `pose` (4x4, x_J = E x_F + t): h' = E h + m t and
    I' = E I E^T + 2 (t . Eh) 1 - (Eh t^T + t Eh^T) + m (|t|^2 1 - t t^T) (parallel axes)."""
    pose = sp.Matrix(pose)
    first, about = moved_inertia(m, sp.Matrix(h), sp.Matrix(inertia), pose[:3, :3], pose[:3, 3])
    return m, first.applyfunc(sp.expand), about.applyfunc(sp.expand)


def _standard_bodies(chain: Chain, phi: tuple) -> tuple:
    # each link's standard parameters (in its frame) as the engine's barycentric body (joint frame)
    bodies = []
    for i, pose in enumerate(chain.frames):
        m, mx, my, mz, xx, xy, xz, yy, yz, zz = phi[len(STANDARD_FIELDS) * i:len(STANDARD_FIELDS) * i + INERTIAL]
        inertia = sp.Matrix([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        bodies.append(moved_barycentric(m, sp.Matrix([mx, my, mz]), inertia, pose))
    return tuple(bodies)


def standard_regressor(chain: Chain, robot: Robot) -> tuple:
    """(recorder, Y): the n x 13n standard regressor of the robot's q, qd, qdd as names of one
    recorded program (columns in `standard_symbols` order)."""
    n = chain.n
    phi = standard_symbols(n)
    recursion = Recursion(chain, robot, Recorder(), barycentric=True, bodies=_standard_bodies(chain, phi))
    tau = recursion.joint_forces(robot.q, robot.qd, robot.qdd, friction=False)
    inertial = [s for k, s in enumerate(phi) if k % len(STANDARD_FIELDS) < INERTIAL]
    rigid = forward_mode(recursion.rec, tau, inertial, {s: {s: 1} for s in inertial})
    y = sp.zeros(n, len(phi))
    for k, s in enumerate(inertial):
        y[:, phi.index(s)] = rigid[:, k]
    for i in range(n):  # friction and armature act on their own joint alone
        base = len(STANDARD_FIELDS) * i
        y[i, base + 10], y[i, base + 11], y[i, base + 12] = robot.qd[i], sp.sign(robot.qd[i]), robot.qdd[i]
    return recursion.rec, y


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
