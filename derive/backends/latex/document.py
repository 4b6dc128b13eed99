"""The LaTeX document's render model: the derivation of any robot description, every formula
printed here by `DocumentLatexPrinter` and placed by templates/latex/robot.tex.j2.

Display forms are rewritten for people, never for code: products C_a C_b - S_a S_b become C_ab
whenever that shortens the expression, long sums are broken into lines and wide vectors and
matrices into their entries, so that every display fits the text width.

Knowledge of one source (a paper's assumptions, groupings, errata, its own notation) is no part of
this module: it comes in as a `Supplement`, plain data and a builder of extra sections, each placed
by the template the supplement names.
"""
from __future__ import annotations

import re
from decimal import Decimal

import sympy as sp

from derive.backends.latex.printer import DocumentLatexPrinter
from derive.ir import BaseParameters, Decomposition, Derivation, ShortForms, Supplement, operation_count
from derive.model import PRISMATIC, REVOLUTE, Robot
from derive.simplification import trig_pairs

# Width of a displayed line, in "letters" (about one math-italic letter, 5 pt at 10 pt): the
# text block of the template is 48 em, about 92 letters; `width` counts every letter alike and
# runs low on wide ones (m, M), which the 20 letters to spare absorb (tests/test_document.py
# checks the PDF for anything outside the text block).
BUDGET = 72
EQUALS = 2.0  # " = " or the \quad of a continuation line
ROW_SLACK = 12.0  # a vector prints as a row only when that leaves this much of the line free


def _angle_symbols(name: str) -> tuple:
    return sp.Symbol(f"C{name}", real=True), sp.Symbol(f"S{name}", real=True)


def recombine(expr, robot: Robot):
    """Rewrite C_a C_b -> C_ab + S_a S_b and S_a C_b -> S_ab - C_a S_b (exact identities) for
    every pair of joint angles, keeping each rewrite only when it shortens the expression."""
    expr = sp.expand(expr)
    present = expr.free_symbols
    names = [s.name[1:] for _, c, s in trig_pairs(robot) if {c, s} & present]
    improved = len(names) > 1
    while improved:
        improved = False
        for a in names:
            for b in names:
                if a >= b or set(a) & set(b):
                    continue
                candidate = _combine(expr, a, b)
                if sp.count_ops(candidate) < sp.count_ops(expr):
                    expr, improved = candidate, True
                    names.append("".join(sorted(a + b)))
                    break
            if improved:
                break
    return expr


def _combine(expr, a: str, b: str):
    (ca, sa), (cb, sb) = _angle_symbols(a), _angle_symbols(b)
    cab, sab = _angle_symbols("".join(sorted(a + b)))
    out = sp.expand(expr.subs(ca * cb, cab + sa * sb))
    out = sp.expand(out.subs(sa * cb, sab - ca * sb))
    return sp.expand(out.subs(ca * sb, sab - sa * cb))


# ---------------------------------------------------------------------------- width of LaTeX

_COMMAND = re.compile(r"\\([A-Za-z]+|.)")
_ACCENTS = {"dot", "ddot", "hat", "bar", "tilde", "vec", "mathbf", "boldsymbol"}
_DELIMITED = {"left", "right", "bigl", "bigr", "Bigl", "Bigr"}
_WORDS = {"operatorname", "mathrm", "text", "texttt"}
_SPACES = {",": 0.3, ";": 0.5, ":": 0.4, "!": -0.3, "quad": 2.0, "qquad": 4.0}


def _group(s: str, i: int) -> tuple:
    # the argument at s[i]: a braced group's content, a command or one character; and the index after it
    while i < len(s) and s[i] == " ":
        i += 1
    if i >= len(s):
        return "", i
    if s[i] == "{":
        depth = 0
        for j in range(i, len(s)):
            depth += {"{": 1, "}": -1}.get(s[j], 0)
            if depth == 0:
                return s[i + 1:j], j + 1
        return s[i + 1:], len(s)
    if s[i] == "\\" and (m := _COMMAND.match(s, i)) is not None:  # a trailing backslash is itself
        return m.group(0), m.end()
    return s[i], i + 1


def _command_width(name: str, s: str, i: int) -> tuple:
    if name in _DELIMITED:
        _, i = _group(s, i)
        return 0.6, i
    if name == "frac":
        top, i = _group(s, i)
        bottom, i = _group(s, i)
        return max(width(top), width(bottom)) + 0.4, i
    if name in _WORDS:
        word, i = _group(s, i)
        return 0.9 * len(word), i
    if name == "sqrt":
        body, i = _group(s, i)
        return 1.0 + width(body), i
    if name in _ACCENTS or name == "\\":
        return 0.0, i
    if name in _SPACES:
        return _SPACES[name], i
    if name in ("sin", "cos", "tan"):
        return 2.7, i
    return 1.0, i


def width(s: str) -> float:
    """The printed width of LaTeX math `s` in letters, estimated (fractions take the wider of their
    parts, sub- and superscripts 70 %, binary operators their spacing), for breaking displays."""
    w, i = 0.0, 0
    while i < len(s):
        c = s[i]
        if c == "\\" and (m := _COMMAND.match(s, i)) is not None:
            extra, i = _command_width(m.group(1), s, m.end())
            w += extra
            continue
        if c in "_^":
            script, i = _group(s, i + 1)
            w += 0.7 * width(script)
            continue
        if c == "{":
            body, i = _group(s, i)
            w += width(body)
            continue
        w += 1.8 if c in "+-=<>" else 0.0 if c in " &}" else 0.6 if c in "()[],.;" else 1.0
        i += 1
    return w


# ---------------------------------------------------------------------------- printing

def _is_decimal(x) -> bool:
    # a rational with a finite decimal expansion and a denominator of 10 or more (0.672 = 84/125,
    # 0.275 = 11/40), not 1/2 or 1/4, which read better as fractions
    if not x.is_Rational or x.is_Integer or x.q < 10:
        return False
    q = int(x.q)
    for prime in (2, 5):
        while q % prime == 0:
            q //= prime
    return q == 1


def as_decimals(e):
    """e with every rational of a finite decimal expansion (the lengths and offsets of a robot
    description, 0.4318 m, read as 2159/5000) as the decimal number it was written as."""
    return e.replace(_is_decimal, lambda x: sp.Float(str(Decimal(int(x.p)) / Decimal(int(x.q))), 15))


class Latex:
    """Prints display forms: single expressions, sums broken into lines, and equations, vectors and
    matrices as rows {"lhs", "lines"} (one align* row each, continuation lines after the first)."""

    def __init__(self, robot: Robot, notation=None):
        self.robot = robot
        prismatic = {i for i, link in enumerate(robot.links, start=1) if link.joint == PRISMATIC}
        self.printer = DocumentLatexPrinter(prismatic, notation)

    def expr(self, e) -> str:
        """One expression, the description's decimal numbers written as decimals."""
        return self.printer.doprint(as_decimals(sp.sympify(e)))

    def lines(self, e, lead: float = 0.0) -> list:
        """The sum e split into lines that fit BUDGET after a left-hand side `lead` letters wide:
        the first line, then lines starting with + or -."""
        room = BUDGET - lead - EQUALS
        lines, current = [], ""
        for negative, text in self._pieces(sp.sympify(e), room):
            sign = "-" if negative else "+"
            piece = f" {sign} {text}" if current else ("-" if negative else "") + text
            if current and width(current + piece) > room:
                lines.append(current)
                current = f"{sign} {text}"
            else:
                current += piece
        lines.append(current)
        return lines

    def _terms(self, e) -> list:
        # (negative, term with the sign taken out) for each term of a sum, in print order; a term
        # that is a negated sum, -(a + b), gives its own terms with their signs flipped (a minus
        # printed before the sum's text would lose its brackets)
        terms = self.printer._as_ordered_terms(e) if e.is_Add else [e]
        out = []
        for t in terms:
            negative = t.could_extract_minus_sign()
            magnitude = -t if negative else t
            if magnitude.is_Add:
                out += [(n != negative, u) for n, u in self._terms(magnitude)]
            else:
                out.append((negative, magnitude))
        return out

    def _pieces(self, e, room: float) -> list:
        """(negative, text) per term of e. A term too wide for a line is opened up so that lines can
        break inside it: its other factors and \\bigl( before the first term of its widest sum, then
        that sum's terms, the last one closed by \\bigr)."""
        pieces = []
        for negative, term in self._terms(e):
            text = self.expr(term)
            sums = [f for f in sp.Mul.make_args(term) if f.is_Add]
            if width(text) <= room or not sums:
                pieces.append((negative, text))
                continue
            inner = max(sums, key=lambda f: width(self.expr(f)))
            rest = self.expr(sp.Mul(*[f for f in sp.Mul.make_args(term) if f is not inner]))
            head = "" if rest == "1" else rest + " "
            (first_negative, first), *others = [(n, self.expr(t)) for n, t in self._terms(inner)]
            opened = [(negative, head + r"\bigl(" + ("-" if first_negative else "") + first)] + others
            opened[-1] = (opened[-1][0], opened[-1][1] + r" \bigr)")
            pieces += opened
        return pieces

    def equation(self, lhs: str, e) -> dict:
        """lhs = e, broken into lines."""
        return {"lhs": lhs, "lines": self.lines(e, width(lhs))}

    def fits(self, lhs: str, rhs_width: float) -> bool:
        """Whether lhs = (something rhs_width letters wide) fits one displayed line."""
        return width(lhs) + EQUALS + rhs_width <= BUDGET

    def matrix_width(self, m) -> float:
        """The printed width of `matrix(m)`: the widest entry of each column, plus the space
        between columns and the brackets."""
        m = sp.Matrix(m)
        columns = [max(width(self.expr(m[i, j])) for i in range(m.rows)) for j in range(m.cols)]
        return sum(columns) + 2.0 * m.cols

    def matrix(self, m) -> str:
        """A matrix as a bmatrix (for matrices known to be small)."""
        rows = [" & ".join(self.expr(m[i, j]) for j in range(m.cols)) for i in range(m.rows)]
        return r"\begin{bmatrix} " + r" \\ ".join(rows) + r" \end{bmatrix}"

    def row_vector(self, v) -> str:
        """A column vector written as a transposed row."""
        return r"\begin{bmatrix} " + " & ".join(self.expr(e) for e in v) + r" \end{bmatrix}^{T}"

    def vector(self, lhs: str, v, axes: str = "xyz") -> list:
        """lhs = v: one row when it fits, else one row per component, (lhs)_x, (lhs)_y, ...; a
        vector of one entry is that entry."""
        entries = list(v)
        if len(entries) == 1:
            return [self.equation(lhs, entries[0])]
        # a row that spans most of the line reads worse than its components
        if self.fits(lhs, self.matrix_width(sp.Matrix([entries])) + ROW_SLACK):
            return [{"lhs": lhs, "lines": [self.row_vector(entries)]}]
        names = axes if len(entries) <= len(axes) else [str(k) for k in range(1, len(entries) + 1)]
        return [self.equation(f"({lhs})_{name}", e) for name, e in zip(names, entries)]

    def transform(self, lhs: str, m) -> list:
        """lhs = m for a 4x4 homogeneous transform: the matrix when it fits, else the columns
        n, o, a, p of Paul's notation entry by entry."""
        if self.fits(lhs, self.matrix_width(m)):
            return [{"lhs": lhs, "lines": [self.matrix(m)]}]
        head = {"lhs": lhs, "lines": [r"\begin{bmatrix} n & o & a & p \\ 0 & 0 & 0 & 1 \end{bmatrix}"]}
        return [head] + [self.equation(f"{column}_{axis}", m[i, j])
                         for j, column in enumerate("noap") for i, axis in enumerate("xyz")]


_TEXT_ESCAPES = {"\\": r"\textbackslash{}", "_": r"\_", "^": r"\textasciicircum{}", "&": r"\&", "%": r"\%",
                 "#": r"\#", "$": r"\$", "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}"}


def text(s: str) -> str:
    """Plain words for LaTeX text mode, TeX's special characters escaped."""
    return "".join(_TEXT_ESCAPES.get(ch, ch) for ch in s)


def collect_rates(expr, robot: Robot):
    """expr as a sum over monomials of the joint rates, accelerations and g, each coefficient
    factored: the way torques are written in the literature."""
    gravity = sorted(set().union(*(sp.sympify(c).free_symbols for c in robot.gravity)), key=lambda s: s.name)
    rates = [s for s in (*robot.qd, *robot.qdd, *gravity) if s in sp.sympify(expr).free_symbols]
    if not rates:
        return sp.factor(expr)
    poly = sp.Poly(sp.expand(expr), *rates)
    return sp.Add(*[_times(sp.factor(coeff), sp.Mul(*[r ** k for r, k in zip(rates, monom)]))
                    for monom, coeff in poly.terms()])


def _times(coeff, monomial):
    # -(a + b) g, not (-a - b) g: sympy distributes a bare -1 over a sum
    if coeff.could_extract_minus_sign():
        return -sp.Mul(-coeff, monomial)
    return coeff * monomial


# ---------------------------------------------------------------------------- sections

def dh_table(robot: Robot, tex: Latex) -> list:
    """Rows of the DH table: index, joint type, theta, d, a, alpha."""
    return [{"i": i, "joint": "R" if link.joint != PRISMATIC else "P",
             "cells": [tex.expr(getattr(link, f)) for f in ("theta", "d", "a", "alpha")]}
            for i, link in enumerate(robot.links, start=1)]


def joint_table(robot: Robot, tex: Latex, repairs: tuple = ()) -> dict:
    """For joints placed by joint origins (a URDF): per joint its index, type, name and link (TeX-
    escaped), origin xyz, rpy as written (or "composed" where fixed joints were merged into it) and
    axis; the base and tool frames and the tool's constant pose; what the reader did about
    non-physical inertial data (`repairs`, derive.ir.Repair records)."""
    rows = []
    for i, link in enumerate(robot.links, start=1):
        o = link.origin
        merged = ", ".join(o.merged)
        rows.append({"i": i, "joint": "R" if link.joint != PRISMATIC else "P", "name": text(o.name),
                     "link": text(o.frame) + (f" (with {text(merged)})" if merged else ""),
                     "xyz": [tex.expr(x) for x in o.xyz],
                     "rpy": [tex.expr(x) for x in o.rpy] if o.rpy else None,
                     "axis": [tex.expr(x) for x in o.axis]})
    return {"rows": rows, "base": text(robot.base_frame), "tool": text(robot.tool_frame),
            "repairs": [{"link": text(r.link), "into": "a moving link" if r.link == r.body else
                         rf"lumped into \texttt{{{text(r.body)}}}", "defect": text(r.defect), "action": text(r.action)}
                        for r in repairs],
            "tool_pose": tex.transform(r"T_{\mathrm{tool}}", sp.Matrix(robot.tool))
            if sp.Matrix(robot.tool) != sp.eye(4) else None}


def inertial_table(robot: Robot, tex: Latex) -> list:
    """Per moving link the inertial data the dynamics use, after lumping (a URDF's fixed links merged
    into the moving link that carries them): mass, centre of mass and inertia about it, in the
    link's frame, so that a reader can check the lumping."""
    return [{"i": i, "link": text(link.origin.frame), "m": tex.expr(link.m),
             "com": [tex.expr(c) for c in link.com], "inertia": [tex.expr(v) for v in link.inertia]}
            for i, link in enumerate(robot.links, start=1)]


def forward_kinematics(robot: Robot, tex: Latex, transforms: tuple, arm_matrix: sp.Matrix | None) -> dict:
    """The link transforms A_i^{i-1} and, where it was expanded, the arm matrix T = A_n^0, as rows
    (else "arm" is None: the product is left unexpanded)."""
    links = [tex.transform(f"A_{{{i}}}^{{{i - 1}}}", a) for i, a in enumerate(transforms, start=1)]
    if arm_matrix is None:
        return {"links": links, "arm": None}
    arm = arm_matrix.applyfunc(lambda e: recombine(e, robot))
    return {"links": links, "arm": tex.transform(f"T = A_{{{robot.n}}}^{{0}}", arm)}


_COUNTED = ("mul", "add", "div", "sin", "cos", "sqrt")


def generated_functions(robot: Robot, programs) -> list:
    """One row per generated function: its C name (TeX-escaped) and the operations per call after
    CSE (`derive.specs.operation_count`), the other calls (sign, atan2, ...) summed in "other"."""
    rows = []
    for program in programs:
        count = dict(operation_count(program))
        cells = [str(count.pop(k, 0)) for k in _COUNTED]
        rows.append({"name": text(f"{robot.name}_{program.spec.name}"), "cells": cells + [str(sum(count.values()))]})
    return rows


def general_split(robot: Robot, dynamics, tex: Latex) -> dict:
    """M, c, g and friction for general parameters, entry by entry (upper triangle of M)."""
    m = dynamics.mass_matrix
    entries = [tex.equation(f"M_{{{i + 1}{j + 1}}}", recombine(m[i, j], robot))
               for i in range(robot.n) for j in range(i, robot.n) if m[i, j] != 0]
    zeros = [f"M_{{{i + 1}{j + 1}}}" for i in range(robot.n) for j in range(i, robot.n) if m[i, j] == 0]
    # c and g collected by rates (and g) as in the literature, each coefficient factored
    c = [tex.equation(f"c_{{{i + 1}}}", collect_rates(recombine(e, robot), robot))
         for i, e in enumerate(dynamics.coriolis_forces)]
    g = [tex.equation(f"g_{{{i + 1}}}", collect_rates(recombine(e, robot), robot)) for i, e in enumerate(dynamics.gravity)]
    f = [tex.equation(rf"\tau_{{f,{i + 1}}}", e) for i, e in enumerate(dynamics.friction)]
    return {"mass": entries, "mass_zero": zeros, "forces": c + g + f}


def coriolis_and_energies(robot: Robot, dynamics, c: sp.Matrix, potential: sp.Expr, tex: Latex) -> dict:
    """The Coriolis matrix C (Christoffel symbols of M: c = C qd, dM/dt - 2C skew), its zero
    entries, the kinetic energy T = qd^T M qd / 2 in the entries of M and the potential energy V
    (zero at q = 0)."""
    n = robot.n
    entries = [tex.equation(f"C_{{{i + 1}{j + 1}}}", collect_rates(recombine(c[i, j], robot), robot))
               for i in range(n) for j in range(n) if c[i, j] != 0]
    zeros = [f"C_{{{i + 1}{j + 1}}}" for i in range(n) for j in range(n) if c[i, j] == 0]
    # T in the entries of M printed above (expanded, the SCARA's alone takes seconds to recombine)
    m, qd = dynamics.mass_matrix, robot.qd
    kinetic = sp.Add(*[(sp.Rational(1, 2) if i == j else 1) * sp.Symbol(f"M_{{{i + 1}{j + 1}}}") * qd[i] * qd[j]
                       for i in range(n) for j in range(i, n) if m[i, j] != 0])
    return {"coriolis": entries, "coriolis_zero": zeros,
            "energies": [tex.equation("T", kinetic),
                         tex.equation("V", collect_rates(recombine(potential, robot), robot))]}


def short_forms_section(robot: Robot, short: ShortForms | None, tex: Latex) -> dict | None:
    """The dynamics' entries that are short in closed form (derive.algorithms.closed_forms), each
    printed as the general split prints its entries; the zero ones and the long ones named."""
    if short is None:
        return None
    n = robot.n

    def entries(values, name, indices):
        shown, zero, long = [], [], []
        for value, index in zip(values, indices):
            if index is None:
                continue
            label = f"{name}_{{{index}}}"
            if value is None:
                long.append(label)
            elif value == 0:
                zero.append(label)
            else:
                shown.append(tex.equation(label, recombine(value, robot)))  # numbers as they are, not factored
        return {"shown": shown, "zero": zero, "long": long}

    pairs = [f"{i + 1}{j + 1}" if j >= i else None for i in range(n) for j in range(n)]
    return {"limit": short.limit,
            "gravity": entries(short.gravity, "g", [str(i + 1) for i in range(n)]),
            "mass": entries(short.mass, "M", pairs),
            "coriolis": entries(short.coriolis, "C", [f"{i + 1}{j + 1}" for i in range(n) for j in range(n)]),
            "potential": None if short.potential is None else
            [tex.equation("V", recombine(short.potential, robot))]}


def base_parameter_section(base: BaseParameters | None, tex: Latex) -> dict | None:
    """The minimal base parameters of the generated regressor (derive.algorithms.base_parameters):
    each grouped one as its combination of standard parameters, the ones kept alone, and the
    standard parameters no torque depends on; None where the regressor is not generated."""
    if base is None:
        return None
    symbols = {name: sp.Symbol(name) for name in base.names}
    grouped = [tex.equation(tex.expr(symbols[name]), beta) for name, beta in zip(base.names, base.beta)
               if name.endswith("R")]
    return {"nb": base.nb, "ns": len(base.standard), "grouped": grouped, "exact": base.exact,
            "alone": [tex.expr(symbols[name]) for name in base.names if not name.endswith("R")],
            "unidentifiable": [tex.expr(sp.Symbol(name)) for name in base.unidentifiable]}


def inverse_kinematics(ik, tex: Latex) -> dict:
    """The inverse kinematics steps and the reachable annulus."""
    steps = [tex.equation(tex.expr(s), e) for s, e in ik.steps]
    return {"steps": steps, "reach": [tex.expr(b) for b in ik.reach], "N": tex.expr(ik.N), "M": tex.expr(ik.M)}


_IK_NAME = re.compile(r"^ik_(?:(c|s)?th(\d+)|d(\d+)|(A|B|C|X|Y|phi|rad|scale|root|sign)_(\d+)|T(\d)(\d)|Rd(\d)(\d)|q(\d+)"
                      r"|(.*?)_?([xyz]))$")


def _ik_symbol(name: str) -> str | None:
    """LaTeX for a step of a closed form with every branch (derive.algorithms.subproblems names
    them ik_...): th1 -> theta_1 (c, s: its cosine and sine), d3 -> d_3 (a slide), A_1 -> A_1, rad_1 -> Delta_1,
    root_1 -> sqrt(Delta_1), sign_1 -> sigma_1, T01 -> T_{01}, Rd01 -> R_{d,01}, e1_x -> (e_1)_x."""
    m = _IK_NAME.match(name)
    if not m:
        return None
    trig, angle, slide, kind, index, ti, tj, ri, rj, q, vector, axis = m.groups()
    if slide:
        return _indexed_tex("d", slide)
    if angle:
        theta = _indexed_tex(r"\theta", angle)
        return {None: theta, "c": rf"\cos{theta}", "s": rf"\sin{theta}"}[trig]
    if kind:
        return {"rad": rf"\Delta_{{{index}}}", "root": rf"\sqrt{{\Delta_{{{index}}}}}", "sign": rf"\sigma_{{{index}}}",
                "scale": rf"\Sigma_{{{index}}}", "phi": rf"\varphi_{{{index}}}"}.get(kind, rf"{kind}_{{{index}}}")
    if ti:
        return f"T_{{{ti}{tj}}}"
    if ri:
        return f"R_{{d,{ri}{rj}}}"
    if q:
        return f"q_{{{q}}}"
    base = vector.rstrip("_")
    head = base[0] if base else "v"
    sub = base[1:]
    return f"({head}_{{{sub}}})_{axis}" if sub else f"{head}_{axis}"


def _indexed_tex(base: str, index: str) -> str:
    return f"{base}_{{{index}}}"


def all_solutions(derivation: Derivation, tex: Latex) -> dict | None:
    """The inverse kinematics with every branch (a Decomposition): the family, the axes' facts,
    each joint's subproblem, and the steps in order, branch by branch."""
    ik = derivation.closed_ik
    if not isinstance(ik, Decomposition):
        return None
    program = ik.program
    symbols = [*(s for s, _ in program.steps), *program.pose,
               *(s for b in program.branches for s in (b.root, b.sign, *(t for t, _ in b.steps)))]
    notation = {s.name: _ik_symbol(s.name) for s in symbols if _ik_symbol(s.name)}
    printer = Latex(derivation.robot, {**tex.printer.notation, **notation})
    branches = [{"sign": printer.expr(b.sign), "radicand": printer.expr(b.radicand), "scale": printer.expr(b.scale),
                 "steps": [printer.equation(printer.expr(s), e) for s, e in b.steps]} for b in program.branches]
    return {"family": text(ik.family.replace("_", " ")), "facts": [text(f) for f in ik.facts],
            "solved": [{"variable": _indexed_tex(r"\theta" if derivation.robot.links[j - 1].joint == REVOLUTE else "d", str(j)),
                        "how": text(how), "what": what} for j, how, what in ik.solved],
            "prelude": [printer.equation(printer.expr(s), e) for s, e in program.steps],
            "branches": branches, "solutions": program.solutions}


def joint_variables(robot: Robot, tex: Latex) -> str:
    """The joint vector in the document's notation, e.g. (\\theta_1, \\theta_2, d_3, \\theta_4)^T."""
    return r"\left(" + ", ".join(tex.expr(q) for q in robot.q) + r"\right)^{T}"


# The textbook sources every document cites (the template's introduction): key and entry.
REFERENCES = (
    ("denavit1955", r"J.~Denavit and R.\,S.~Hartenberg, A kinematic notation for lower-pair mechanisms based on "
                    r"matrices, \emph{ASME Journal of Applied Mechanics} 22 (1955) 215--221."),
    ("paul1981", r"R.\,P.~Paul, \emph{Robot Manipulators: Mathematics, Programming, and Control} "
                 r"(MIT Press, Cambridge, MA, 1981)."),
    ("luh1980", r"J.\,Y.\,S.~Luh, M.\,W.~Walker and R.\,P.\,C.~Paul, On-line computational scheme for mechanical "
                r"manipulators, \emph{ASME Journal of Dynamic Systems, Measurement, and Control} 102 (1980) 69--76."),
    ("featherstone2008", r"R.~Featherstone, \emph{Rigid Body Dynamics Algorithms} (Springer, New York, 2008)."),
    ("khalil2002", r"W.~Khalil and E.~Dombre, \emph{Modeling, Identification and Control of Robots} "
                   r"(Hermes Penton Science, London, 2002)."),
    ("carpentier2019", r"J.~Carpentier, G.~Saurel, G.~Buondonno, J.~Mirabel, F.~Lamiraux, O.~Stasse and N.~Mansard, "
                       r"The Pinocchio C++ library: a fast and flexible implementation of rigid body dynamics "
                       r"algorithms and their analytical derivatives, in: \emph{IEEE/SICE International Symposium "
                       r"on System Integration} (2019) 614--619."),
)


def title_page(robot: Robot, title: str, supplement: Supplement, source: str = "") -> dict:
    """The title page: the description's title, the source's lines (or the description file) and date."""
    lines = supplement.title_lines or (r"derived symbolically from the robot description "
                                       rf"\texttt{{{text(source or robot.name + '.toml')}}}",)
    return {"title": text(title), "lines": list(lines), "date": supplement.date}
