"""The paper's sections of the SCARA's LaTeX document, as a `derive.document.Supplement`: its
notation (x, y, Lambda, Omega, m_eff), the title page with its reference, and one extra part placed
by templates/latex/padhy1992.tex.j2 (its model, the recursion in its notation, its torques,
Fig. 2, the errata of every printed result and the verdict on each of its claims).

Prose about the paper is written here in LaTeX: the errata and claims of derive.padhy1992.errata carry
plain-text notes, which a document for people must not show as program text.
"""
from __future__ import annotations

import re
from functools import cache

import sympy as sp

from derive.backends.latex.document import Latex, collect_rates, recombine, text
from derive.ir import Supplement
from derive.model import Robot
from derive.padhy1992 import CITATION, JOURNAL, PAGES, TITLE, VOLUME, YEAR, figures, paper
from derive.padhy1992.errata import MATCHES, MISPRINT, OMITTED, STATIC_NOTE, STATIC_ONLY, in_paper_groups
from derive.padhy1992.scara import d2, l3, paper_assumptions
from derive.simplification import normal_form

TEMPLATE = "latex/padhy1992.tex.j2"

# The paper's groupings as the printer writes them (x and y print as themselves).
NOTATION = {"x": "x", "y": "y", "Lambda": r"\Lambda", "Omega": r"\Omega", "m_eff": r"m_{\mathrm{eff}}"}

STATUS = {MATCHES: "matches", MISPRINT: "misprint", STATIC_ONLY: r"holds only for $\ddot d_3 = 0$",
          OMITTED: "not printed"}

# derive.padhy1992.errata's note of each printed result, in LaTeX (tests/test_document.py checks that every
# note there has its counterpart here).
NOTES = {
    "p_2^*": r"$l_1$ printed for $l_2$: the origin of frame 2 lies $l_2$ from the origin of frame 1",
    "R_0^4 vdot_4": r"second component: $(\dot\theta_1 + \dot\theta_1)^2$ printed for "
                    r"$(\dot\theta_1 + \dot\theta_2)^2$ and $-(\ddot\theta_1 - \ddot\theta_2)\,C_4$ for "
                    r"$+(\ddot\theta_1 + \ddot\theta_2)\,C_4$ ($R_0^4 a_4$ prints it right)",
    "R_0^3 n_3": r"$m_2$ printed for $m_3$ in the factor $d_3 (m_3 + m_4) - m_3 l_3/2$, and "
                 r"$\ddot\theta_2$ for $\ddot\theta_1$ in the second component",
    "R_0^1 n_1": r"gravity term of the second component: $-l_2 g\,(x + y C_2 + m_1/2)$ printed for "
                 r"$-g\,(l_1 (x + m_1/2) + l_2 y C_2)$",
    "Gamma_1": r"$\ddot\theta_2$ printed for $\dot\theta_2$ in the velocity term "
               r"$-l_1 l_2 S_2\, y\, \dot\theta_2 (2\dot\theta_1 + \dot\theta_2)$ ($R_0^1 n_1$ prints it right)",
    "tan theta2": r"the square root must cover $1 - C_2^2$ only: "
                  r"$\theta_2 = \operatorname{atan2}(\epsilon\sqrt{1 - C_2^2}, C_2)$; a one-argument arctangent "
                  r"also loses the quadrant ($\theta_2$ beyond $\pm 90^\circ$)",
    "tan theta1": r"correct as a tangent, but needs $\operatorname{atan2}(N p_y - M p_x, N p_x + M p_y)$ "
                  r"for the quadrant",
    "theta4": r"the paper never solves for $\theta_4$ (tool yaw $\phi = \theta_1 + \theta_2 + \theta_4$)",
}
STATIC = r"the paper's recursion drops the prismatic joint's acceleration: $z$-components carry $g - \ddot d_3$"

# Each claim of derive.padhy1992.errata.claims (by its text) in LaTeX.
CLAIMS = {
    "the torques are independent of the angular positions":
        r"the torques are independent of the angular positions",
    "there is no coupling between the second and third link":
        r"there is no coupling between the second and third link",
    "the mass of link 4 can be added to that of link 3":
        r"the mass of link 4 can be added to that of link 3",
    "no torque drives link 3, a force F3 = (m3 + m4) g does":
        r"no torque drives link 3, a force $F_3 = (m_3 + m_4)\,g$ does",
}

_LABEL_WORDS = ((r"omegadot", r"\\dot\\omega"), (r"(?<!\\)omega", r"\\omega"), (r"vdot", r"\\dot v"),
                (r"Gamma", r"\\Gamma"), (r"theta(\d)", r"\\theta_\1"), (r"\btan\b", r"\\tan"),
                (r"^C(\d)$", r"C_\1"), (r"^d(\d)$", r"d_\1"))


def label(name: str) -> str:
    """An errata label in LaTeX math: 'R_0^4 vdot_4' -> $R_0^4 \\dot v_4$, 'tan theta2' -> $\\tan \\theta_2$."""
    for pattern, replacement in _LABEL_WORDS:
        name = re.sub(pattern, replacement, name)
    return "$" + name + "$"


# ---------------------------------------------------------------------------- display forms

def with_omega(expr):
    """expr with the paper's Omega = (d2 + d3) m_eff - m3 l3 / 2 wherever d3 enters only through
    it (the moments of links 1 and 2); unchanged where it does not (link 3 has no d2)."""
    d3, m_eff = paper.d3, paper.m_eff
    if not sp.sympify(expr).has(d3):
        return expr
    d3_in_omega = (paper.Omega - d2 * m_eff + paper.m3 * l3 / 2) / m_eff
    candidate = sp.expand(sp.sympify(expr).xreplace({d3: d3_in_omega}))
    divides = any(p.base == m_eff and p.exp.is_negative for p in candidate.atoms(sp.Pow))
    if divides or candidate.has(d2) and not expr.has(d2):
        return expr
    return candidate if sp.count_ops(candidate) <= sp.count_ops(expr) else expr


@cache
def display(expr, robot: Robot):
    """The display form of a result under the paper's assumptions: angles recombined, masses in
    the paper's groupings (x, y, Lambda, m_eff, Omega), terms collected by rate (and g), each
    coefficient factored."""
    return collect_rates(with_omega(in_paper_groups(recombine(expr, robot), robot)), robot)


def _display_any(expr, robot):
    # derived values of the inverse kinematics carry sqrt and atan2: leave those as they are
    return display(expr, robot) if expr.is_polynomial() else expr


# ---------------------------------------------------------------------------- sections

def groups(tex: Latex) -> list:
    """The paper's groupings x, y, Lambda, Omega, m_eff as equations."""
    return [tex.equation(tex.expr(k), v) for k, v in paper.GROUPS.items()]


RECURSION = (("omega", r"\omega"), ("omegad", r"\dot\omega"), ("vdot", r"\dot v"), ("a", "a"), ("f", "f"),
             ("n", "n"))


def recursion(robot: Robot, derived: dict, tex: Latex) -> list:
    """Per link, the rows of its forward and backward recursion vectors under the paper's assumptions."""
    out = []
    for i in range(1, robot.n + 1):
        rows = []
        for key, symbol in RECURSION:
            v = derived[f"{key}{i}"].applyfunc(lambda e: display(e, robot))
            rows += tex.vector(f"R_0^{{{i}}} {symbol}_{{{i}}}", v)
        out.append({"i": i, "rows": rows})
    return out


def torques(robot: Robot, dynamics, forms: dict, tex: Latex) -> dict:
    """Gamma_1, Gamma_2, F_3, Gamma_4 in the paper's groupings, and tau_3 of the derivation."""
    rows = [tex.equation(name, with_omega(forms[key])) for name, key in
            ((r"\Gamma_1", "Gamma1"), (r"\Gamma_2", "Gamma2"), ("F_3", "F3"), (r"\Gamma_4", "Gamma4"))]
    tau3 = normal_form(dynamics.tau[2].xreplace(paper_assumptions()), robot)
    return {"rows": rows, "tau3": tex.expr(sp.factor(tau3))}


def figure() -> dict:
    """Fig. 2 as the figure module draws it: the file (searched from generated/latex/, where the
    generated .tex lies, and from build/, where make pdf runs pdflatex) and the example's data."""
    (l1, l2), masses = figures.FIG2_LENGTHS, figures.MASS_READINGS[figures.FIG2_READING]
    values = ", ".join(rf"$m_{i} = {m:g}$\,kg" for i, m in enumerate(masses, start=1))
    caption = (rf"The paper's Fig.~2, \emph{{Torque variations with time}}, recomputed with the generated "
               rf"Python module: $l_1 = {l1:g}$\,m, $l_2 = {l2:g}$\,m, {values}; links 1 and 2 start at rest at "
               rf"0\,rad and accelerate at ${figures.FIG2_ACCELERATION:g}$\,rad/s$^2$.")
    return {"file": "fig2_torques.png", "paths": ["../figures/", "../generated/figures/"], "caption": caption}


def note(entry) -> str:
    """The LaTeX note of an erratum: its own note, and the paper's dropped d3-acceleration where it shows."""
    own = entry.note.replace(STATIC_NOTE, "").strip("; ")
    if own and entry.label not in NOTES:
        raise KeyError(f"no LaTeX note for the erratum {entry.label!r}: add it to derive.padhy1992.document.NOTES")
    parts = [NOTES[entry.label]] if own else []
    parts += [STATIC] if STATIC_NOTE in entry.note else []
    return sentence("; ".join(parts))


def sentence(s: str) -> str:
    """s as the start of a sentence: its first letter a capital (math such as $l_1$ stays as it is)."""
    return s[:1].upper() + s[1:] if s[:1].isalpha() else s


def errata_rows(entries, robot: Robot, tex: Latex) -> dict:
    """The errata table and, for each entry that differs, its note and printed and derived forms."""
    table, details = [], []
    for e in entries:
        table.append({"label": label(e.label), "section": e.section, "status": STATUS[e.status]})
        if e.status == MATCHES:
            continue
        printed = tex.vector(label(e.label)[1:-1], e.printed) if e.printed is not None else []
        derived = tex.vector(label(e.label)[1:-1], e.derived.applyfunc(lambda x: _display_any(x, robot)))
        details.append({"label": label(e.label), "status": STATUS[e.status], "note": note(e),
                        "printed": printed, "derived": derived})
    return {"table": table, "details": details}


def _depends(expr, *symbols) -> bool:
    return bool(sp.sympify(expr).free_symbols & set(symbols))


def claims(verdicts, forms: dict) -> list:
    """The paper's claims with the verdict of the derivation and its evidence, in LaTeX."""
    gamma = (forms["Gamma1"], forms["Gamma2"])
    on_theta1 = any(_depends(g, paper.q1, paper.C1, paper.S1) for g in gamma)
    on_theta2 = any(_depends(g, paper.q2, paper.C2, paper.S2) for g in gamma)
    general_m4 = verdicts[2]["evidence"].rstrip(". ").endswith("True")
    evidence = (
        rf"$\Gamma_1$ and $\Gamma_2$ (under the paper's assumptions) depend on $\theta_2$ "
        rf"{'through $C_2$ and $S_2$' if on_theta2 else 'not at all'} and on $\theta_1$ "
        rf"{'too' if on_theta1 else 'not at all, by symmetry about the base axis'}",
        r"$M_{i3} = 0$ for $i \ne 3$, and $\Gamma_1$, $\Gamma_2$ contain neither $d_3$ nor its rates "
        r"(general parameters)",
        r"with $m_3 = m_{\mathrm{eff}} - m_4$ the torques under the paper's assumptions do not contain $m_4$; "
        + (r"with general parameters they still do" if general_m4 else r"nor do they with general parameters"),
        r"$\tau_3 = (m_3 + m_4)(\ddot d_3 - g) + I_{a3}\,\ddot d_3$ plus friction, so $F_3 = -\tau_3$ only "
        r"at $\ddot d_3 = 0$ (the paper drops the prismatic acceleration)",
    )
    return [{"claim": CLAIMS[v["claim"]], "verdict": "holds" if v["holds"] else "does not hold", "evidence": sentence(ev)}
            for v, ev in zip(verdicts, evidence, strict=True)]


def part(robot: Robot, dynamics, derived, entries, verdicts, forms, tex: Latex) -> dict:
    """The model of templates/latex/padhy1992.tex.j2."""
    return {
        "template": TEMPLATE,
        "groups": groups(tex),
        "recursion": recursion(robot, derived, tex),
        "torques": torques(robot, dynamics, forms, tex),
        "figure": figure(),
        "errata": errata_rows(entries, robot, tex),
        "claims": claims(verdicts, forms),
    }


def supplement(robot: Robot, dynamics, derived, entries, verdicts, forms) -> Supplement:
    """The paper's supplement of the SCARA's document (`derive.document.latex_model`), from the
    pipeline's paper results: derived quantities, errata entries, claim verdicts, closed forms."""
    return Supplement(
        notation=NOTATION,
        title_lines=(r"a symbolic re-derivation, with errata, of", rf"S.\,K.~Padhy, \emph{{{text(TITLE)}}},",
                     rf"{JOURNAL} {VOLUME} ({YEAR}) {PAGES}"),
        date=YEAR,
        parts=lambda tex: [part(robot, dynamics, derived, entries, verdicts, forms, tex)],
        references=(("padhy1992", CITATION),
                    ("fu1987", r"K.\,S.~Fu, R.\,C.~Gonzalez and C.\,S.\,G.~Lee, \emph{Robotics: Control, Sensing, "
                               r"Vision, and Intelligence} (McGraw-Hill, New York, 1987)."),),
    )
