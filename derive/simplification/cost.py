"""The cost model: floating-point operations of straight-line code, counted as the printers print
it. Every choice between two programs (variants, rewrites, engines) is made by these counts.
"""
from __future__ import annotations

from collections.abc import Iterable

import sympy as sp


def operation_counts(exprs: Iterable[sp.Expr], constants: frozenset = frozenset()) -> dict:
    """Floating-point operations of straight-line code as the code printers print it:
    multiplications (x**2 counts one, a rational coefficient one), additions (a subtraction counts
    one, and so does a negation that is not a subtraction: -x alone, or the leading term of a sum
    of negative terms), divisions (x**-1) and calls by function name (cos, sin, sign, ...).
    Subexpressions of `constants` alone count nothing: they are computed once per parameter set."""
    counts = {"mul": 0, "add": 0, "div": 0}
    for e in exprs:
        _count(sp.sympify(e), counts, frozenset(constants))
    return counts


def minus_sign(term: sp.Expr) -> bool:
    """`term.could_extract_minus_sign()`, without building -term for a product with a finite
    numeric coefficient (sympy's test compares the product with its negation, which such a product
    never equals): the printers and the cost model ask it of every term of every sum."""
    if term.is_Mul:
        c = term.args[0]
        if not c.is_Number:
            return False
        if c.is_Rational or c.is_Float:
            return bool(c.is_extended_negative)
    return term.could_extract_minus_sign()


def leading_term(terms: Iterable[sp.Expr]) -> int:
    """Index of the term a sum should print first so that it needs no unary minus: a positive
    term, else one whose negative coefficient prints as a literal (-0.5*x), else the first."""
    def literal(t):
        coeff = t.as_coeff_Mul()[0]
        return coeff.is_negative and coeff != -1
    for test in (lambda t: not minus_sign(t), literal):
        found = next((k for k, t in enumerate(terms) if test(t)), None)
        if found is not None:
            return found
    return 0


def _count(e, counts, constants, term: bool = False) -> None:
    # term: e is a term of a sum, where a leading minus prints as a subtraction
    if e.is_Atom or (constants and e.free_symbols <= constants):
        return
    if e.is_Add:
        first = e.args[leading_term(e.args)]
        counts["add"] += len(e.args) - 1 + (minus_sign(first) and first.as_coeff_Mul()[0] == -1)
        for arg in e.args:
            _count(arg, counts, constants, term=True)
        return
    if e.is_Mul:
        factors = [a for a in e.args if a is not sp.S.NegativeOne]
        counts["add"] += len(factors) < len(e.args) and not term  # a negation
        counts["mul"] += max(len(factors) - 1, 0)  # a rational coefficient prints as a float factor
    elif e.is_Pow:
        _count_power(e, counts)
    else:
        name = type(e).__name__.lower()
        counts[name] = counts.get(name, 0) + 1
    for arg in e.args:
        _count(arg, counts, constants)


def _count_power(e, counts) -> None:
    exp = e.exp
    if exp.is_Integer and exp > 0:
        counts["mul"] += int(exp) - 1
    elif exp == -1:
        counts["div"] += 1
    else:
        name = "sqrt" if exp == sp.S.Half else "pow"
        counts[name] = counts.get(name, 0) + 1
