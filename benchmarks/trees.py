"""`make bench-trees`: the tree robots' rows of the benchmark, built and run on their own (the full
`make bench` compiles every chain's peers for minutes; this builds only what the trees need).

For Solo12 and ANYmal C on a floating base (12 joints each and Pinocchio's free-flyer) and Baxter
on a fixed base (both arms and the head, the grippers locked, as tests/test_trees.py reads it): derive the tree
from example-robot-data's URDF in process (Solo12 floating with every function: the median of
DERIVE_RUNS runs, the issue's target under 30 s), compile its generated C with bench_tree.c and
bench_trees.cpp (Pinocchio's rnea, crba and aba from its headers, default joint collection) with
the same flags (-O3 -march=native -DNDEBUG), check both sides on the whole pool (1e-9 relative),
then time them side by side in one process: the medians per call and Pinocchio / generated. Beside
them, where casadi is installed, the CasADi peer: a textbook tree RNEA traced in CasADi SX
(casadi_peer.textbook_tree_rnea, the constants folded) and compiled from CasADi's own C.

    .venv/bin/python benchmarks/trees.py [--reps N] [--robot solo12_floating|anymal_c_floating|baxter] [--reuse] [--write]

`--write` also writes the report to benchmarks/TREES.md (`make bench-trees` does).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import harness

FLAGS = harness.FLAG_SETS["O3-native"]
FOLDER = harness.BUILD / "trees"
RESULTS = harness.HERE / "TREES.md"
DERIVE_RUNS = 3
POOL_SIZE = 256
REPS = 31
REP_MS = 4.0
BAXTER_GRIPPERS = [f"{s}_gripper_{f}_finger_joint" for s in "lr" for f in "lr"]
# {name: (file under example-robot-data's robots/, URDF options, derive time measured)}
TREES: dict[str, tuple[str, dict, bool]] = {
    "solo12_floating": ("solo_description/robots/solo12.urdf", {"floating": True}, True),
    "anymal_c_floating": ("anymal_c_simple_description/urdf/anymal.urdf", {"floating": True}, False),
    "baxter": ("baxter_description/urdf/baxter.urdf", {"tree": True, "lock": BAXTER_GRIPPERS}, False),
}
# The issue's targets (C, -O3 -march=native): least Pinocchio / generated per pair, for the quadruped
TARGETS = {name: {"inverse_dynamics": 5.0, "mass_matrix": 5.0, "forward_dynamics": 5.0}
           for name in ("solo12_floating", "anymal_c_floating")}
CASADI_TARGET = 1.3  # least CasADi peer / generated inverse dynamics
DERIVE_TARGET_S = 30.0
PAIRS = (("inverse_dynamics", "rnea"), ("mass_matrix", "crba"), ("forward_dynamics", "aba"))


def derive(name: str) -> tuple:
    """({relative path: text} of the tree's generated files, [seconds of each in-process derive_all])."""
    from derive.app import derive_all

    relative, options, timed = TREES[name]
    path = harness.urdf_file(relative)
    if path is None:
        raise FileNotFoundError(f"example-robot-data's {relative}")
    walls = []
    for _ in range(DERIVE_RUNS if timed else 1):
        t0 = time.perf_counter()
        run, _ = derive_all([path], verbose=False, urdf={**options, "name": name})
        walls.append(time.perf_counter() - t0)
    return dict(run.outputs[name]), walls


def reused(name: str) -> tuple:
    """The C of the tree last derived into build/bench/trees/, as `derive` gives it (no times)."""
    return {f"c/{name}.{ext}": (FOLDER / f"{name}.{ext}").read_text() for ext in ("c", "h")}, []


def casadi_source(name: str) -> tuple | None:
    """(C source, work vector size) of the CasADi peer of the tree, None without casadi."""
    try:
        import casadi_peer
    except ImportError:
        return None
    from derive.readers.urdf import load_urdf

    relative, options, _ = TREES[name]
    robot = load_urdf(harness.urdf_file(relative), name=name, **options).robot
    function = casadi_peer.textbook_tree_rnea(robot)
    return casadi_peer.generated_c(function), int(function.sz_w())


def pinocchio_model(name: str):
    """Pinocchio's model of the same file (free-flyer root when floating, locked joints at neutral)."""
    import pinocchio as pin

    relative, options, _ = TREES[name]
    path = str(harness.urdf_file(relative))
    model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer()) if options.get("floating") else \
        pin.buildModelFromUrdf(path)
    lock = options.get("lock")
    if lock:
        model = pin.buildReducedModel(model, [model.getJointId(j) for j in lock], pin.neutral(model))
    return model


def _numbers(values) -> str:
    return " ".join(f"{float(v):.17g}" for v in values)


def write_model(path: Path, model, p: list) -> Path:
    """The model file bench_trees.cpp reads: joints, bodies, gravity, the generated code's p."""
    lines = ["# bench_trees model: written by benchmarks/trees.py from pinocchio.buildModelFromUrdf"]
    for j in range(1, model.njoints):
        joint = model.joints[j]
        kind = joint.shortname().removeprefix("JointModel")
        axis = getattr(joint.extract(), "axis", np.zeros(3))
        placement = model.jointPlacements[j]
        lines.append(f"joint {kind} {model.parents[j]} "
                     + _numbers([*axis, *placement.rotation.reshape(-1), *placement.translation]))
        inertia = model.inertias[j]
        i = inertia.inertia
        lines.append("body " + _numbers([inertia.mass, *inertia.lever, i[0, 0], i[0, 1], i[0, 2], i[1, 1], i[1, 2],
                                         i[2, 2]]))
    lines += ["gravity " + _numbers(model.gravity.linear), "params " + _numbers(p)]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_pool(path: Path, model, rng: np.random.Generator, n: int = POOL_SIZE) -> Path:
    """n rows of q (a random unit quaternion on a floating base, joints in [-pi, pi]), v and a."""
    rows = []
    for _ in range(n):
        joints = rng.uniform(-np.pi, np.pi, model.nv - (6 if model.nq != model.nv else 0))
        if model.nq != model.nv:
            quaternion = rng.normal(size=4)
            q = np.concatenate([rng.normal(size=3), quaternion / np.linalg.norm(quaternion), joints])
        else:
            q = joints
        rows.append(np.concatenate([q, rng.uniform(-2, 2, model.nv), rng.uniform(-5, 5, model.nv)]))
    path.write_text("".join(_numbers(row) + "\n" for row in rows))
    return path


def parameters(header: str, prefix: str) -> list:
    """The generated code's p as Pinocchio's model has it: g = 9.81, no friction or armature."""
    return [9.81 if name == "G" else 0.0 for name in harness.parameter_order(header, prefix)]


def build(tools: harness.Toolchain, name: str, files: dict, casadi: tuple | None = None) -> Path:
    """bench_trees_NAME: the generated C, bench_tree.c and bench_trees.cpp (compiled once) linked;
    `casadi` (casadi_source) adds the CasADi peer."""
    FOLDER.mkdir(parents=True, exist_ok=True)
    for rel in (f"c/{name}.c", f"c/{name}.h"):
        (FOLDER / rel[2:]).write_text(files[rel])
    header = files[f"c/{name}.h"]
    upper = name.upper()
    nq = int(re.search(rf"#define {upper}_NQ (\d+)", header).group(1))  # type: ignore[union-attr]
    nv_found = re.search(rf"#define {upper}_NV (\d+)", header)
    nv = int(nv_found.group(1)) if nv_found else nq
    here, cc = harness.HERE, [tools.cc, "-std=c99", *FLAGS, "-I", FOLDER, "-I", harness.HERE]
    driver = FOLDER / "bench_trees.o"
    peer = []
    if casadi is not None:
        (FOLDER / f"{name}_casadi.c").write_text(casadi[0])
        peer = [f"-DBENCH_TREE_CASADI_W={casadi[1]}"]
    jobs = [
        ([tools.cxx, "-std=c++17", *FLAGS, *harness.PINOCCHIO_DEFINES, "-I", here, "-isystem", tools.pinocchio,
          "-isystem", tools.eigen, "-c", here / "bench_trees.cpp", "-o", driver], [here / "bench_trees.cpp",
                                                                                 here / "bench_tree.h"], driver),
        ([*cc, "-c", FOLDER / f"{name}.c", "-o", FOLDER / f"{name}.o"], [FOLDER / f"{name}.c"], FOLDER / f"{name}.o"),
        ([*cc, f"-DBENCH_TREE={name}", f'-DBENCH_TREE_HEADER="{name}.h"', f"-DBENCH_TREE_NQ={nq}",
          f"-DBENCH_TREE_NV={nv}", *peer, "-c", here / "bench_tree.c", "-o", FOLDER / f"bench_tree_{name}.o"],
         [here / "bench_tree.c", here / "bench_tree.h", FOLDER / f"{name}.h"], FOLDER / f"bench_tree_{name}.o"),
    ]
    if casadi is not None:
        jobs.append(([tools.cc, "-std=c99", *FLAGS, "-c", FOLDER / f"{name}_casadi.c", "-o", FOLDER / f"{name}_casadi.o"],
                     [FOLDER / f"{name}_casadi.c"], FOLDER / f"{name}_casadi.o"))
    for command, inputs, target in jobs:
        ran, done = harness._compile(tools, command, inputs, target)
        if ran and done.returncode != 0:
            raise RuntimeError(f"{Path(str(target)).name}: compile failed:\n{done.stderr[-4000:]}")
    binary = FOLDER / f"bench_trees_{name}"
    link = subprocess.run([tools.cxx, *FLAGS, "-o", str(binary), str(driver), str(FOLDER / f"{name}.o"),
                           str(FOLDER / f"bench_tree_{name}.o"),
                           *([str(FOLDER / f"{name}_casadi.o")] if casadi is not None else []), "-lm"],
                          capture_output=True, text=True)
    if link.returncode != 0:
        raise RuntimeError(f"{binary.name}: link failed:\n{link.stderr[-4000:]}")
    return binary


def run(binary: Path, model: Path, pool: Path, reps: int) -> dict:
    """The binary's check and medians; RuntimeError when the two sides disagree (nothing timed)."""
    done = subprocess.run([str(binary), str(model), str(pool), str(reps), str(REP_MS)], capture_output=True, text=True)
    if done.returncode not in (0, 3):
        raise RuntimeError(f"{binary.name} failed ({done.returncode}): {done.stderr}")
    result = json.loads(done.stdout)
    if not result["checked"]:
        raise RuntimeError(f"{binary.name}: generated C and Pinocchio disagree, nothing timed: {result['errors']}")
    return result


def report(name: str, result: dict, walls: list) -> list:
    """Markdown lines: one row per pair, then the derive time (and each target met or not)."""
    ns = result["median_ns"]
    lines = [f"### {name} (nq {result['nq']}, nv {result['nv']}; largest error {max(result['errors'].values()):.2g})",
             "", "| generated C | ns | Pinocchio | ns | Pinocchio / gen. | target |", "|---|---|---|---|---|---|"]
    for ours, peer in PAIRS:
        target = TARGETS.get(name, {}).get(ours)
        ratio = ns[f"pin.{peer}"] / ns[f"gen.{ours}"]
        verdict = "—" if target is None else f"≥ {target:g}x: {'met' if ratio >= target else 'NOT met'}"
        lines.append(f"| {name}_{ours} | {ns[f'gen.{ours}']:.1f} | {peer} | {ns[f'pin.{peer}']:.1f} | {ratio:.3g}x | "
                     f"{verdict} |")
    if "casadi.rnea" in ns:
        ratio = ns["casadi.rnea"] / ns["gen.inverse_dynamics"]
        lines.append(f"| {name}_inverse_dynamics | {ns['gen.inverse_dynamics']:.1f} | CasADi's C of a textbook tree "
                     f"RNEA | {ns['casadi.rnea']:.1f} | {ratio:.3g}x | ≥ {CASADI_TARGET:g}x: "
                     f"{'met' if ratio >= CASADI_TARGET else 'NOT met'} |")
    if not walls:
        return [*lines, "", "derive time not measured (--reuse)", ""]
    median = statistics.median(walls)
    derive = f"derive_all (every function), median of {len(walls)}: {median:.1f} s ({', '.join(f'{w:.1f}' for w in walls)})"
    if TREES[name][2]:
        derive += f"; target < {DERIVE_TARGET_S:g} s: {'met' if median < DERIVE_TARGET_S else 'NOT met'}"
    return [*lines, "", derive, ""]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=REPS)
    parser.add_argument("--robot", action="append", choices=sorted(TREES))
    parser.add_argument("--reuse", action="store_true", help="time the C last written to build/bench/trees/ "
                        "(no derivation, no derive time)")
    parser.add_argument("--write", action="store_true", help=f"write the report to {RESULTS.name}")
    args = parser.parse_args(argv)
    tools = harness.toolchain()
    lines = [f"# Trees (C, {harness.FLAG_TEXT['O3-native']}), {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
             f"{os.cpu_count()} cores, load "
             f"{', '.join(f'{x:.1f}' for x in os.getloadavg())}", ""]
    for name in args.robot or list(TREES):
        files, walls = reused(name) if args.reuse else derive(name)
        print(f"  derived {name} in {', '.join(f'{w:.1f}' for w in walls)} s", flush=True)
        binary = build(tools, name, files, casadi_source(name))
        model = pinocchio_model(name)
        model_file = write_model(FOLDER / f"{name}.model.txt", model, parameters(files[f"c/{name}.h"], name))
        pool = write_pool(FOLDER / f"{name}.pool.txt", model, np.random.default_rng(11))
        lines += report(name, run(binary, model_file, pool, args.reps), walls)
    text = "\n".join(lines)
    print(text)
    if args.write:
        RESULTS.write_text(f"<!-- written by `make bench-trees` (benchmarks/trees.py --write) -->\n{text}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
