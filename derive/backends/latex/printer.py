"""The LaTeX printer of the document: the textbook notation (q_1, \\dot q_1, C_1, S_1, m_1, I_{xx1},
Khalil's standard and base parameters), plus the names a supplement of the document hands it as data.
"""
from __future__ import annotations

import re

from sympy.printing.latex import LatexPrinter

from derive.model import INERTIA_FIELDS

_JOINT = re.compile(r"^q(\d+)(_d|_dd|_tau)?$")  # q1_tau: joint 1's force, forward dynamics' input
_TRIG = re.compile(r"^([CS])(\d+)$")
_LINK = re.compile(r"^(m|cx|cy|cz|Ixx|Ixy|Ixz|Iyy|Iyz|Izz|fv|fc|Ia)(\d+)$")
# Names of the inverse kinematics (derive.inverse_kinematics) and the tool pose.
_SPECIAL = {"phi": r"\phi", "p_x": "p_x", "p_y": "p_y", "p_z": "p_z", "r2": "r^2", "elbow": r"\epsilon"}


def _indexed(base: str, index: str) -> str:
    # \theta_1 reads as the textbook's; braces only where the index has several characters
    return f"{base}_{index}" if len(index) == 1 else f"{base}_{{{index}}}"


def latex_symbol_name(name: str, prismatic: frozenset | set = frozenset()) -> str:
    """The textbook LaTeX for a symbol name: q1 -> \\theta_1 (d_3 for a prismatic joint 3),
    q1_d -> \\dot\\theta_1, q1_tau -> \\tau_1, C12 -> C_{12}, Ixx2 -> I_{xx2}, Ia1 -> I_{a1}, phi -> \\phi, l1 -> l_1."""
    joint = _JOINT.match(name)
    if joint:
        index, rate = joint.groups()
        if rate == "_tau":
            return _indexed(r"\tau", index)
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

    def _print_FoldAngle(self, expr):
        return self._function("wrap", *expr.args)
