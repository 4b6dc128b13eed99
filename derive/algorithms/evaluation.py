"""A recorded straight-line program (a `derive.algorithms.customized.Recorder`'s assignments and its
outputs) evaluated over any number type: exact rationals, polynomials over QQ, integers modulo a
prime, floats. The base parameters evaluate the one customized recursion this way, at exact
states, instead of a second recursion written for their number types.

The program is compiled once (only what the outputs need, each expression a small tree of sums,
products and integer powers) and then evaluated at as many inputs as wanted: `values` gives the
inputs (symbols, and atoms such as sign(qd1)) in the number type, `number` turns a sympy constant
into it.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import sympy as sp

ADD, MUL, POW, CONSTANT, INPUT = range(5)


@dataclass(frozen=True)
class CompiledProgram:
    """The assignments the outputs need, in evaluation order, and the outputs, as trees: (ADD,
    terms), (MUL, factors), (POW, base, exponent), (CONSTANT, sympy number), (INPUT, atom)."""

    assignments: tuple
    outputs: tuple


def _tree(expr: sp.Expr):
    if expr.is_Number:
        return (CONSTANT, expr)
    if expr.is_Add:
        return (ADD, tuple(_tree(a) for a in expr.args))
    if expr.is_Mul:
        return (MUL, tuple(_tree(a) for a in expr.args))
    if expr.is_Pow and expr.exp.is_Integer and expr.exp > 0:
        return (POW, _tree(expr.base), int(expr.exp))
    return (INPUT, expr)  # a symbol, a name of an earlier assignment, or an atom like sign(qd1)


def compile_program(assignments: Sequence[tuple], outputs: Sequence[sp.Expr]) -> CompiledProgram:
    """The program of `assignments` [(name, expression)] that computes `outputs`, dead code dropped."""
    outputs = [sp.sympify(e) for e in outputs]
    needed = set().union(*(e.free_symbols for e in outputs))
    kept = []
    for name, expr in reversed(assignments):
        if name in needed:
            kept.append((name, _tree(expr)))
            needed |= expr.free_symbols
    return CompiledProgram(tuple(reversed(kept)), tuple(_tree(e) for e in outputs))


def evaluate(program: CompiledProgram, values: Mapping, number: Callable) -> list:
    """The outputs of `program` with its inputs set to `values` ({atom: value}); constants become
    `number(c)`. Every input the program reads must be in `values`."""
    known = dict(values)
    constants: dict = {}

    def value(node):
        kind = node[0]
        if kind == INPUT:
            return known[node[1]]
        if kind == CONSTANT:
            if node[1] not in constants:
                constants[node[1]] = number(node[1])
            return constants[node[1]]
        if kind == POW:
            base = value(node[1])
            result = base
            for _ in range(node[2] - 1):
                result = result * base
            return result
        parts = [value(child) for child in node[1]]
        result = parts[0]
        for part in parts[1:]:
            result = result + part if kind == ADD else result * part
        return result

    for name, tree in program.assignments:
        known[name] = value(tree)
    return [value(tree) for tree in program.outputs]
