"""The printers of the generated Python module: numpy for its chunk kernels, plain floats (`math`)
for its single-sample kernels."""
from __future__ import annotations

from sympy.printing.numpy import NumPyPrinter
from sympy.printing.precedence import PRECEDENCE
from sympy.printing.pycode import PythonCodePrinter

from derive.backends.code_printer import CodePrinterMixin, float_literal


class NumpyPrinter(CodePrinterMixin, NumPyPrinter):
    """numpy printer; `names` maps symbols to Python text."""

    def __init__(self, names: dict, settings: dict | None = None):
        super().__init__(settings or {})
        self.names = names

    def _print_WrapAngle(self, expr):
        return f"_wrap_angle({self._print(expr.args[0])})"

    def _print_FoldAngle(self, expr):
        return f"_fold_angle({self._print(expr.args[0])})"


class ScalarPrinter(CodePrinterMixin, PythonCodePrinter):
    """Python printer for one sample in plain floats (`math.cos`, no numpy); `names` maps symbols
    to Python text."""

    def __init__(self, names: dict, settings: dict | None = None):
        super().__init__(settings or {})
        self.names = names

    def _print_Integer(self, expr):
        # float literals keep every operation float by float, which CPython runs fastest
        return float_literal(expr)

    def _print_sign(self, expr):
        # numpy.sign's values (0.0 at 0) without a call; the argument is a pure expression
        x = self.parenthesize(expr.args[0], PRECEDENCE["Relational"])
        return f"(1.0 if {x} > 0.0 else -1.0 if {x} < 0.0 else 0.0)"

    def _print_WrapAngle(self, expr):
        # as C's remainder(): the result lies in [-pi, pi]
        return f"math.remainder({self._print(expr.args[0])}, 2.0*math.pi)"
