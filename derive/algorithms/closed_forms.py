"""Closed forms of the dynamics where they are short, for robots of any size: each entry of the
lowered gravity vector, mass matrix, Coriolis matrix and potential energy with its temporaries
substituted back, in normal form (derive.simplification.normal_form), kept when it has at most
MAX_TERMS terms. An entry whose substituted expression is already large (more than MAX_TREE nodes,
counted as a tree) is not expanded at all: it is long, and the document refers it to the recursion.
The expanded derivation of small robots (derive.algorithms.dynamics) prints every entry instead.
"""
from __future__ import annotations

import sympy as sp

from derive.ir import Program, ShortForms
from derive.model import Robot
from derive.simplification import normal_form

MAX_TERMS = 12  # terms of an entry, in normal form, that the document prints in closed form
MAX_TREE = 3000  # nodes of an entry with its temporaries substituted, beyond which it is not expanded
FUNCTIONS = {"gravity": "gravity", "mass_matrix": "mass", "coriolis_matrix": "coriolis", "potential_energy": "potential"}


def _tree_size(expr: sp.Expr, sizes: dict) -> int:
    # the size of the expression as a tree, each subexpression object measured once. Keyed by
    # identity, not by value: comparing two equal but distinct large subtrees walks both as trees,
    # which costs exponential time on the shared subexpressions of a substituted program (a
    # 7-joint arm's Coriolis matrix: minutes). The value keeps the object alive, so no id is reused.
    key = id(expr)
    if key not in sizes:
        sizes[key] = (expr, 1 + sum(_tree_size(a, sizes) for a in expr.args))
    return sizes[key][1]


def substituted(program: Program) -> list:
    """The program's output entries (row-major, every output in turn) with its temporaries and its
    trigonometric inputs' names kept as they are (C_i, S_i), the temporaries substituted back."""
    values: dict = {}
    for symbol, expr in program.temporaries:
        values[symbol] = expr.xreplace(values)
    return [sp.sympify(e).xreplace(values) for _, entries in program.outputs for e in entries]


def short_entry(expr: sp.Expr, robot: Robot, sizes: dict) -> sp.Expr | None:
    """`expr` in normal form if that has at most MAX_TERMS terms, else None."""
    if _tree_size(expr, sizes) > MAX_TREE:
        return None
    form = normal_form(expr, robot)
    return form if len(sp.Add.make_args(form)) <= MAX_TERMS else None


def short_forms(robot: Robot, programs) -> ShortForms:
    """The short closed forms of the generated gravity, mass_matrix (upper triangle),
    coriolis_matrix and potential_energy, each entry an expression or None (long)."""
    found: dict = {}
    sizes: dict = {}
    for program in programs:
        key = FUNCTIONS.get(program.spec.name)
        if key is None:
            continue
        entries = [short_entry(e, robot, sizes) for e in substituted(program)]
        if key == "mass":  # the symmetric matrix's upper triangle, row by row
            n = robot.n
            entries = [entries[n * i + j] if j >= i else None for i in range(n) for j in range(n)]
        found[key] = tuple(entries)
    return ShortForms(found.get("gravity", ()), found.get("mass", ()), found.get("coriolis", ()),
                      found.get("potential", (None,))[0] if found.get("potential") else None, MAX_TERMS)
