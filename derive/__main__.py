"""`python -m derive`: derive the SCARA of Padhy (1992) and write the errata of the paper.

Prints one line per stage with its time, then a summary of the errata; writes the machine-readable
errata list to generated/errata/scara.json (same input, same bytes).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import sympy as sp

from derive.dynamics import derive_dynamics
from derive.errata import MATCHES, claims, closed_forms, derived_quantities, errata
from derive.inverse_kinematics import scara_inverse_kinematics
from derive.kinematics import arm_matrix
from derive.robots.scara import scara

ROOT = Path(__file__).resolve().parent.parent


class Stages:
    """Runs named stages, printing each one's wall time as it finishes."""

    def __init__(self):
        self.start = time.perf_counter()
        self.times = {}

    def run(self, name, fn, *args):
        t0 = time.perf_counter()
        result = fn(*args)
        self.times[name] = time.perf_counter() - t0
        print(f"  {name:<22} {self.times[name]:6.2f} s", flush=True)
        return result

    def total(self) -> float:
        return time.perf_counter() - self.start


def _text(matrix):
    if matrix is None:
        return None
    rows = [[sp.sstr(e) for e in matrix.row(i)] for i in range(matrix.rows)]
    return [r[0] for r in rows] if matrix.cols == 1 else rows


def errata_document(entries, verdicts, forms) -> dict:
    """The errata as plain JSON-ready data."""
    return {
        "paper": "S. K. Padhy, On the dynamics of SCARA robot, Robotics and Autonomous Systems 10 (1992) 71-78",
        "convention": "printed and derived under the paper's assumptions (paper_params); vectors R_0^i v in frame i",
        "entries": [
            {"label": e.label, "section": e.section, "status": e.status, "note": e.note,
             "printed": _text(e.printed), "derived": _text(e.derived), "difference": _text(e.difference)}
            for e in entries
        ],
        "claims": verdicts,
        "closed_forms": {k: sp.sstr(v) for k, v in forms.items()},
    }


def main(argv=None) -> int:
    """Derive everything for the SCARA and write the errata; returns the exit code."""
    parser = argparse.ArgumentParser(prog="python -m derive", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "generated", help="output folder (default: generated/)")
    args = parser.parse_args(argv)

    print("Deriving the SCARA (Padhy 1992)", flush=True)
    stages = Stages()
    robot = stages.run("model", scara)
    stages.run("forward kinematics", arm_matrix, robot)
    ik = stages.run("inverse kinematics", scara_inverse_kinematics, robot)
    dynamics = stages.run("newton-euler + M, c, g", derive_dynamics, robot)
    derived = stages.run("paper's assumptions", derived_quantities, robot, dynamics)
    entries = stages.run("errata", errata, robot, derived, ik)
    verdicts = stages.run("claims", claims, robot, dynamics)
    forms = stages.run("closed forms (x, y, L)", closed_forms, robot, derived)

    out = args.out / "errata" / "scara.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(errata_document(entries, verdicts, forms), indent=1) + "\n")
    print(f"  {'total':<22} {stages.total():6.2f} s")

    wrong = [e for e in entries if e.status != MATCHES]
    print(f"\n{len(entries)} printed results checked, {len(wrong)} differ from the derivation:")
    for e in wrong:
        print(f"  {e.label:<18} {e.status}")
    for name, form in forms.items():
        print(f"  {name} = {form}")
    print(f"wrote {out.relative_to(ROOT) if out.is_relative_to(ROOT) else out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
