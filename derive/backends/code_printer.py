"""The parts of the C and Python printers they share: exact float literals, small integer powers
as products, and input symbols printed as the names the render model gives them.
"""
from __future__ import annotations

import math
import struct

import sympy as sp
from sympy.printing.precedence import PRECEDENCE

from derive.model import ModelError
from derive.simplification import leading_term


def float_literal(value) -> str:
    """The double nearest to an exact number, as a literal that reads back as that double in C and
    Python (`1e+20`, `0.5`, `3.0`): never an integer literal, which would overflow past 2^63."""
    try:
        number = float(value)  # sympy rounds a Rational correctly to 53 bits
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        raise ModelError(f"the constant {sp.sstr(value)[:40]} of the generated code is beyond double range")
    text = repr(number)
    return text if ("." in text or "e" in text) else text + ".0"


def single_literal(value) -> str:
    """A float (single-precision) literal: `0.5F`, or `(float)1e+60` where the number is beyond
    float's range or below its smallest subnormal (a suffixed literal would not compile warning-free;
    the cast gives what float arithmetic would, inf or 0)."""
    text = float_literal(value)
    number = float(text)
    try:
        rounded = struct.unpack("f", struct.pack("f", number))[0]
    except OverflowError:
        rounded = math.inf
    return f"((float){text})" if math.isinf(rounded) or (rounded == 0.0) != (number == 0.0) else text + "F"


def _product(base: str, exponent: int) -> str:
    return "*".join([base] * exponent)


class CodePrinterMixin:
    """What the C and numpy printers share: symbols mapped to accessors (`names`), exact float
    literals for rationals, small integer powers as products, 1/x for x**-1, and sums that start
    with a positive term where they have one."""

    def _as_ordered_terms(self, expr, order=None):
        # -a*b + c would print a negation and an addition, c - a*b one subtraction
        terms = super()._as_ordered_terms(expr, order=order)
        first = leading_term(terms)
        return [terms[first]] + terms[:first] + terms[first + 1:]

    def _print_Symbol(self, expr):
        return self.names.get(expr, super()._print_Symbol(expr))

    def _print_Rational(self, expr):
        return float_literal(expr)

    def _print_Integer(self, expr):
        # small integers as the language prints them; past 2^53 a float literal (exact or nearest)
        return float_literal(expr) if abs(int(expr)) >= 2 ** 53 else super()._print_Integer(expr)

    def _print_Pow(self, expr):
        base, exp = expr.as_base_exp()
        if exp.is_Integer and 2 <= exp <= 4:
            return "(" + _product(self.parenthesize(base, PRECEDENCE["Mul"]), int(exp)) + ")"
        if exp == -1:
            return "1.0/" + self.parenthesize(base, PRECEDENCE["Pow"])
        return super()._print_Pow(expr)
