"""The whole derivation for one robot, stage by stage, and the files it produces under generated/.

model -> kinematics, inverse kinematics, dynamics -> errata (paper) -> specs + CSE -> printers ->
templates -> files. Each stage is timed; `write_tree` makes the output folder hold exactly the
produced files.
"""
from __future__ import annotations

import difflib
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import sympy as sp

from derive import document, figures, render
from derive.dynamics import derive_dynamics
from derive.errata import claims, closed_forms, derived_quantities, errata
from derive.inverse_kinematics import scara_inverse_kinematics
from derive.kinematics import arm_matrix
from derive.description import ROBOTS, Description, load
from derive.specs import (cse_program, function_specs, grouped_inverse_dynamics, inverse_kinematics_program,
                          operation_count)


@dataclass
class Stages:
    """Runs named stages, recording (and optionally printing) each one's wall time; `counts` holds
    the operation count of each generated function."""

    verbose: bool = True
    times: dict = field(default_factory=dict)
    counts: dict = field(default_factory=dict)
    robot: str = ""

    def run(self, name, fn, *args):
        """Run fn(*args) as the stage `name` of the current robot; returns its result."""
        t0 = time.perf_counter()
        result = fn(*args)
        self.times[(self.robot, name)] = elapsed = time.perf_counter() - t0
        if self.verbose:
            print(f"  {name:<24} {elapsed:6.2f} s", flush=True)
        return result


def _text(matrix):
    if matrix is None:
        return None
    rows = [[sp.sstr(e) for e in matrix.row(i)] for i in range(matrix.rows)]
    return [r[0] for r in rows] if matrix.cols == 1 else rows


def errata_document(entries, verdicts, forms) -> str:
    """The errata as JSON text: every printed result with status, printed, derived and difference."""
    data = {
        "generated": f"by scara-derive (python -m derive); do not edit: run `{render.REGENERATE}`",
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
    return json.dumps(data, indent=1) + "\n"


CLOSED_FORM_JOINTS = 4  # expanded closed forms (for the document) up to this many joints


def derive_robot(description: Description, stages: Stages) -> dict:
    """Every generated file for one robot description, as {relative path: text}."""
    robot = description.robot
    stages.run("forward kinematics", arm_matrix, robot)
    ik = stages.run("inverse kinematics", scara_inverse_kinematics, robot) if description.inverse_kinematics else None
    dynamics = None
    if robot.n <= CLOSED_FORM_JOINTS or description.paper:
        dynamics = stages.run("newton-euler + M, c, g", derive_dynamics, robot)
    files, paper_results = {}, None
    if description.paper == "padhy1992":
        paper_results = _padhy1992(robot, dynamics, ik, stages)
        files[f"errata/{robot.name}.json"] = errata_document(*paper_results[1:])
    specs = stages.run("function specs", function_specs, robot)
    programs = stages.run("cse", lambda: [cse_program(s, robot) for s in specs])
    programs += stages.run("grouped parameters", grouped_inverse_dynamics, robot)
    stages.counts.update({f"{robot.name}_{p.spec.name}": operation_count(p) for p in programs})
    ik_program = inverse_kinematics_program(robot, ik) if ik else None
    assumptions = render.assumption_models(robot, description.assumptions)
    c = stages.run("print c", render.c_model, robot, programs, ik_program, assumptions, ("inverse_dynamics",))
    py = stages.run("print python", render.python_model, robot, programs, ik_program, assumptions)
    tex = stages.run("latex document", document.latex_model, robot, description.title, dynamics, ik, paper_results)
    files.update({
        f"c/{robot.name}.h": render.render("c/robot.h.j2", c),
        f"c/{robot.name}.c": render.render("c/robot.c.j2", c),
        f"python/{robot.name}.py": render.render("python/robot.py.j2", py),
        f"latex/{robot.name}.tex": render.render("latex/robot.tex.j2", tex),
    })
    if description.paper == "padhy1992":
        files["c/example.c"] = render.render("c/example.c.j2", c)
        # drawn from the freshly generated module, so --check sees a stale figure too
        files["figures/fig2_torques.png"] = stages.run("figure 2", figures.fig2_png, files[f"python/{robot.name}.py"])
    return files


def _padhy1992(robot, dynamics, ik, stages) -> tuple:
    # the paper's own results: its assumptions, the errata of every printed equation, its claims
    derived = stages.run("paper's assumptions", derived_quantities, robot, dynamics)
    entries = stages.run("errata", errata, robot, derived, ik)
    verdicts = stages.run("claims", claims, robot, dynamics)
    forms = stages.run("closed forms (x, y, L)", closed_forms, robot, derived)
    return derived, entries, verdicts, forms


def shipped_robots() -> list:
    """The robot description files shipped in derive/robots/, by name."""
    return sorted(ROBOTS.glob("*.toml"))


def generate(paths=None, verbose: bool = True) -> tuple:
    """All generated files for the given description files (default: every shipped robot),
    MANIFEST.json included, and the Stages (times and operation counts, per robot)."""
    stages = Stages(verbose)
    files = {}
    for path in paths or shipped_robots():
        stages.robot = Path(path).stem
        if verbose:
            print(f"{Path(path).name}", flush=True)
        description = stages.run("read description", load, path)
        files.update(derive_robot(description, stages))
    files["MANIFEST.json"] = render.manifest(list(files) + ["MANIFEST.json"])
    return files, stages


def write_tree(out: Path, files: dict) -> None:
    """Write `files` (text, or bytes for images) under `out` and delete every other file there, so
    the folder is exactly the output."""
    out.mkdir(parents=True, exist_ok=True)
    for path in sorted(p for p in out.rglob("*") if p.is_file()):
        if path.relative_to(out).as_posix() not in files:
            path.unlink()
    for rel, content in sorted(files.items()):
        target = out / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        data = content if isinstance(content, bytes) else content.encode()
        if not target.exists() or target.read_bytes() != data:
            target.write_bytes(data)


IGNORED = frozenset({"__pycache__"})  # folders Python writes beside an imported generated module: not output


def _output_files(out: Path) -> set:
    # the files under `out` that count as output (bytecode caches do not)
    if not out.exists():
        return set()
    return {p.relative_to(out).as_posix() for p in out.rglob("*")
            if p.is_file() and not IGNORED.intersection(p.relative_to(out).parts)}


def diff_tree(out: Path, files: dict) -> str:
    """A unified diff from the files under `out` to `files` (missing and extra files included);
    empty when `out` holds exactly `files`. Files are compared as bytes (a PNG or a stray binary
    is never decoded as text); `__pycache__` folders are ignored."""
    present = _output_files(out)
    chunks = []
    for rel in sorted(present | set(files)):
        old = (out / rel).read_bytes() if rel in present else None
        new = files.get(rel)
        new = new.encode() if isinstance(new, str) else new
        if old == new:
            continue
        if not _is_text(old) or not _is_text(new):
            chunks.append(f"Binary file generated/{rel} differs from a fresh run\n")
            continue
        chunks.extend(difflib.unified_diff(_lines(old), _lines(new), f"generated/{rel}" if old is not None else "/dev/null",
                                           f"fresh/{rel}" if new is not None else "/dev/null"))
    return "".join(chunks)


def _is_text(data) -> bool:
    if data is None:
        return True
    try:
        data.decode()
    except UnicodeDecodeError:
        return False
    return True


def _lines(data) -> list:
    return data.decode().splitlines(keepends=True) if data is not None else []
