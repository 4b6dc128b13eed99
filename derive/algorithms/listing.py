"""The customized recursion as the document lists it (Khalil and Dombre's way of printing a 6-joint
arm's inverse dynamics, and SYMORO's output files): every live named intermediate of the recorded
program, in the order computed, grouped by pass and link, with the joint forces last. The listing
is recorded by the same `Recursion` as the generated code (the regrouped parameters, the folded
numbers, Gauss's products), so what the document prints is the program that runs before CSE.
"""
from __future__ import annotations

import sympy as sp

from derive.algorithms.customized import Recursion, body_variants, mass_matrix_composite
from derive.algorithms.placement import Chain
from derive.ir import Listing, Program
from derive.model import Robot
from derive.simplification import drop_dead, operation_counts


def _recording(chain: Chain, robot: Robot) -> Recursion:
    # the code's variant (regrouped barycentric), marking its passes and labelling its entries
    barycentric, bodies = body_variants(chain, robot)[0]
    recursion = Recursion(chain, robot, barycentric=barycentric, bodies=bodies)
    recursion.marks, recursion.labels = [], {}
    return recursion


def _listing(recursion: Recursion, start: int, outputs: tuple) -> Listing:
    # the recorded program's live lines split at the recursion's marks, the parameter groups (what
    # was named before `start`) first
    assignments = recursion.rec.assignments
    live = {s for s, _ in drop_dead(assignments, [e for _, e in outputs])}
    bounds = [("parameters", None, start), *(recursion.marks or [])]
    blocks, begin = [], 0
    for kind, link, end in bounds:
        lines = tuple((s, e) for s, e in assignments[begin:end] if s in live)
        if lines:
            blocks.append((kind, link, lines))
        begin = end
    counts = operation_counts([e for _, _, lines in blocks for _, e in lines] + [e for _, e in outputs])
    named = {s for s, _ in assignments}  # an input (q1_d as omega_1z) keeps its own name
    labels = {s: label for s, label in (recursion.labels or {}).items() if s in named}
    return Listing(tuple(blocks), labels, outputs, counts)


def inverse_dynamics_listing(chain: Chain, robot: Robot) -> Listing:
    """The inverse dynamics tau(q, qd, qdd), friction and armature included, as a Listing: blocks
    ("parameters", None) for the parameter groups the recursion reads, then ("forward", i) per link
    (omega, omegadot, vdot and U of link i), then per link from the tool inwards ("loads", i) (the
    inertial force F and moment N) and ("backward", i) (f, n); the outputs are tau_1 .. tau_n."""
    recursion = _recording(chain, robot)
    start = len(recursion.rec.assignments)
    tau = recursion.joint_forces(robot.q, robot.qd, robot.qdd)
    return _listing(recursion, start, tuple((sp.Symbol(f"tau{i + 1}"), e) for i, e in enumerate(tau)))


def mass_matrix_listing(chain: Chain, robot: Robot) -> Listing:
    """The mass matrix by composite bodies, as a Listing: the parameter groups, then ("composite",
    i) from the tool inwards (the mass, first moment and inertia of links i..n about joint i's
    origin), then ("column", j) (joint j's unit motion carried inwards); the outputs are M_ij, i <= j."""
    recursion = _recording(chain, robot)
    start = len(recursion.rec.assignments)
    _, mass = mass_matrix_composite(chain, robot, recursion=recursion)
    n = robot.n
    return _listing(recursion, start, tuple((sp.Symbol(f"M{i + 1}_{j + 1}"), mass[i, j])
                                            for i in range(n) for j in range(i, n)))


def program_listing(program: Program, robot: Robot) -> Listing:
    """A lowered program (after CSE) as a Listing of one block: its temporaries in evaluation order,
    then its outputs named after what they are (the joint accelerations as qdd_i, the pivots D_i);
    for the forward dynamics of the robots whose dynamics the document prints in closed form."""
    lines = tuple(program.temporaries)
    outputs = []
    for out, entries in program.outputs:
        names = robot.qdd if out.name == "qdd" else [sp.Symbol(f"{out.name}{k + 1}") for k in range(len(entries))]
        outputs += list(zip(names, entries))
    counts = operation_counts([e for _, e in lines] + [e for _, e in outputs])
    return Listing((("program", None, lines),), {}, tuple(outputs), counts)
