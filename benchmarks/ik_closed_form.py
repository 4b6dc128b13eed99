"""Solve time of the generated closed-form NAME_inverse_kinematics_all (every branch) against EAIK
(PyPI `eaik`, IK-Geo's subproblems dispatched at run time), on the same poses in one process.

    .venv/bin/python benchmarks/ik_closed_form.py [--rows 2000] [--reps 15] [--flags O3-native]

The robots: the PUMA 560 (shipped, generated/c/), the UR5 (its URDF from example-robot-data,
derived now into build/bench/urdf/ur5/) and the 7-joint Panda with joint 7 free (derived now, its
fingers locked; every pose with joint 7 at FREE_VALUE, given to both sides: EAIK's robot has that
axis fixed). Poses come from random q in [-pi, pi] through Pinocchio's forward kinematics of a
model built independently of the generated code (tests/reference.py for the PUMA, Pinocchio's URDF
parser for the others). The generated C is compiled with the flags into a
shared library together with benchmarks/ik_closed_form.c, which times the loop over the pool in C
(the median over REPS passes of the mean per solve). EAIK: its robot from Pinocchio's axes and
joint origins at q = 0 (as tests/test_ik_families.py builds it), its batched call IK_batched on the
whole pool with one worker thread, timed from Python: the time includes converting the poses in
and the solutions (Python objects) out, which is how a Python user calls it. Before timing, each
side's solution count is compared pose by pose (EAIK's exact, distinct solutions), and the
generated solutions of the first poses are put through Pinocchio's forward kinematics.
"""
from __future__ import annotations

import argparse
import ctypes
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import harness  # noqa: E402  (benchmarks/ on the path)

ROBOTS = ("puma560", "ur5", "panda_free7")
FREE = {"panda_free7": ("panda", "panda_joint7")}  # name: (the URDF arm of harness.URDF_ARMS, its free joint)
FREE_VALUE = 0.3  # rad, the free joint's value in every pose
SAME = 1e-6  # joint distance (rad) below which two solutions are one
CHECKED = 100  # poses whose generated solutions are put through Pinocchio's forward kinematics
TARGET_NS = {"panda_free7": 2000.0}  # the issue's: at most 1 us per solve (2 us with a free joint)
TARGET_RATIO = 10.0  # and at least 10x EAIK


def eaik_robot(model, data, tip: int, fixed: float | None = None) -> tuple:
    """(EAIK's HPRobot from Pinocchio's axes (world Jacobian at q = 0) and joint origins there, the
    tip's pose at q = 0): EAIK's tip has the base's orientation at q = 0, so a pose T is given to it
    as T with its rotation times that pose's rotation transposed. `fixed`: the last joint's value,
    held (a 7-joint arm's free joint)."""
    from eaik.IK_HP import HPRobot
    from urdf_robots import screw_axes  # tests/, on the path through harness

    h, offsets, tip0 = screw_axes(model, data, tip)
    return (HPRobot(h, offsets) if fixed is None else HPRobot(h, offsets, fixed_axes=[(len(h) - 1, fixed)])), tip0


def robot(name: str) -> tuple:
    """(files {relative path: text}, parameter vector, Pinocchio model, data, tip frame id) of `name`."""
    if name in FREE:
        arm = _free_arm(name)
        described, p, model, data, _ = harness.urdf_robot(arm)
        files, tip = arm.files, model.getFrameId(arm.tip)
    elif name in harness.URDF_ARMS:
        arm = harness.derive_urdf_arm(name)
        described, p, model, data, _ = harness.urdf_robot(arm)
        files, tip = arm.files, model.getFrameId(arm.tip)
    else:
        described, p, model, data, _ = harness.shipped_robot(name)
        files, tip = harness.generated_code(name), model.getFrameId("tool")
    vector = harness.parameter_vector(described, p, files[f"c/{name}.h"])
    return files, np.array(vector, float), model, data, tip


def _free_arm(name: str) -> harness.UrdfArm:
    # the URDF arm of FREE[name] derived with its free joint, as `--free JOINT` derives it
    from derive.app import derive_all
    from derive.readers.urdf import load_urdf

    arm, joint = FREE[name]
    relative, lock, tip = harness.URDF_ARMS[arm]
    path = harness.urdf_file(relative)
    if path is None:
        raise FileNotFoundError(f"example-robot-data's {relative}")
    options = {"name": name, "lock": list(lock), "free": joint}
    run, _ = derive_all([path], verbose=False, urdf=options)
    description = load_urdf(path, name=name, lock=list(lock))
    return harness.UrdfArm(name, path, tuple(lock), tip, description, dict(run.outputs[name]), {}, 0.0, 0.0)


def build(name: str, files: dict, flags: list) -> ctypes.CDLL:
    """The shared library of the generated C and the timing loop, under build/ik_closed_form/NAME/."""
    folder = harness.ROOT / "build" / "ik_closed_form" / name
    folder.mkdir(parents=True, exist_ok=True)
    for rel in (f"c/{name}.c", f"c/{name}.h"):
        (folder / rel[2:]).write_text(files[rel])
    upper = name.upper()
    library = folder / f"ik_{name}.so"
    subprocess.run([harness.toolchain().cc, "-std=c99", *flags, "-fPIC", "-shared", "-I", str(folder),
                    f"-DIK_ALL={name}_inverse_kinematics_all", f'-DIK_HEADER="{name}.h"', f"-DIK_NQ={upper}_NQ",
                    f"-DIK_SOLUTIONS={upper}_IK_SOLUTIONS", str(HERE / "ik_closed_form.c"), str(folder / f"{name}.c"),
                    "-o", str(library), "-lm"], check=True)
    return ctypes.CDLL(str(library))


def _distinct(solutions) -> int:
    kept: list = []
    for q in solutions:
        if all(np.abs(np.remainder(q - other + np.pi, 2 * np.pi) - np.pi).max() > SAME for other in kept):
            kept.append(q)
    return len(kept)


def bench(name: str, rows: int, reps: int, flags: list, seed: int = 0) -> dict:
    """Both sides on `rows` random poses of `name`: times, solution counts, agreement."""
    import pinocchio as pin

    files, p, model, data, tip = robot(name)
    lib = build(name, files, flags)
    header = files[f"c/{name}.h"]
    nq, k = model.nq, int(header.split(f"#define {name.upper()}_IK_SOLUTIONS ")[1].split()[0])
    rng = np.random.default_rng(seed)
    qs = rng.uniform(-np.pi, np.pi, (rows, nq))
    free = FREE_VALUE if name in FREE else None
    if free is not None:
        qs[:, -1] = free
    poses = []
    for q in qs:
        pin.framesForwardKinematics(model, data, q)
        poses.append(data.oMf[tip].homogeneous.copy())
    T = np.ascontiguousarray(np.array(poses).reshape(rows, 16))
    q_out, ok, counts = np.zeros(rows * k * nq), np.zeros(rows * k, np.intc), np.zeros(rows, np.intc)
    lib.ik_all_ns.restype = ctypes.c_double
    pointer = np.ctypeslib.ndpointer
    lib.ik_all_ns.argtypes = [pointer(np.float64), pointer(np.float64), ctypes.c_double, ctypes.c_int, ctypes.c_int,
                              pointer(np.float64), pointer(np.intc), pointer(np.intc)]
    generated_ns = lib.ik_all_ns(p, T, 0.0 if free is None else free, rows, reps, q_out, ok, counts)
    solutions = q_out.reshape(rows, k, nq)
    worst = 0.0
    for i in range(min(CHECKED, rows)):
        for q in solutions[i][ok.reshape(rows, k)[i] == 1]:
            pin.framesForwardKinematics(model, data, q)
            worst = max(worst, float(np.abs(data.oMf[tip].homogeneous - poses[i]).max()))
    peer, tip0 = eaik_robot(model, data, tip, free)
    targets = [np.vstack([np.hstack([P[:3, :3] @ tip0[:3, :3].T, P[:3, 3:]]), [0.0, 0.0, 0.0, 1.0]]) for P in poses]
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        found = peer.IK_batched(targets, 1)
        times.append((time.perf_counter() - t0) / rows * 1e9)
    eaik_counts = [_distinct([np.asarray(q) for q, ls in zip(f.Q, f.is_LS) if not ls]) for f in found]
    agree = float(np.mean(np.array(eaik_counts) == counts))
    eaik_ns = statistics.median(times)
    return {"robot": name, "rows": rows, "generated_ns": generated_ns, "eaik_batched_ns": eaik_ns,
            "ratio": eaik_ns / generated_ns, "solutions_per_pose": float(counts.mean()),
            "counts_agree_with_eaik": agree, "worst_pose_error": worst}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rows", type=int, default=2000)
    parser.add_argument("--reps", type=int, default=15)
    parser.add_argument("--flags", default="O3-native", choices=sorted(harness.FLAG_SETS))
    args = parser.parse_args()
    for name in ROBOTS:
        row = bench(name, args.rows, args.reps, harness.FLAG_SETS[args.flags])
        limit = TARGET_NS.get(name, 1000.0)
        verdict = ("met" if row["generated_ns"] <= limit and row["ratio"] >= TARGET_RATIO else "missed")
        print(f"{name} inverse_kinematics_all ({harness.FLAG_TEXT[args.flags]}): {row['generated_ns'] / 1000:.3f} us per "
              f"solve, EAIK IK_batched {row['eaik_batched_ns'] / 1000:.2f} us: {row['ratio']:.1f}x; "
              f"{row['solutions_per_pose']:.2f} solutions per pose, counts equal to EAIK's on "
              f"{100 * row['counts_agree_with_eaik']:.2f} % of the poses, worst pose error {row['worst_pose_error']:.1e} "
              f"(target <= {limit / 1000:g} us and >= 10x: {verdict})", flush=True)
        print(json.dumps(row))


if __name__ == "__main__":
    main()
