"""Sympy printers for the generated code and the LaTeX document.

Each printer is a subclass that overrides `_print_<Class>`: input symbols become array accessors
(`q[0]` in C) or the Python kernels' locals, small integer powers become products, rationals become
exact float literals, and the LaTeX printer writes the paper's notation. The numpy printer writes
the Python module's chunk kernels, the scalar printer its single-sample kernels in plain floats.
"""
from __future__ import annotations

import math
import re
import struct

import sympy as sp
from sympy.codegen.ast import float32, real
from sympy.printing.c import C99CodePrinter
from sympy.printing.latex import LatexPrinter
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.pycode import PythonCodePrinter
from sympy.printing.precedence import PRECEDENCE

from derive.model import INERTIA_FIELDS, ModelError
from derive.simplification import leading_term


class WrapAngle(sp.Function):
    """An angle reduced to [-pi, pi] (the IEEE remainder modulo 2 pi); printed per language."""

    nargs = 1


def _float_literal(value) -> str:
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


def _single_literal(value) -> str:
    """A float (single-precision) literal: `0.5F`, or `(float)1e+60` where the number is beyond
    float's range or below its smallest subnormal (a suffixed literal would not compile warning-free;
    the cast gives what float arithmetic would, inf or 0)."""
    text = _float_literal(value)
    number = float(text)
    try:
        rounded = struct.unpack("f", struct.pack("f", number))[0]
    except OverflowError:
        rounded = math.inf
    return f"((float){text})" if math.isinf(rounded) or (rounded == 0.0) != (number == 0.0) else text + "F"


def _product(base: str, exponent: int) -> str:
    return "*".join([base] * exponent)


class _CodePrinterMixin:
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
        return _float_literal(expr)

    def _print_Integer(self, expr):
        # small integers as the language prints them; past 2^53 a float literal (exact or nearest)
        return _float_literal(expr) if abs(int(expr)) >= 2 ** 53 else super()._print_Integer(expr)

    def _print_Pow(self, expr):
        base, exp = expr.as_base_exp()
        if exp.is_Integer and 2 <= exp <= 4:
            return "(" + _product(self.parenthesize(base, PRECEDENCE["Mul"]), int(exp)) + ")"
        if exp == -1:
            return "1.0/" + self.parenthesize(base, PRECEDENCE["Pow"])
        return super()._print_Pow(expr)


class CPrinter(_CodePrinterMixin, C99CodePrinter):
    """C99 printer; `names` maps symbols to C text, `prefix` names the file's macros (<PREFIX>_PI)."""

    def __init__(self, names: dict, prefix: str = "robot", single: bool = False, settings=None):
        # single: float arithmetic (cosf, 0.5F), for the _f variants
        super().__init__({**({"type_aliases": {real: float32}} if single else {}), **(settings or {})})
        self.names = names
        self.prefix = prefix
        self.suffix = "F" if single else ""

    def _print_Rational(self, expr):
        return _single_literal(expr) if self.suffix else _float_literal(expr)

    def _print_Integer(self, expr):
        # floating literals everywhere: 2 must not become an int division partner, 1e20 no integer
        return self._print_Rational(expr)

    def _print_WrapAngle(self, expr):
        return f"remainder({self._print(expr.args[0])}, 2.0*{self.prefix.upper()}_PI)"


class NumpyPrinter(_CodePrinterMixin, NumPyPrinter):
    """numpy printer; `names` maps symbols to Python text."""

    def __init__(self, names: dict, settings=None):
        super().__init__(settings or {})
        self.names = names

    def _print_WrapAngle(self, expr):
        return f"_wrap_angle({self._print(expr.args[0])})"


class ScalarPrinter(_CodePrinterMixin, PythonCodePrinter):
    """Python printer for one sample in plain floats (`math.cos`, no numpy); `names` maps symbols
    to Python text."""

    def __init__(self, names: dict, settings=None):
        super().__init__(settings or {})
        self.names = names

    def _print_Integer(self, expr):
        # float literals keep every operation float by float, which CPython runs fastest
        return _float_literal(expr)

    def _print_sign(self, expr):
        # numpy.sign's values (0.0 at 0) without a call; the argument is a pure expression
        x = self.parenthesize(expr.args[0], PRECEDENCE["Relational"])
        return f"(1.0 if {x} > 0.0 else -1.0 if {x} < 0.0 else 0.0)"

    def _print_WrapAngle(self, expr):
        # as C's remainder(): the result lies in [-pi, pi]
        return f"math.remainder({self._print(expr.args[0])}, 2.0*math.pi)"


_JOINT = re.compile(r"^q(\d+)(_d|_dd)?$")
_TRIG = re.compile(r"^([CS])(\d+)$")
_LINK = re.compile(r"^(m|cx|cy|cz|Ixx|Ixy|Ixz|Iyy|Iyz|Izz|fv|fc|Ia)(\d+)$")


def paper_symbol_name(name: str, prismatic: set) -> str:
    """The paper's LaTeX for a symbol name: q1 -> theta_1 (d_3 for a prismatic joint), q1_d -> its
    dot, C12 -> C_{12}, Ixx2 -> I_{xx2}, m_eff -> m_{eff}, Lambda -> Lambda."""
    joint = _JOINT.match(name)
    if joint:
        index, rate = joint.groups()
        base = f"d_{{{index}}}" if int(index) in prismatic else f"\\theta_{{{index}}}"
        return {None: base, "_d": f"\\dot{{{base}}}", "_dd": f"\\ddot{{{base}}}"}[rate]
    trig = _TRIG.match(name)
    if trig:
        return f"{trig.group(1)}_{{{trig.group(2)}}}"
    link = _LINK.match(name)
    if link:
        field, index = link.groups()
        if field in INERTIA_FIELDS:
            return f"I_{{{field[1:]}{index}}}"
        if field == "Ia":
            return f"I_{{a{index}}}"
        return f"{field[0]}_{{{field[1:]}{index}}}" if len(field) == 2 else f"{field}_{{{index}}}"
    special = {"m_eff": "m_{\\mathrm{eff}}", "Lambda": "\\Lambda", "Omega": "\\Omega", "phi": "\\phi",
               "p_x": "p_x", "p_y": "p_y", "p_z": "p_z", "r2": "r^2", "elbow": "\\epsilon"}
    if name in special:
        return special[name]
    plain = re.match(r"^([a-z])(\d+)$", name)
    return f"{plain.group(1)}_{{{plain.group(2)}}}" if plain else name


class PaperLatexPrinter(LatexPrinter):
    """LaTeX in the paper's notation; `prismatic` is the set of 1-based prismatic joint indices."""

    def __init__(self, prismatic=frozenset(), settings=None):
        super().__init__({"mul_symbol": None, "order": "none", **(settings or {})})
        self.prismatic = set(prismatic)

    def _print_Symbol(self, expr, style="plain"):
        return paper_symbol_name(expr.name, self.prismatic)

    def _print_WrapAngle(self, expr):
        return r"\operatorname{wrap}\left(" + self._print(expr.args[0]) + r"\right)"
