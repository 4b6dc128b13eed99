"""The spec types: what a generated function takes and returns (`FunctionSpec`, its `Argument`s
and `Output`s, any number of them), and the `Program` it is lowered to: straight-line code ready
for the printers, with its operation count.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive.simplification import operation_counts


@dataclass(frozen=True)
class Argument:
    """An input array: its name, the symbols of its entries in order, and what it is."""

    name: str
    symbols: tuple
    doc: str


@dataclass(frozen=True)
class Output:
    """An output array: its name, its value (a matrix; a column for vectors) and what it is."""

    name: str
    value: sp.Matrix
    doc: str


@dataclass(frozen=True)
class FunctionSpec:
    """One generated function: name (without the robot prefix), summary, inputs besides the
    parameter vector, and outputs. The parameter vector is the robot's `p` unless `vector` names
    another one (its entries `vector_symbols`), such as the grouped parameters `beta`."""

    name: str
    doc: str
    inputs: tuple
    outputs: tuple
    vector: str = "p"
    vector_symbols: tuple = ()
    alternatives: tuple = ()  # other output tuples with the same values (other recursion variants)


@dataclass(frozen=True)
class Program:
    """A spec after CSE: the trigonometric inputs it needs (symbol, function, joint variable), the
    entries of its parameter vector it reads (as (index, symbol), in vector order), temporaries
    (symbol, expr) in evaluation order, and each output's entries (row-major) in terms of them."""

    spec: FunctionSpec
    trig: tuple
    parameters: tuple
    temporaries: tuple
    outputs: tuple

    @property
    def used_symbols(self) -> set:
        """Every symbol the function reads: inputs, parameters, trig symbols' joint variables, temporaries."""
        return set().union(*(sp.sympify(e).free_symbols for _, es in self.outputs for e in es),
                           *(e.free_symbols for _, e in self.temporaries), *(q.free_symbols for _, _, q in self.trig))

    @property
    def unused_inputs(self) -> tuple:
        """Names of inputs the outputs do not depend on (C must say so to compile warning-free)."""
        used = self.used_symbols
        return tuple(a.name for a in self.spec.inputs if not used & set(a.symbols))


def operation_count(program: Program) -> dict:
    """Floating-point operations of a generated function as printed (see
    `derive.simplification.operation_counts`), its sin/cos calls included."""
    exprs = [e for _, e in program.temporaries] + [e for _, es in program.outputs for e in es]
    return operation_counts(exprs + [sp.Function(fn)(q) for _, fn, q in program.trig])
