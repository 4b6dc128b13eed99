"""The LaTeX document's render model: the derivation in the paper's notation, every formula
printed here by `PaperLatexPrinter` and placed by templates/latex/robot.tex.j2.

Display forms are rewritten for people, never for code: products C_a C_b - S_a S_b become C_ab
(the paper's C_12, C_124, ...) whenever that shortens the expression, and long sums are broken
into lines.
"""
from __future__ import annotations

import re
from functools import lru_cache

import sympy as sp

from derive import paper
from derive.errata import MATCHES, in_paper_groups
from derive.kinematics import arm_matrix, link_transforms
from derive.model import PRISMATIC, Robot
from derive.printers import PaperLatexPrinter
from derive.render import joints_doc
from derive.robots.scara import paper_assumptions
from derive.simplification import normal_form, trig_pairs

LINE = 170  # characters of LaTeX source per displayed line, a proxy for its printed width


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


class Latex:
    """Prints display forms: single expressions, broken sums, vectors and matrices."""

    def __init__(self, robot: Robot):
        self.robot = robot
        prismatic = {i for i, link in enumerate(robot.links, start=1) if link.joint == PRISMATIC}
        self.printer = PaperLatexPrinter(prismatic)

    def expr(self, e) -> str:
        """One expression."""
        return self.printer.doprint(e)

    def lines(self, e) -> list:
        """A sum split into lines of about LINE characters: the first line, then '+ ...' lines."""
        e = sp.sympify(e)
        if not e.is_Add:
            return [self.expr(e)]
        terms = self.printer._as_ordered_terms(e)
        lines, current = [], ""
        for term in terms:
            negative = term.could_extract_minus_sign()
            text = self.expr(-term if negative else term)
            piece = (" - " if negative else " + ") + text
            if not current:
                piece = ("-" if negative else "") + text
            if current and len(current) + len(piece) > LINE:
                lines.append(current)
                piece = piece.lstrip()
                current = piece
            else:
                current += piece
        lines.append(current)
        return lines

    def matrix(self, m) -> str:
        """A small matrix as a bmatrix."""
        rows = [" & ".join(self.expr(m[i, j]) for j in range(m.cols)) for i in range(m.rows)]
        return r"\begin{bmatrix} " + r" \\ ".join(rows) + r" \end{bmatrix}"

    def vector(self, v) -> dict:
        """A column vector: `inline` LaTeX when short, else `components` (each a list of lines)."""
        entries = list(v)
        inline = r"\begin{bmatrix} " + " & ".join(self.expr(e) for e in entries) + r" \end{bmatrix}^{T}"
        if len(inline) <= 2 * LINE:
            return {"inline": inline, "components": []}
        return {"inline": "", "components": [self.lines(e) for e in entries]}


_TEXT_ESCAPES = {"\\": r"\textbackslash{}", "_": r"\_", "^": r"\textasciicircum{}", "&": r"\&", "%": r"\%",
                 "#": r"\#", "$": r"\$", "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}"}


def text(s: str) -> str:
    """Plain words for LaTeX text mode, TeX's special characters escaped."""
    return "".join(_TEXT_ESCAPES.get(ch, ch) for ch in s)


@lru_cache(maxsize=None)
def _display(expr, robot):
    """The display form of a result under the paper's assumptions: angles recombined, masses in
    the paper's groupings, terms collected by rate (and g) with each coefficient factored."""
    return collect_rates(in_paper_groups(recombine(expr, robot), robot), robot)


def collect_rates(expr, robot: Robot):
    """expr as a sum over monomials of the joint rates, accelerations and g, each coefficient
    factored: the way the paper writes its torques."""
    gravity = sorted(set().union(*(sp.sympify(c).free_symbols for c in robot.gravity)), key=lambda s: s.name)
    rates = [s for s in (*robot.qd, *robot.qdd, *gravity) if s in sp.sympify(expr).free_symbols]
    if not rates:
        return sp.factor(expr)
    poly = sp.Poly(sp.expand(expr), *rates)
    return sp.Add(*[sp.factor(coeff) * sp.Mul(*[r ** k for r, k in zip(rates, monom)]) for monom, coeff in poly.terms()])


def dh_table(robot: Robot, tex: Latex) -> list:
    """Rows of the DH table: index, joint type, theta, d, a, alpha."""
    return [{"i": i, "joint": "R" if link.joint != PRISMATIC else "P",
             "cells": [tex.expr(getattr(link, f)) for f in ("theta", "d", "a", "alpha")]}
            for i, link in enumerate(robot.links, start=1)]


def recursion(robot: Robot, derived: dict, tex: Latex) -> list:
    """Per link, the forward and backward recursion vectors under the paper's assumptions."""
    names = (("omega", r"\omega"), ("omegad", r"\dot{\omega}"), ("vdot", r"\dot{v}"), ("a", "a"),
             ("f", "f"), ("n", "n"))
    out = []
    for i in range(1, robot.n + 1):
        vectors = []
        for key, symbol in names:
            v = derived[f"{key}{i}"].applyfunc(lambda e: _display(e, robot))
            vectors.append({"lhs": f"R_0^{{{i}}} {symbol}_{{{i}}}", **tex.vector(v)})
        out.append({"i": i, "vectors": vectors})
    return out


def _equation(lhs: str, expr, tex: Latex) -> dict:
    return {"lhs": lhs, "lines": tex.lines(expr)}


def general_split(robot: Robot, dynamics, tex: Latex) -> dict:
    """M, c, g and friction for general parameters, entry by entry (upper triangle of M)."""
    m = dynamics.mass_matrix
    entries = [_equation(f"M_{{{i + 1}{j + 1}}}", recombine(m[i, j], robot), tex)
               for i in range(robot.n) for j in range(i, robot.n) if m[i, j] != 0]
    zeros = [f"M_{{{i + 1}{j + 1}}}" for i in range(robot.n) for j in range(i, robot.n) if m[i, j] == 0]
    c = [_equation(f"c_{{{i + 1}}}", recombine(e, robot), tex) for i, e in enumerate(dynamics.coriolis)]
    g = [_equation(f"g_{{{i + 1}}}", e, tex) for i, e in enumerate(dynamics.gravity)]
    f = [_equation(rf"\tau_{{f,{i + 1}}}", e, tex) for i, e in enumerate(dynamics.friction)]
    return {"mass": entries, "mass_zero": zeros, "coriolis": c, "gravity": g, "friction": f}


def inverse_kinematics(ik, tex: Latex) -> dict:
    """The inverse kinematics steps and the reachable annulus."""
    steps = [{"lhs": tex.expr(s), "rhs": tex.expr(e)} for s, e in ik.steps]
    return {"steps": steps, "reach": [tex.expr(b) for b in ik.reach], "N": tex.expr(ik.N), "M": tex.expr(ik.M)}


def errata_rows(entries, robot: Robot, tex: Latex) -> dict:
    """The errata table and, for each entry that differs, the printed and derived forms."""
    table, details = [], []
    for e in entries:
        table.append({"label": _label(e.label), "section": e.section, "status": e.status})
        if e.status == MATCHES:
            continue
        printed = tex.vector(e.printed) if e.printed is not None else None
        derived = tex.vector(e.derived.applyfunc(lambda x: _display_any(x, robot)))
        details.append({"label": _label(e.label), "status": e.status, "note": text(e.note),
                        "printed": printed, "derived": derived})
    return {"table": table, "details": details}


def _display_any(expr, robot):
    # derived values of the inverse kinematics carry sqrt and atan2: leave those as they are
    return _display(expr, robot) if expr.is_polynomial() else expr


_LABEL_WORDS = ((r"omegadot", r"\\dot{\\omega}"), (r"(?<!\\)omega", r"\\omega"), (r"vdot", r"\\dot{v}"),
                (r"Gamma", r"\\Gamma"), (r"theta(\d)", r"\\theta_\1"), (r"\btan\b", r"\\tan"),
                (r"^C(\d)$", r"C_\1"), (r"^d(\d)$", r"d_\1"))


def _label(label: str) -> str:
    """The errata label in LaTeX math: 'R_0^4 vdot_4' -> $R_0^4 \\dot{v}_4$, 'tan theta2' -> $\\tan \\theta_2$."""
    for pattern, replacement in _LABEL_WORDS:
        label = re.sub(pattern, replacement, label)
    return "$" + label + "$"


def latex_model(robot: Robot, title: str, dynamics=None, ik=None, paper_results=None) -> dict:
    """Render model of generated/latex/<robot>.tex: kinematics always; the inverse kinematics when
    derived; M, c, g when the closed forms were derived (`dynamics`); the paper's recursion,
    torques, errata and claims when `paper_results` = (derived, entries, verdicts, forms)."""
    tex = Latex(robot)
    transforms = [{"i": i, "matrix": tex.matrix(a)} for i, a in enumerate(link_transforms(robot), start=1)]
    arm = arm_matrix(robot).applyfunc(lambda e: recombine(e, robot))
    model = {
        "robot": robot.name,
        "title": text(title),
        "n": robot.n,
        "joints": text(joints_doc(robot)),
        "gravity": tex.matrix(sp.Matrix(robot.gravity).T),
        "dh": dh_table(robot, tex),
        "transforms": transforms,
        "arm": tex.matrix(arm),
        "ik": inverse_kinematics(ik, tex) if ik else None,
        "general": general_split(robot, dynamics, tex) if dynamics else None,
        "paper": _paper_sections(robot, dynamics, tex, *paper_results) if paper_results else None,
    }
    return model


def _paper_sections(robot, dynamics, tex, derived, entries, verdicts, forms) -> dict:
    torques = [_equation(name, forms[key], tex) for name, key in
               ((r"\Gamma_1", "Gamma1"), (r"\Gamma_2", "Gamma2"), ("F_3", "F3"), (r"\Gamma_4", "Gamma4"))]
    tau_paper = [normal_form(e.xreplace(paper_assumptions()), robot) for e in dynamics.tau]
    return {
        "recursion": recursion(robot, derived, tex),
        "torques": torques,
        "tau3": tex.lines(tau_paper[2]),
        "groups": [{"lhs": tex.expr(k), "rhs": tex.expr(v)} for k, v in paper.GROUPS.items()],
        "errata": errata_rows(entries, robot, tex),
        "claims": [{"claim": text(c["claim"]), "holds": c["holds"], "evidence": text(c["evidence"])} for c in verdicts],
    }
