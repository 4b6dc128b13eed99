"""Operation counts of derive.articulated's candidate programs (forward_dynamics, mass_matrix_inverse,
forward_dynamics_derivatives) beside the robot's own inverse dynamics and today's template code
(M and h from the engine, then a Cholesky factorisation and solves in loops), for the PUMA 560,
the UR5 and the Panda. Run: .venv/bin/python benchmarks/articulated_counts.py"""
from __future__ import annotations

import sys
from importlib import metadata

from derive.algorithms import articulated, customized, derivatives
from derive.lowering import cholesky_counts
from derive.readers.toml import ROBOTS, load
from derive.readers.urdf import load_urdf
from derive.simplification import operation_counts

ARMS = {"ur5": ("ur_description/urdf/ur5_robot.urdf", ()),
        "panda": ("panda_description/urdf/panda.urdf", ("panda_finger_joint1", "panda_finger_joint2"))}


def robot_named(name: str):
    """A shipped robot, or one of the URDF arms of example-robot-data."""
    if name not in ARMS:
        return load(ROBOTS / f"{name}.toml").robot
    root = metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots")
    relative, lock = ARMS[name]
    return load_urdf(root / relative, name=name, lock=list(lock)).robot


def counts(parts) -> dict:
    """mul, add, div of a (temporaries, reduced) program."""
    temporaries, reduced = parts
    ops = operation_counts([e for _, e in temporaries] + list(reduced))
    return {k: ops.get(k, 0) for k in ("mul", "add", "div")}


def cheapest(programs) -> dict:
    """The counts of the program the lowering would keep: fewest mul + div, then add."""
    return min((counts(p) for p in programs), key=lambda c: (c["mul"] + c["div"], c["add"]))


def cholesky(n: int, solves: int = 1) -> dict:
    """The loops of templates/c/robot.c.j2 (derive.lowering.cholesky_counts, which the lowering
    compares the kernels with): tau - h, M = L L^T (n square roots), then `solves` pairs of
    triangular solves."""
    return cholesky_counts(n, solves)


def _plus(*parts) -> dict:
    return {k: sum(p[k] for p in parts) for k in ("mul", "add", "div")}


def rows(name: str) -> list:
    """(function, method, counts) of the robot: inverse dynamics, today's template functions, and
    every candidate of derive.articulated."""
    robot = robot_named(name)
    chain = customized.customizable_chain(robot)
    assert chain is not None, name
    n = robot.n
    ident = cheapest(customized.function_candidates("inverse_dynamics", robot, chain))
    mass = cheapest(customized.function_candidates("mass_matrix", robot, chain))
    bias = cheapest(customized.function_candidates("nonlinear_effects", robot, chain))
    id_derivatives = cheapest(derivatives.FUNCTIONS["inverse_dynamics_derivatives"](robot, chain))
    out = [("inverse_dynamics", "customized", ident),
           ("forward_dynamics", "today: M, h, Cholesky", _plus(mass, bias, cholesky(n))),
           ("forward_dynamics_derivatives", "today: + 3n solves", _plus(mass, bias, cholesky(n, 1 + 3 * n),
                                                                       id_derivatives))]
    for function in articulated.FUNCTIONS:
        out += [(function, c.method, counts((c.temporaries, c.reduced)))
                for c in articulated.candidates(function, robot, chain)]
    return out


def table(names=("puma560", "ur5", "panda")) -> str:
    """A markdown table of `rows` for each robot, with each count's ratio to its inverse dynamics."""
    lines = ["| robot | function | method | mul | add | div | mul+div / ID |", "|---|---|---|---|---|---|---|"]
    for name in names:
        found = rows(name)
        ident = found[0][2]["mul"] + found[0][2]["div"]
        for function, method, c in found:
            lines.append(f"| {name} | {function} | {method} | {c['mul']} | {c['add']} | {c['div']} | "
                         f"{(c['mul'] + c['div']) / ident:.2f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    print(table(tuple(sys.argv[1:]) or ("puma560", "ur5", "panda")))
