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

from derive.customized import Recorder

# sign(qd) is differentiated as 0 everywhere (Coulomb friction: its derivative at qd = 0 is defined as 0)
_CONSTANT_CALLS = (sp.sign,)


def _partials(expr: sp.Expr, known: set) -> list:
    # (atom, d expr / d atom) for every atom of expr with derivatives; sign() is held constant
    held = {c: sp.Dummy() for c in expr.atoms(*_CONSTANT_CALLS)}
    plain = expr.xreplace(held) if held else expr
    back = {v: k for k, v in held.items()}
    return [(a, sp.diff(plain, a).xreplace(back)) for a in sorted(plain.free_symbols & known, key=sp.default_sort_key)]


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
    row: dict[int, sp.Expr] = {}
    for atom, partial in _partials(expr, set(tangent)):
        if partial == 0:
            continue
        for k, d in tangent[atom].items():
            row[k] = row.get(k, sp.S.Zero) + partial * d
    return {k: e for k, e in row.items() if e != 0}
