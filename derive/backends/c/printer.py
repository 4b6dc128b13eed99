"""The C99 printer of the generated C: input symbols as array accessors, float literals, products
for small powers, `remainder` for a wrapped angle; float arithmetic for the `_f` variants."""
from __future__ import annotations

from sympy.codegen.ast import float32, real
from sympy.printing.c import C99CodePrinter

from derive.backends.code_printer import CodePrinterMixin, float_literal, single_literal


class CPrinter(CodePrinterMixin, C99CodePrinter):
    """C99 printer; `names` maps symbols to C text, `prefix` names the file's macros (<PREFIX>_PI)."""

    def __init__(self, names: dict, prefix: str = "robot", single: bool = False, settings: dict | None = None):
        # single: float arithmetic (cosf, 0.5F), for the _f variants
        super().__init__({**({"type_aliases": {real: float32}} if single else {}), **(settings or {})})
        self.names = names
        self.prefix = prefix
        self.suffix = "F" if single else ""

    def _print_Rational(self, expr):
        return single_literal(expr) if self.suffix else float_literal(expr)

    def _print_Integer(self, expr):
        # floating literals everywhere: 2 must not become an int division partner, 1e20 no integer
        return self._print_Rational(expr)

    def _print_FoldAngle(self, expr):
        return f"{self.prefix}_fold_angle({self._print(expr.args[0])})"

    def _print_WrapAngle(self, expr):
        return f"remainder({self._print(expr.args[0])}, 2.0*{self.prefix.upper()}_PI)"

    def _print_Pi(self, expr):
        # C99's <math.h> has no M_PI (POSIX adds it, -std=c99 leaves it out): the file's own macro
        return f"{self.prefix.upper()}_PI"
