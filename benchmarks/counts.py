"""Operation counts of the generated SCARA functions (after CSE, as printed; and before CSE) beside
the textbook recursive Newton-Euler, and the derivation time of the SCARA, stage by stage; the
derivation time and the counts of inverse dynamics and mass matrix of every shipped robot."""
from __future__ import annotations

import dataclasses
import statistics
import subprocess
import sys
import tempfile
import time

import harness
import sympy as sp


# Luh, Walker and Paul (1980), general recursive Newton-Euler for n joints.
def textbook_rnea(n: int) -> dict:
    """Multiplications and additions of the general recursive Newton-Euler for n joints."""
    return {"mul": 150 * n - 48, "add": 131 * n - 48}


# The Cholesky solve of scara_forward_dynamics (templates/c/robot.c.j2) for n = 4, counted from
# its loops: tau - h, the factorisation, L y = x and L^T qdd = y.
CHOLESKY_SOLVE_4 = {"mul": 22, "add": 26, "div": 14, "sqrt": 4}


# Every derive time of the report is the median of this many runs: one run on a shared machine can
# be twice another.
RUNS = 3


def derivation(robot: str = "scara") -> dict:
    """RUNS in-process runs of the pipeline for the robot: {"stages": {stage: median s}, "total":
    median s, "counts": {function: counts}, "files": {file: text} of its C and Python code}."""
    from derive.app import generate
    from derive.readers.toml import ROBOTS

    totals, runs = [], []
    for _ in range(RUNS):
        t0 = time.perf_counter()
        files, stages = generate([ROBOTS / f"{robot}.toml"], verbose=False)
        totals.append(time.perf_counter() - t0)
        runs.append({(k[1] if isinstance(k, tuple) else k): t for k, t in stages.times.items()
                     if not isinstance(k, tuple) or k[0] == robot})
    times = {stage: statistics.median(run[stage] for run in runs) for stage in runs[0]}
    total = statistics.median(totals)
    code = {rel: files[rel] for rel in (f"c/{robot}.h", f"c/{robot}.c", f"python/{robot}.py")}
    counts = {k: v for k, v in stages.counts.items() if k.startswith(f"{robot}_")}
    return {"stages": times, "total": total, "counts": counts, "files": code}


def cli_seconds(robot: str = "scara", command: list | None = None) -> float:
    """Median wall time of RUNS runs of `python -m derive derive/robots/ROBOT.toml` (or of `python
    -m derive COMMAND`), each in a fresh interpreter (imports included), writing into a scratch
    folder so generated/ is left alone."""
    args = command or [str(harness.ROOT / "derive" / "robots" / f"{robot}.toml")]
    seconds = []
    for _ in range(RUNS):
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "derive", *map(str, args), "--out", out], cwd=harness.ROOT,
                           check=True, capture_output=True)
            seconds.append(time.perf_counter() - t0)
    return statistics.median(seconds)


def urdf_command(arm) -> list:
    """The `python -m derive` arguments that derive the URDF arm (harness.UrdfArm) as its row does."""
    return [arm.path, "--name", arm.name, *(x for joint in arm.lock for x in ("--lock", joint))]


def _inlined(program):
    # the same function with every CSE temporary substituted back: a tree with no sharing
    subs = {}
    for symbol, expr in program.temporaries:
        subs[symbol] = sp.sympify(expr).xreplace(subs)
    outputs = tuple((out, tuple(sp.sympify(e).xreplace(subs) for e in out.value)) for out in program.spec.outputs)
    return dataclasses.replace(program, temporaries=(), outputs=outputs)


def before_cse(robot) -> dict:
    """{function: counts} of each generated function's spec outputs without CSE (the grouped per-call
    part, whose spec is written in its temporaries, with them substituted back)."""
    from derive import lowering
    from derive.ir import operation_count

    programs = [lowering.cse_program(s, robot) for s in lowering.function_specs(robot)]
    programs += list(lowering.grouped_inverse_dynamics(robot))
    return {f"{robot.name}_{p.spec.name}": operation_count(_inlined(p)) for p in programs}


def inverse_kinematics(robot) -> dict:
    """Counts of the printed steps of the closed-form inverse kinematics (reach test and clamping
    aside)."""
    from derive.algorithms.ik import scara as family
    from derive.simplification import operation_counts

    program = family.program(robot, family.derive(robot))
    return operation_counts([e for _, e in program.steps])


def forward_dynamics(counts: dict, robot: str = "scara") -> dict:
    """mass_matrix + nonlinear_effects + the 4x4 Cholesky solve."""
    total: dict[str, int] = {}
    for part in (counts[f"{robot}_mass_matrix"], counts[f"{robot}_nonlinear_effects"], CHOLESKY_SOLVE_4):
        for k, v in part.items():
            total[k] = total.get(k, 0) + v
    return total


def robot_row(name: str, scara: dict | None = None) -> dict:
    """One shipped robot: n, its derivation time (the sum of its stages in one in-process
    `generate([path])`, and `python -m derive path` in a fresh interpreter), the counts of
    NAME_inverse_dynamics, NAME_mass_matrix, NAME_inverse_dynamics_derivatives and NAME_regressor
    (None where the derivation has none), its number of base parameters NB (the generated header's
    NAME_NB, None without), the textbook recursion for its n and the files of
    the fresh derivation. `scara`: table()'s result, reused for the SCARA instead of deriving again."""
    from derive.readers.toml import ROBOTS, load

    result = scara if name == "scara" and scara is not None else derivation(name)
    cli = scara["cli_seconds"] if name == "scara" and scara is not None else cli_seconds(name)
    n = load(ROBOTS / f"{name}.toml").robot.n
    return {"name": name, "n": n, "derive_seconds": sum(result["stages"].values()), "cli_seconds": cli,
            "inverse_dynamics": result["counts"].get(f"{name}_inverse_dynamics"),
            "mass_matrix": result["counts"].get(f"{name}_mass_matrix"),
            "inverse_dynamics_derivatives": result["counts"].get(f"{name}_inverse_dynamics_derivatives"),
            "regressor": result["counts"].get(f"{name}_regressor"),
            "nb": harness.base_parameter_count(result["files"][f"c/{name}.h"], name),
            "textbook": textbook_rnea(n),
            "files": result["files"]}


def urdf_row(arm) -> dict:
    """robot_row for a URDF arm (harness.UrdfArm, derived at bench time): the sum of its stage times
    in the in-process derive_all, `python -m derive URDF --name NAME [--lock JOINT ...]` in a fresh
    interpreter, the same counts, NB and files; "urdf" set (the tables mark its row)."""
    name = arm.name
    return {"name": name, "n": arm.robot.n, "urdf": True, "derive_seconds": arm.stage_seconds,
            "derive_wall_seconds": arm.seconds, "cli_seconds": cli_seconds(name, urdf_command(arm)),
            "inverse_dynamics": arm.counts.get(f"{name}_inverse_dynamics"),
            "mass_matrix": arm.counts.get(f"{name}_mass_matrix"),
            "inverse_dynamics_derivatives": arm.counts.get(f"{name}_inverse_dynamics_derivatives"),
            "regressor": arm.counts.get(f"{name}_regressor"),
            "nb": harness.base_parameter_count(arm.files[f"c/{name}.h"], name),
            "textbook": textbook_rnea(arm.robot.n), "files": arm.code()}


def table() -> dict:
    """Everything the report needs: the derivation (stages, counts, freshness), the SCARA's
    `python -m derive` wall time, counts before CSE, and the inverse/forward dynamics extras."""
    from derive.padhy1992.scara import scara

    robot = scara()
    result = derivation()
    result["cli_seconds"] = cli_seconds()
    result["before_cse"] = before_cse(robot)
    result["counts"]["scara_inverse_kinematics"] = inverse_kinematics(robot)
    result["counts"]["scara_forward_dynamics"] = forward_dynamics(result["counts"])
    result["textbook"] = textbook_rnea(robot.n)
    return result
