"""Solve time of the generated NAME_inverse_kinematics_numeric against Pinocchio's damped
least-squares loop (its documentation's example, benchmarks/ik_numeric.cpp), compiled together
with the same flags and timed in one process on the same poses and seeds.

    .venv/bin/python benchmarks/ik_numeric.py [--robot puma560] [--rows 200] [--reps 15] [--flags O3-native]
        [--random] [--rebuild]

A standalone script beside `make bench` (whose harness compiles a large Pinocchio translation unit
for every function; this one's is kept in build/ik_numeric/ and reused until --rebuild, so rebuild
after regenerating the robot's C): the robot is a shipped one (derive/robots/NAME.toml, the generated C as it is
in generated/c/), its Pinocchio model built from the same description (tests/reference.py, as the
harness builds it). Poses come from random q in [-pi, pi] through Pinocchio's forward kinematics;
seeds are q plus normal noise of 0.1 rad per joint, or with --random drawn in [-pi, pi] apart
from q (the global search: the generated solver then restarts, RANDOM_RESTARTS times within
RANDOM_ITERATIONS trial steps; Pinocchio's loop has no restarts). Both stop at an error norm of
1e-10 (the generated code's pose error in the base frame, Pinocchio's log6 in the last joint's
frame); the generated solver takes at most 100 trial steps, Pinocchio's at most 1000 iterations,
with the example's damping 1e-6 and its step dt = 0.1, and with full steps (dt = 1).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import harness  # noqa: E402  (benchmarks/ on the path)

RANDOM_RESTARTS, RANDOM_ITERATIONS = 50, 3000  # as tests/test_ik_numeric.py's global search


def _axis(joint) -> tuple:
    # the kind and axis of a Pinocchio joint of tests/reference.py's models: RZ/PZ or unaligned ones
    name = joint.shortname()
    kind = "P" if "Prismatic" in name or name.startswith("JointModelP") else "R"
    if "Unaligned" in name:
        return kind, tuple(joint.extract().axis)
    return kind, {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}[name[-1]]


def _se3(placement) -> list:
    return [float(x) for x in (*placement.rotation.reshape(9), *placement.translation)]


def write_input(path: Path, name: str, rows: int, seed: int = 0, random_seeds: bool = False) -> dict:
    """The input file of ik_numeric_bench for the shipped robot `name` (seeds near the truth, or
    drawn at random); returns its sizes."""
    import pinocchio as pin

    robot, p, model, data, _ = harness.shipped_robot(name)
    py_names = _parameter_names(name)
    tool = model.getFrameId("tool")
    if model.frames[tool].parentJoint != model.njoints - 1:
        raise SystemExit(f"{name}: the tool frame is not on the last joint")
    rng = np.random.default_rng(seed)
    lines = [f"{robot.n} {len(py_names)} {rows}"]
    for j in range(1, model.njoints):
        kind, axis = _axis(model.joints[j])
        lines.append(" ".join([kind, *(repr(float(a)) for a in axis), *map(repr, _se3(model.jointPlacements[j]))]))
    lines.append(" ".join(map(repr, _se3(model.frames[tool].placement))))
    lines.append(" ".join(repr(float(p[k])) for k in py_names))
    qs = rng.uniform(-np.pi, np.pi, (rows, robot.n))  # the poses first: the same whichever the seeds
    seeds = rng.uniform(-np.pi, np.pi, qs.shape) if random_seeds else qs + rng.normal(0.0, 0.1, qs.shape)
    for q, seed_q in zip(qs, seeds):
        pin.framesForwardKinematics(model, data, q)
        T = data.oMf[tool].homogeneous
        lines.append(" ".join(map(repr, [*map(float, T.reshape(16)), *map(float, seed_q)])))
    path.write_text("\n".join(lines) + "\n")
    return {"nq": robot.n, "np": len(py_names)}


def _parameter_names(name: str) -> tuple:
    """PARAM_NAMES of the generated Python module: the order of the C's parameter vector."""
    from generated_code import import_module_from  # tests/, on the path through harness

    return import_module_from(harness.ROOT / "generated" / "python" / f"{name}.py", f"{name}_bench").PARAM_NAMES


def build(folder: Path, name: str, sizes: dict, flags: list) -> Path:
    """ik_numeric_bench for `name`: the generated C (C99) and the Pinocchio driver (C++17), one set of flags."""
    tools = harness.toolchain()
    generated = harness.ROOT / "generated" / "c"
    obj = folder / f"{name}.o"
    subprocess.run([tools.cc, "-std=c99", *flags, "-c", str(generated / f"{name}.c"), "-o", str(obj)], check=True)
    binary = folder / "ik_numeric_bench"
    subprocess.run([tools.cxx, "-std=c++17", *flags, *harness.PINOCCHIO_DEFINES, "-isystem", str(tools.pinocchio),
                    "-isystem", str(tools.eigen), "-I", str(generated), f'-DBENCH_HEADER="{name}.h"',
                    f"-DBENCH_NQ={sizes['nq']}", f"-DBENCH_NP={sizes['np']}",
                    f"-DBENCH_SOLVE={name}_inverse_kinematics_numeric", str(HERE / "ik_numeric.cpp"), str(obj),
                    "-o", str(binary), "-lm"], check=True)
    return binary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", default="puma560")
    parser.add_argument("--rows", type=int, default=200)
    parser.add_argument("--reps", type=int, default=15)
    parser.add_argument("--flags", default="O3-native", choices=sorted(harness.FLAG_SETS))
    parser.add_argument("--random", action="store_true", help="seeds drawn at random, the generated solver restarted")
    parser.add_argument("--rebuild", action="store_true", help="rebuild build/ik_numeric/ROBOT-FLAGS/ik_numeric_bench")
    args = parser.parse_args()
    folder = harness.ROOT / "build" / "ik_numeric" / f"{args.robot}-{args.flags}"
    folder.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        sizes = write_input(Path(tmp) / "input.txt", args.robot, args.rows, random_seeds=args.random)
        binary = folder / "ik_numeric_bench"
        if args.rebuild or not binary.exists():  # its Pinocchio unit takes minutes to compile
            binary = build(folder, args.robot, sizes, harness.FLAG_SETS[args.flags])
        search = [str(RANDOM_RESTARTS), str(RANDOM_ITERATIONS)] if args.random else []
        out = subprocess.run([str(binary), str(Path(tmp) / "input.txt"), str(args.reps), *search], check=True,
                             capture_output=True, text=True).stdout
    result = json.loads(out)
    generated = result["generated"]["ns"]
    for key, value in result.items():
        ratio = "" if key == "generated" else f"  ({value['ns'] / generated:.1f}x the generated solve)"
        print(f"{args.robot} {key}: {value['ns'] / 1000:.2f} us per solve, converged {value['converged']}/{args.rows}"
              + (f", mean iterations {value['mean_iterations']}" if "mean_iterations" in value else "")
              + (f", median single solve {value['median_solve_ns'] / 1000:.2f} us" if "median_solve_ns" in value else "")
              + ratio)
    print(json.dumps({"robot": args.robot, "flags": harness.FLAG_TEXT[args.flags], **result}))


if __name__ == "__main__":
    main()
