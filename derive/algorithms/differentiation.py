"""Forward-mode differentiation of recorded straight-line code (a `derive.customized.Recorder`).

The customized recursion records every intermediate as a named assignment; differentiating that
program assignment by assignment (the chain rule in evaluation order) gives derivatives that share
the recursion's intermediates, instead of differentiating expanded closed forms (which multiplies
their size). Each derivative of a name is itself a name in the same recorder, so CSE and the
dead-code pass treat function and derivatives as one program.

`seeds` give the derivatives of the program's inputs: a standard inertial parameter has derivative
1 with respect to itself (the regressor, tau being linear in them), a joint's C_i and S_i have
-S_i and C_i with respect to q_i (the derivatives with respect to the joint state).
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import sympy as sp

from derive.algorithms.customized import Recorder


def derivative(expr: sp.Expr, atom: sp.Symbol) -> sp.Expr:
    """d expr / d atom for the polynomial expressions a recorder holds (sums, products, integer
    powers of names and numbers), by the sum, product and power rules, each sum and product built
    once (sympy's diff rebuilds them term by term). sign() is constant: Coulomb friction's
    derivative is taken as 0, also at qd = 0."""
    if expr == atom:
        return sp.S.One
    if atom not in expr.free_symbols or isinstance(expr, sp.sign):
        return sp.S.Zero
    if expr.is_Add:
        return sp.Add(*[derivative(a, atom) for a in expr.args if atom in a.free_symbols])
    if expr.is_Mul:
        factors = expr.args
        return sp.Add(*[sp.Mul(*factors[:k], derivative(f, atom), *factors[k + 1:])
                        for k, f in enumerate(factors) if atom in f.free_symbols])
    if expr.is_Pow and expr.exp.is_Integer:
        return expr.exp * expr.base ** (expr.exp - 1) * derivative(expr.base, atom)
    return sp.diff(expr, atom)


def forward_mode(recorder: Recorder, outputs: Sequence[sp.Expr], variables: Sequence, seeds: Mapping) -> sp.Matrix:
    """The Jacobian d outputs / d variables (len(outputs) x len(variables)) of the program recorded
    in `recorder`, its entries names recorded in the same recorder. `seeds` maps each input symbol
    to {variable: its derivative} (an input absent from it is constant)."""
    index = {v: k for k, v in enumerate(variables)}
    tangent: dict[sp.Symbol, dict] = {s: {index[v]: sp.sympify(d) for v, d in ds.items() if d != 0}
                                      for s, ds in seeds.items()}
    for symbol, expr in list(recorder.assignments):
        row = _tangent(expr, tangent)
        if row:
            tangent[symbol] = {k: recorder.name(e) for k, e in row.items()}
    jac = sp.zeros(len(outputs), len(variables))
    for r, out in enumerate(outputs):
        for k, e in _tangent(sp.sympify(out), tangent).items():
            jac[r, k] = recorder.name(e)
    return jac


def _tangent(expr: sp.Expr, tangent: Mapping) -> dict:
    # {variable index: d expr / d variable} by the chain rule over the atoms with tangents
    terms: dict[int, list] = {}
    for atom in sorted(expr.free_symbols & tangent.keys(), key=lambda a: a.name):
        partial = derivative(expr, atom)
        if partial != 0:
            for k, d in tangent[atom].items():
                terms.setdefault(k, []).append(partial * d)
    row = {k: sp.Add(*t) for k, t in terms.items()}
    return {k: e for k, e in row.items() if e != 0}
