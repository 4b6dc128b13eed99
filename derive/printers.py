"""Sympy printers for the generated code and the LaTeX document.

Each printer is a subclass that overrides `_print_<Class>`: input symbols become array accessors
(`q[0]` in C) or the Python kernels' locals, small integer powers become products, rationals become
exact float literals, and the LaTeX printer writes the textbook notation (plus the names a
supplement of the document hands it as data). The numpy printer writes the Python module's chunk
kernels, the scalar printer its single-sample kernels in plain floats.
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
from sympy.printing.precedence import PRECEDENCE
from sympy.printing.pycode import PythonCodePrinter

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

    def __init__(self, names: dict, prefix: str = "robot", single: bool = False, settings: dict | None = None):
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

    def _print_Pi(self, expr):
        # C99's <math.h> has no M_PI (POSIX adds it, -std=c99 leaves it out): the file's own macro
        return f"{self.prefix.upper()}_PI"


class NumpyPrinter(_CodePrinterMixin, NumPyPrinter):
    """numpy printer; `names` maps symbols to Python text."""

    def __init__(self, names: dict, settings: dict | None = None):
        super().__init__(settings or {})
        self.names = names

    def _print_WrapAngle(self, expr):
        return f"_wrap_angle({self._print(expr.args[0])})"


class ScalarPrinter(_CodePrinterMixin, PythonCodePrinter):
    """Python printer for one sample in plain floats (`math.cos`, no numpy); `names` maps symbols
    to Python text."""

    def __init__(self, names: dict, settings: dict | None = None):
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
# Names of the inverse kinematics (derive.inverse_kinematics) and the tool pose.
_SPECIAL = {"phi": r"\phi", "p_x": "p_x", "p_y": "p_y", "p_z": "p_z", "r2": "r^2", "elbow": r"\epsilon"}


def _indexed(base: str, index: str) -> str:
    # \theta_1 reads as the textbook's; braces only where the index has several characters
    return f"{base}_{index}" if len(index) == 1 else f"{base}_{{{index}}}"


def latex_symbol_name(name: str, prismatic: frozenset | set = frozenset()) -> str:
    """The textbook LaTeX for a symbol name: q1 -> \\theta_1 (d_3 for a prismatic joint 3),
    q1_d -> \\dot\\theta_1, C12 -> C_{12}, Ixx2 -> I_{xx2}, Ia1 -> I_{a1}, phi -> \\phi, l1 -> l_1."""
    joint = _JOINT.match(name)
    if joint:
        index, rate = joint.groups()
        base = _indexed("d" if int(index) in prismatic else r"\theta", index)
        space = "" if base.startswith("\\") else " "  # \dot\theta_1, \dot d_3
        return {None: base, "_d": r"\dot" + space + base, "_dd": r"\ddot" + space + base}[rate]
    trig = _TRIG.match(name)
    if trig:
        return _indexed(*trig.groups())
    link = _LINK.match(name)
    if link:
        field, index = link.groups()
        if field in INERTIA_FIELDS:
            return f"I_{{{field[1:]}{index}}}"
        if field == "Ia":
            return f"I_{{a{index}}}"
        return f"{field[0]}_{{{field[1:]}{index}}}" if len(field) == 2 else _indexed(field, index)
    if name in _SPECIAL:
        return _SPECIAL[name]
    standard = _STANDARD.match(name)
    if standard:  # a standard or base dynamic parameter (Khalil's notation): ZZ_{1}, MX_{2R}
        field, index, grouped = standard.groups()
        return rf"\mathit{{{field}}}_{{{index}{grouped}}}"
    plain = re.match(r"^([a-z])(\d+)$", name)
    return _indexed(*plain.groups()) if plain else name


_STANDARD = re.compile(r"^(M|MX|MY|MZ|XX|XY|XZ|YY|YZ|ZZ|FV|FC|IA)([1-9][0-9]*)(R?)$")


class DocumentLatexPrinter(LatexPrinter):
    """LaTeX in the textbook notation of the document: `prismatic` is the set of 1-based prismatic
    joint indices; `notation` maps further symbol names to LaTeX (a paper's own groupings, e.g.
    {"Lambda": r"\\Lambda"}), supplied as data by whoever writes those symbols."""

    def __init__(self, prismatic: frozenset | set = frozenset(), notation: dict | None = None, settings: dict | None = None):
        super().__init__({"mul_symbol": None, "order": "none", **(settings or {})})
        self.prismatic = set(prismatic)
        self.notation = dict(notation or {})

    def _print_Symbol(self, expr, style="plain"):
        if expr.name in self.notation:
            return self.notation[expr.name]
        return latex_symbol_name(expr.name, self.prismatic)

    def _function(self, name: str, *args) -> str:
        # f(a, b): a named operator with plain parentheses (its arguments hold no fractions)
        return rf"\operatorname{{{name}}}(" + ", ".join(self._print(a) for a in args) + ")"

    def _print_atan2(self, expr):
        return self._function("atan2", *expr.args)

    def _print_sign(self, expr):
        return self._function("sgn", *expr.args)

    def _print_WrapAngle(self, expr):
        return self._function("wrap", *expr.args)
