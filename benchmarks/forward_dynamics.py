"""The forward-dynamics part of `make bench`, on its own: NAME_forward_dynamics,
NAME_mass_matrix_inverse and NAME_forward_dynamics_derivatives of the PUMA 560, the UR5 and the
Panda (URDF arms derived now) against the robot's own NAME_inverse_dynamics, Pinocchio's aba,
computeMinverse and computeABADerivatives and the CasADi peers (a textbook ABA traced in SX with
constants folded, and CasADi's Jacobian of it), all in one scara_bench process per run, side by
side in the same interleaved repetitions (-O3 -march=native), after the in-process check of every
side against Pinocchio. Medians over RUNS processes; the issue's targets beside them.

    .venv/bin/python benchmarks/forward_dynamics.py [RUNS]
"""
from __future__ import annotations

import statistics
import sys

import harness
import numpy as np

ROBOTS = ("puma560", "ur5", "panda")
LABEL = "O3-native"
POOL_SIZE, REPS, REP_MS, SEED = 512, 41, 4.0, 5
# (ours, peer, target: ours <= or peer / ours >=, the least or most ratio)
TARGETS = (
    ("gen.forward_dynamics", "gen.inverse_dynamics", "FD / ID", 2.5),
    ("gen.forward_dynamics", "pin.aba", "aba / FD", 8.0),
    ("gen.forward_dynamics", "casadi.aba", "CasADi ABA / FD", 1.5),
    ("gen.mass_matrix_inverse", "pin.minverse", "computeMinverse / Minv", 5.0),
    ("gen.forward_dynamics_derivatives", "pin.aba_derivatives", "computeABADerivatives / FDD", 5.0),
    ("gen.forward_dynamics_derivatives", "casadi.aba_derivatives", "CasADi Jacobian / FDD", 1.5),
)


def build(notes: list) -> tuple:
    """(binary, {name: (robot, p, model, chain, tool)}): scara_bench for the SCARA (which it always
    builds), the PUMA 560 and the URDF arms, with their CasADi peers."""
    tools = harness.toolchain()
    code = {k: v for k, v in harness.all_generated_code(notes).items() if k.split("/")[-1].split(".")[0]
            in ("scara", "puma560")}
    arms = harness.urdf_arms(notes, ("ur5", "panda"))
    for arm in arms.values():
        code.update(arm.code())
    casadi = harness.casadi_sources(list(ROBOTS), notes, {name: arm.robot for name, arm in arms.items()})
    binary, _ = harness.build(tools, LABEL, harness.FLAG_SETS[LABEL], notes, code, casadi)
    setups = {}
    for name in ROBOTS:
        if name in arms:
            robot, p, model, _, chain = harness.urdf_robot(arms[name], SEED)
            setups[name] = (robot, p, model, chain, arms[name].tip, code[f"c/{name}.h"])
        else:
            robot, p, model, _, chain = harness.shipped_robot(name, SEED)
            setups[name] = (robot, p, model, chain, "tool", code[f"c/{name}.h"])
    return binary, setups


def time_robot(binary, name: str, setup: tuple, runs: int) -> dict:
    """{timing: median ns over `runs` scara_bench processes (each itself a median of REPS)}."""
    robot, p, model, chain, tool, header = setup
    folder = harness.BUILD / "forward"
    model_file = harness.write_model(folder / f"{name}.model.txt", model, harness.parameter_vector(robot, p, header),
                                     chain, tool)
    pool = harness.write_pool(folder / f"{name}.pool.txt",
                              harness.random_robot_inputs(robot, np.random.default_rng(11), POOL_SIZE))
    samples: dict[str, list] = {}
    for _ in range(runs):
        result = harness.run_timing(binary, model_file, pool, REPS, REP_MS, robot=name)
        for timing, value in result["timings"].items():
            samples.setdefault(timing, []).append(value["median_ns"])
    return {timing: statistics.median(values) for timing, values in samples.items()}


def table(timings: dict) -> str:
    """A markdown table: per robot the ns of each side and each target's ratio, with its verdict."""
    names = ("gen.inverse_dynamics", "gen.forward_dynamics", "casadi.aba", "pin.aba", "gen.mass_matrix_inverse",
             "pin.minverse", "gen.forward_dynamics_derivatives", "casadi.aba_derivatives", "pin.aba_derivatives")
    lines = ["| robot | " + " | ".join(f"{n} ns" for n in names) + " |", "|---" * (len(names) + 1) + "|"]
    for robot, t in timings.items():
        lines.append(f"| {robot} | " + " | ".join(f"{t[n]:.1f}" if n in t else "—" for n in names) + " |")
    lines += ["", "| robot | " + " | ".join(f"{label} (target)" for _, _, label, _ in TARGETS) + " |",
              "|---" * (len(TARGETS) + 1) + "|"]
    for robot, t in timings.items():
        cells = []
        for ours, peer, _label, bound in TARGETS:
            if ours not in t or peer not in t:
                cells.append("—")
                continue
            if peer == "gen.inverse_dynamics":
                ratio, met = t[ours] / t[peer], t[ours] / t[peer] <= bound
                cells.append(f"{ratio:.2f}x (<= {bound}) {'met' if met else 'MISSED'}")
            else:
                ratio = t[peer] / t[ours]
                cells.append(f"{ratio:.2f}x (>= {bound}) {'met' if ratio >= bound else 'MISSED'}")
        lines.append(f"| {robot} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(runs: int = 3) -> int:
    """Build, check and time; print the tables."""
    notes: list[str] = []
    binary, setups = build(notes)
    timings = {name: time_robot(binary, name, setup, runs) for name, setup in setups.items()}
    print(table(timings))
    for note in notes:
        print(f"note: {note}")
    return 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 3))
