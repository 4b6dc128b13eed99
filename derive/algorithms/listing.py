"""The customized recursion as the document lists it (Khalil and Dombre's way of printing a 6-joint
arm's inverse dynamics, and SYMORO's output files): every live named intermediate of the recorded
program, in the order computed, grouped by pass and link, with the joint forces last. The listing
is recorded by the same `Recursion` as the generated code (the regrouped parameters, the folded
numbers, Gauss's products), so what the document prints is the program that runs before CSE.
"""
from __future__ import annotations

import sympy as sp

from derive.algorithms.customized import Recursion, body_variants
from derive.algorithms.placement import Chain
from derive.ir import Listing
from derive.model import Robot
from derive.simplification import drop_dead, operation_counts


def inverse_dynamics_listing(chain: Chain, robot: Robot) -> Listing:
    """The inverse dynamics tau(q, qd, qdd), friction and armature included, as a Listing: blocks
    ("parameters", None) for the parameter groups the recursion reads, then ("forward", i) per link
    (omega, omegadot, vdot and U of link i), then per link from the tool inwards ("loads", i) (the
    inertial force F and moment N) and ("backward", i) (f, n); the outputs are tau_1 .. tau_n."""
    barycentric, bodies = body_variants(chain, robot)[0]  # the code's variant: regrouped barycentric
    recursion = Recursion(chain, robot, barycentric=barycentric, bodies=bodies)
    recursion.marks, recursion.labels = [], {}
    start = len(recursion.rec.assignments)
    tau = recursion.joint_forces(robot.q, robot.qd, robot.qdd)
    live = {s for s, _ in drop_dead(recursion.rec.assignments, tau)}
    assignments = recursion.rec.assignments
    bounds = [("parameters", None, start), *recursion.marks]
    blocks, begin = [], 0
    for kind, link, end in bounds:
        lines = tuple((s, e) for s, e in assignments[begin:end] if s in live)
        if lines:
            blocks.append((kind, link, lines))
        begin = end
    outputs = tuple((sp.Symbol(f"tau{i + 1}"), e) for i, e in enumerate(tau))
    counts = operation_counts([e for _, _, lines in blocks for _, e in lines] + [e for _, e in outputs])
    named = {s for s, _ in assignments}  # an input (q1_d as omega_1z) keeps its own name
    labels = {s: label for s, label in recursion.labels.items() if s in named}
    return Listing(tuple(blocks), labels, outputs, counts)
