"""The parts of the C and Python printers they share: exact float literals, small integer powers
as products, and input symbols printed as the names the render model gives them.
"""
from __future__ import annotations

import math
import struct
from typing import Any

import sympy as sp
from sympy.core.exprtools import decompose_power
from sympy.printing.precedence import PRECEDENCE, precedence

from derive.model import ModelError
from derive.simplification import leading_term, minus_sign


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


class Unreproduced(Exception):
    """A node the fast walk does not reproduce: sympy's own printer prints the whole statement."""


# The node types the fast walk prints through the printer's own methods, with no side effect on
# the printer's state (number constants to declare, unsupported functions) and no dependence on
# where they sit: every other type sends the statement to sympy's printer.
_LEAVES = (sp.Symbol, sp.Integer, sp.Rational, sp.Float, sp.sin, sp.cos, sp.sign, sp.atan2)
_ADD, _MUL, _POW = PRECEDENCE["Add"], PRECEDENCE["Mul"], PRECEDENCE["Pow"]


def _factors(expr) -> list:
    # sympy's as_ordered_factors of a product that is commutative throughout
    return _factors_of(expr.args)


def _factors_of(args) -> list:
    if not all(f.is_commutative for f in args):
        raise Unreproduced
    return sorted(args, key=_sort_key)


def _sort_key(expr):
    return expr.sort_key()


def _is_finite_number(expr) -> bool:
    return expr.is_Rational or expr.is_Float


def _precedence(item) -> int:
    # sympy's precedence(), with precedence_Mul's minus-sign test done without building -item
    if item.is_Mul:
        if any(hasattr(arg, "precedence") and isinstance(arg, sp.Function) for arg in item.args):
            raise Unreproduced
        return _ADD if minus_sign(item) else _MUL
    return precedence(item)


def _monomial(factor) -> tuple:
    # sympy's decompose_power of one factor of a term: (base, integer exponent)
    if factor.is_number or not factor.is_commutative:
        raise Unreproduced  # as_terms folds numeric factors into the coefficient
    if factor.is_Pow:
        if factor.exp.is_Integer:
            return factor.base, int(factor.exp)
        return decompose_power(factor)
    return factor, 1


def _fraction(args) -> tuple:
    # CodePrinter._print_Mul's numerator, denominator and the x**-1 of products that keep parentheses
    numerator, denominator, pow_paren = [], [], []
    for item in args:
        if item.is_Pow and item.exp.is_Rational and item.exp.is_negative:
            if item.exp != -1:
                denominator.append(sp.Pow(item.base, -item.exp, evaluate=False))
            else:
                if len(item.args[0].args) != 1 and isinstance(item.base, sp.Mul):
                    pow_paren.append(item)
                denominator.append(sp.Pow(item.base, -item.exp))
        else:
            numerator.append(item)
    return numerator or [sp.S.One], denominator, pow_paren


def ordered_terms(expr) -> list:
    """The terms of a sum in the order of sympy's `Expr.as_ordered_terms()` (the code printers'
    default, lexicographic in the sorted generators, highest power first), computed from the terms'
    cached sort keys instead of sympy's general `as_terms`; raises Unreproduced where sympy would
    compare coefficients (two terms with one monomial) or fold numbers."""
    args = expr.args
    numbers = sorted(args, key=lambda x: not isinstance(x, (sp.Number, sp.NumberSymbol)))
    if len(numbers) == 2 and isinstance(numbers[0], (sp.Number, sp.NumberSymbol)) and numbers[1].is_Mul:
        # as_ordered_terms' special case: 1 - 2*x stays in that order
        inner = sorted(numbers[1].args, key=lambda x: not isinstance(x, (sp.Number, sp.NumberSymbol)))
        if len(inner) == 2 and isinstance(inner[0], sp.Number) and numbers[0].is_positive and inner[0].is_negative:
            return numbers
    powers = []
    for term in args:
        if term.is_Order:
            raise Unreproduced
        rest = term.as_coeff_Mul()[1]
        powers.append(dict(_monomial(f) for f in sp.Mul.make_args(rest)) if rest is not sp.S.One else {})
    gens = sorted({g for p in powers for g in p}, key=_sort_key)
    keyed = sorted(((tuple(-p.get(g, 0) for g in gens), k) for k, p in enumerate(powers)))
    if any(a[0] == b[0] for a, b in zip(keyed, keyed[1:])):
        raise Unreproduced
    return [args[k] for _, k in keyed]


class FastPrinting:
    """A printer's walk over a statement of a straight-line program (derive.ir.Program): sums,
    products and small powers printed as sympy's code printers print them (the same term order,
    parentheses and signs) from cached sort keys, each distinct subexpression printed once; any
    other node sends the statement to sympy's printer (`doprint` falls back), so the text is
    always sympy's. tests/test_printing.py compares the two on every statement of every shipped
    robot."""

    # what the sympy code printer it is mixed into provides, and the render model's symbol names
    names: dict
    _print_level: int
    _texts: dict
    _not_supported: set
    _number_symbols: set
    _format_code: Any

    def doprint(self, expr, assign_to=None):
        """The statement's code, by the fast walk where it reproduces sympy's text, else by sympy."""
        if assign_to is None and isinstance(expr, sp.Expr):
            try:
                return self.fast_statement(expr)
            except Unreproduced:
                pass
        return super().doprint(expr, assign_to)

    def fast_statement(self, expr) -> str:
        """The statement's text by the walk alone (CodePrinter.doprint for one expression that
        declares no constants and needs no comments); raises Unreproduced where sympy must print it."""
        if not hasattr(self, "_texts"):
            self._texts = {}
        self._fast, self._not_supported, self._number_symbols = True, set(), set()
        try:
            lines = self._print(expr).splitlines()
        finally:
            self._fast = False
        if self._not_supported or self._number_symbols:
            raise Unreproduced
        return "\n".join(self._format_code(lines))

    def _print(self, expr, **kwargs):
        if not getattr(self, "_fast", False) or kwargs:
            return super()._print(expr, **kwargs)
        # a text depends on its node and on whether it is the whole statement (sympy's Python
        # printers print a Float alone in full precision): only nested texts are cached
        nested = self._print_level > 0
        text = self._texts.get(expr) if nested else None
        if text is None:
            text = self._fast_node(expr)
            if nested:
                self._texts[expr] = text
        return text

    def _fast_node(self, expr) -> str:
        if expr.is_Add or expr.is_Mul:
            self._print_level += 1  # as Printer._print counts the depth
            try:
                return self._fast_add(expr) if expr.is_Add else self._fast_mul(expr)
            finally:
                self._print_level -= 1
        if expr.is_Pow or isinstance(expr, _LEAVES) or type(expr).__name__ == "WrapAngle":
            if expr.is_Number and not _is_finite_number(expr):
                raise Unreproduced
            if expr.is_Symbol and expr not in self.names:
                raise Unreproduced  # reserved words and dereferences are sympy's business
            return super()._print(expr)  # type: ignore[misc]  # the sympy printer's method
        raise Unreproduced

    def _fast_parenthesize(self, item, level: float) -> str:
        # StrPrinter.parenthesize (not strict)
        text = self._print(item)
        return f"({text})" if _precedence(item) <= level else text

    def _fast_add(self, expr) -> str:
        # StrPrinter._print_Add over CodePrinterMixin._as_ordered_terms' order
        terms = ordered_terms(expr)
        first = leading_term(terms)
        terms = [terms[first]] + terms[:first] + terms[first + 1:]
        parts = []
        for term in terms:
            text = self._print(term)
            sign = "+"
            if text.startswith("-"):
                sign, text = "-", text[1:]
            parts.extend([sign, f"({text})" if _precedence(term) < _ADD else text])
        sign = parts.pop(0)
        return ("" if sign == "+" else sign) + " ".join(parts)

    def _fast_mul(self, expr) -> str:
        # CodePrinter._print_Mul, its coefficient's sign taken out as _keep_coeff would
        if expr in getattr(self, "math_macros", ()):
            raise Unreproduced
        prec = _precedence(expr)
        c, rest = expr.as_coeff_Mul()
        sign, args = ("-", self._without_sign(-c, rest)) if c < 0 else ("", _factors(expr))
        numerator, denominator, pow_paren = _fraction(args)
        if len(numerator) == 1 and sign == "-":
            a_str = [self._fast_parenthesize(numerator[0], 0.5 * (_POW + _MUL))]
        else:
            a_str = [self._fast_parenthesize(x, prec) for x in numerator]
        b_str = [self._fast_parenthesize(x, prec) for x in denominator]
        for item in pow_paren:
            if item.base in denominator:
                b_str[denominator.index(item.base)] = f"({b_str[denominator.index(item.base)]})"
        if not denominator:
            return sign + "*".join(a_str)
        if len(denominator) == 1:
            return sign + "*".join(a_str) + "/" + b_str[0]
        return sign + "*".join(a_str) + f"/({'*'.join(b_str)})"

    @staticmethod
    def _without_sign(coeff, rest) -> list:
        # the ordered factors of _keep_coeff(coeff, rest): coeff > 0 times the rest of a product
        if coeff is sp.S.One:
            return _factors(rest) if rest.is_Mul else [rest]
        if rest.is_Mul:
            if rest.args[0].is_Number:
                raise Unreproduced
            return _factors_of([coeff, *rest.args])
        if rest.is_number:
            raise Unreproduced  # coeff*rest would fold
        return sorted([coeff, rest], key=_sort_key)


def _product(base: str, exponent: int) -> str:
    return "*".join([base] * exponent)


class CodePrinterMixin(FastPrinting):
    """What the C and numpy printers share: symbols mapped to accessors (`names`), exact float
    literals for rationals, small integer powers as products, 1/x for x**-1, and sums that start
    with a positive term where they have one; statements printed by FastPrinting's walk."""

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
