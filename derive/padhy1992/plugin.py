"""The paper as a plug-in of the pipeline (registered in derive.plugins as "padhy1992"): its results
for the SCARA, its sections of the document, its own outputs (errata JSON, example program, Fig. 2)
and the lines the command line prints about it."""
from __future__ import annotations

import json
from dataclasses import dataclass

import sympy as sp

from derive.backends import render
from derive.model import Robot
from derive.padhy1992 import document, figures
from derive.padhy1992.errata import claims, closed_forms, derived_quantities, errata

REFERENCE = "S. K. Padhy, On the dynamics of SCARA robot, Robotics and Autonomous Systems 10 (1992) 71-78"


@dataclass(frozen=True)
class Results:
    """What the paper's checks give: the derived quantities under its assumptions, the errata of
    every printed result, the verdicts on its claims and its closed forms in x, y, Lambda."""

    derived: dict
    entries: list
    verdicts: list
    forms: dict


def derive(robot: Robot, dynamics, ik, stages) -> Results:
    """The paper's own results: its assumptions, the errata of every printed equation, its claims."""
    derived = stages.run("paper's assumptions", derived_quantities, robot, dynamics)
    entries = stages.run("errata", errata, robot, derived, ik)
    verdicts = stages.run("claims", claims, robot, dynamics)
    forms = stages.run("closed forms (x, y, L)", closed_forms, robot, derived)
    return Results(derived, entries, verdicts, forms)


def supplement(robot: Robot, dynamics, results: Results):
    """The paper's sections of the robot's document (derive.document.Supplement)."""
    return document.supplement(robot, dynamics, results.derived, results.entries, results.verdicts, results.forms)


def files(robot: Robot, results: Results, rendered: dict, models: dict, stages) -> dict:
    """The paper's own outputs: the errata as JSON, the example program of its section 3.2 (from the
    C backend's render model, in `models` by backend name), and Fig. 2 drawn from the freshly
    generated module in `rendered` (so a stale figure shows in --check too)."""
    return {
        f"errata/{robot.name}.json": errata_document(results),
        "c/example.c": render.render("c/example.c.j2", models["C"]),
        "figures/fig2_torques.png": stages.run("figure 2", figures.fig2_png, rendered[f"python/{robot.name}.py"]),
    }


def summary(results: Results) -> list:
    """The printed results that differ from the derivation, for the command line."""
    wrong = [e for e in results.entries if e.status != "matches"]
    return [f"{len(results.entries)} printed results of the paper checked, {len(wrong)} differ from the derivation:",
            *(f"  {e.label:<18} {e.status}" for e in wrong)]


def _text(matrix):
    if matrix is None:
        return None
    rows = [[sp.sstr(e) for e in matrix.row(i)] for i in range(matrix.rows)]
    return [r[0] for r in rows] if matrix.cols == 1 else rows


def errata_document(results: Results) -> str:
    """The errata as JSON text: every printed result with status, printed, derived and difference."""
    data = {
        "generated": f"by scara-derive (python -m derive); do not edit: run `{render.REGENERATE}`",
        "paper": REFERENCE,
        "convention": "printed and derived under the paper's assumptions (paper_params); vectors R_0^i v in frame i",
        "entries": [
            {"label": e.label, "section": e.section, "status": e.status, "note": e.note,
             "printed": _text(e.printed), "derived": _text(e.derived), "difference": _text(e.difference)}
            for e in results.entries
        ],
        "claims": results.verdicts,
        "closed_forms": {k: sp.sstr(v) for k, v in results.forms.items()},
    }
    return json.dumps(data, indent=1) + "\n"
