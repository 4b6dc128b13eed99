"""`make bench`: build and run every benchmark of the generated SCARA code, print one report and
write it to benchmarks/RESULTS.md.

1. C, per call: the generated functions against Pinocchio's C++ algorithms on the same robot, both
   compiled with the same flags (-O3 -march=native, then -O2; NDEBUG on both), checked against
   each other on the whole input pool before anything is timed (scara_bench, see harness.py).
2. Python, per sample: the generated numpy module over trajectories against a Python loop over
   pinocchio.rnea and against the tests' numpy recursion (bench_python.py).
3. Operation counts of every generated function, before CSE, and the CasADi peer (casadi_peer.py).
4. The SCARA's derivation time, stage by stage.
5. Every shipped robot (derive/robots/*.toml): joints, derivation time (in process, and `python -m
   derive` in a fresh interpreter; every derive time the median of counts.RUNS = 3 runs), operation
   counts of inverse dynamics and mass matrix beside the textbook recursion, and C per call against
   Pinocchio's C++ rnea and crba on the same robot, from the same scara_bench binaries (its
   per-robot mode), checked before timing as for the SCARA.
6. Derivatives, every shipped robot: NAME_inverse_dynamics_derivatives against Pinocchio's
   computeRNEADerivatives and CasADi's generated Jacobian of the textbook recursion (the same
   parameter interface), NAME_forward_dynamics_derivatives against computeABADerivatives, from the
   same per-robot runs (checked before timing), beside the multiplication counts.
7. Regressor, every shipped robot: NAME_regressor (the base regressor, NQ x NB) against Pinocchio's
   computeJointTorqueRegressor (NQ x 10 NQ), from the same per-robot runs, both checked first as
   tau = Y beta against NAME_inverse_dynamics; beside NB and the multiplication counts.
Sections 5 to 7 also have the URDF arms (the UR5, and the Panda with its fingers locked) of
example-robot-data, derived at bench time into build/bench/urdf/ and checked and timed as the
shipped robots, against Pinocchio's model of the same URDF and the CasADi peer of the same chain;
the headline compares them with CasADi's generated C. A URDF arm derived but not checked and timed
fails the bench; without example-robot-data their rows are skipped with a note.
"""
from __future__ import annotations

import datetime
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_python
import counts
import forward_dynamics
import gauss_variant
import harness
import scaling

POOL_SIZE = 512  # random inputs the C loops cycle through (all of them fit in L2)
REPS = 41        # timed repetitions per C benchmark; medians are reported
REP_MS = 4.0     # length of one repetition
RESULTS = harness.HERE / "RESULTS.md"
SCALING_SIZES = (2, 3, 5, 7, 9, 12)  # joints of the synthetic chains in the scaling table
# The scaling table takes about 15 minutes (24 fresh processes, the 12-joint symbolic chains minutes
# each): `make bench` includes the one last measured (benchmarks/SCALING.md, written by
# `BENCH_SCALING=1 make bench` or `.venv/bin/python benchmarks/scaling.py --write`).
SCALING = harness.HERE / "SCALING.md"
ROBOT_SEED = 5   # parameters of every shipped robot (tests/reference.py::random_chain_parameters)
ROBOT_TOLERANCE = 1e-10  # the per-robot check of bench_pinocchio.cpp (kRobotTolerance), for the text

# (generated, peer, row label, peer label) of table 1; None: no peer
C_ROWS = (
    ("gen.inverse_dynamics", "pin.rnea", "scara_inverse_dynamics", "rnea"),
    ("gen.inverse_dynamics_f", "pin.rnea", "scara_inverse_dynamics_f (float)", "rnea (double)"),
    ("gen.inverse_dynamics_grouped", "pin.rnea", "scara_inverse_dynamics_grouped (beta once)", "rnea"),
    ("gen.sincos_floor", "pin.rnea", "floor: cos, sin of q2 and q4 alone (double)", "rnea"),
    ("gen.sincos_floor_f", "pin.rnea", "floor: cosf, sinf of q2 and q4 alone (float)", "rnea"),
    ("gen.mass_matrix", "pin.crba", "scara_mass_matrix", "crba"),
    ("gen.forward_kinematics", "pin.forward_kinematics", "scara_forward_kinematics",
     "forwardKinematics + updateFramePlacement"),
    ("gen.jacobian", "pin.jacobian", "scara_jacobian", "computeFrameJacobian (LOCAL_WORLD_ALIGNED)"),
    ("gen.nonlinear_effects", "pin.nonlinear_effects", "scara_nonlinear_effects", "nonLinearEffects"),
    ("gen.forward_dynamics", "pin.aba", "scara_forward_dynamics", "aba"),
    ("gen.inverse_kinematics", None, "scara_inverse_kinematics", "(no closed-form IK in Pinocchio)"),
)
# The targets for NAME_inverse_dynamics_derivatives (C, -O3 -march=native): {robot: {peer
# timing: least ratio peer / generated}}
DERIVATIVE_TARGETS = {"puma560": {"pin.rnea_derivatives": 8.0, "casadi.rnea_derivatives": 1.5},
                      "scara": {"pin.rnea_derivatives": 30.0}}
DERIVATIVE_PEERS = {"pin.rnea_derivatives": "computeRNEADerivatives", "casadi.rnea_derivatives": "CasADi's Jacobian"}
ROBOT_SOLVE_TOLERANCE = 1e-9  # the per-robot check of the forward dynamics derivatives (kRobotSolveTolerance)
# The targets for NAME_regressor (C, -O3 -march=native): {robot: least ratio
# computeJointTorqueRegressor / generated}
REGRESSOR_TARGETS = {"scara": 10.0, "puma560": 10.0}


def ensure_toolchain() -> harness.Toolchain:
    """The C/C++ toolchain (Eigen comes with the dev extras, as cmeel-eigen); missing compilers stop
    the run with the Debian packages to install."""
    try:
        return harness.toolchain()
    except harness.ToolchainMissing as missing:
        sys.exit(f"make bench: {missing} (Debian: apt-get install gcc g++; or pip install -e '.[dev]')")


def machine(tools: harness.Toolchain) -> dict:
    """Date and machine: CPU model, cores, load, OS, compilers and library versions."""
    import pinocchio

    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), platform.processor())
    os_name = next((line.split("=", 1)[1].strip('"') for line in Path("/etc/os-release").read_text().splitlines()
                    if line.startswith("PRETTY_NAME=")), platform.platform()) if Path("/etc/os-release").exists() \
        else platform.platform()
    eigen = tools.eigen
    return {"date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"), "cpu": cpu,
            "cores": os.cpu_count(), "load": os.getloadavg(), "os": os_name, **tools.versions(),
            "eigen": f"{harness.eigen_version(eigen)} ({_where(eigen)})", "pinocchio": pinocchio.__version__,
            "numpy": np.__version__, "python": platform.python_version()}


def _where(folder: Path) -> str:
    # where headers come from, without naming a path outside the repository
    try:
        return folder.resolve().relative_to(harness.ROOT).as_posix()
    except ValueError:
        return "headers of the `cmeel-eigen` wheel" if "cmeel.prefix" in folder.parts else "system headers"


def run_c(tools: harness.Toolchain, code: dict, notes: list, descriptions: dict | None = None) -> tuple:
    """Build both flag sets from `code` (`descriptions`: the robots of the URDF arms in it, for their
    CasADi peers), then time the SCARA on them one after the other: ({label: scara_bench's result},
    {label: (binary, features)})."""
    t0 = time.perf_counter()
    binaries = harness.build_all(tools, harness.FLAG_SETS, notes, code, descriptions)
    print(f"  built scara_bench for {', '.join(binaries)} in {time.perf_counter() - t0:.0f} s", flush=True)
    _, p, model, _, chain = harness.robot_and_parameters()
    model_file = harness.write_model(harness.BUILD / "model.txt", model, p, chain)
    pool = harness.write_pool(harness.BUILD / "pool.txt", harness.random_inputs(np.random.default_rng(11), POOL_SIZE))
    results = {}
    for label, (binary, _) in binaries.items():
        results[label] = harness.run_timing(binary, model_file, pool, REPS, REP_MS)
        print(f"  timed {label}", flush=True)
    return results, binaries


def run_robots(binaries: dict, code: dict, notes: list, arms: dict | None = None) -> dict:
    """Every shipped robot, then every URDF arm (`arms`: harness.urdf_arms), in scara_bench's
    per-robot mode, each flag set one after the other: {robot: {label: result}}; a result with
    "refused" set is a robot whose two sides disagreed on the pool (nothing timed)."""
    built = [harness.built_robots(binary) for binary, _ in binaries.values()]
    results: dict[str, dict] = {}
    arms = arms or {}
    for name in [*harness.robot_names(), *arms]:
        if not all(name in b for b in built):
            continue  # no generated code, or it did not build: build() left a note
        if name in arms:  # Pinocchio's model of the same URDF, g 9.81, random friction and armature
            robot, p, model, _, chain = harness.urdf_robot(arms[name], ROBOT_SEED)
            tool = arms[name].tip
        else:
            robot, p, model, _, chain = harness.shipped_robot(name, ROBOT_SEED)
            tool = "tool"
        try:
            vector = harness.parameter_vector(robot, p, code[f"c/{name}.h"])
        except ValueError as stale:
            notes.append(f"{name}: not benchmarked: {stale}")
            continue
        if any(b[name] != (robot.n, len(vector)) for b in built):
            notes.append(f"{name}: the built code has (nq, np) = {built[0][name]}, the description "
                         f"({robot.n}, {len(vector)}): not benchmarked")
            continue
        folder = harness.BUILD / "robots"
        model_file = harness.write_model(folder / f"{name}.model.txt", model, vector, chain, tool)
        pool = harness.write_pool(folder / f"{name}.pool.txt",
                                  harness.random_robot_inputs(robot, np.random.default_rng(11), POOL_SIZE))
        results[name] = {}
        for label, (binary, _) in binaries.items():
            try:
                results[name][label] = harness.run_timing(binary, model_file, pool, REPS, REP_MS, robot=name)
            except harness.Disagreement as refused:
                results[name][label] = {**refused.result, "refused": True}
                notes.append(f"{name} ({harness.FLAG_TEXT[label]}): {refused}")
        print(f"  timed {name}", flush=True)
    return results


# ---------------------------------------------------------------------------------------------
# the report
# ---------------------------------------------------------------------------------------------


def _ns(timings: dict, name: str | None) -> float | None:
    return timings[name]["median_ns"] if name in timings else None


def _fmt(x: float | None, digits: int = 1) -> str:
    return "—" if x is None else f"{x:.{digits}f}"


def _ratio(peer: float | None, ours: float | None) -> str:
    return "—" if peer is None or ours is None else f"{peer / ours:.3g}x"


def c_table(c: dict) -> list:
    """Table 1: medians per call, each flag set's generated time, Pinocchio's and their ratio."""
    labels = list(c)
    head = "| generated C | Pinocchio C++ | " + " | ".join(
        f"gen. ns ({harness.FLAG_TEXT[l]}) | Pinocchio ns | Pinocchio / gen." for l in labels) + " |"
    lines = [head, "|" + "---|" * (2 + 3 * len(labels))]
    for ours, peer, row, peer_row in C_ROWS:
        if not any(ours in c[l]["timings"] for l in labels):
            continue
        cells = []
        for l in labels:
            t = c[l]["timings"]
            cells += [_fmt(_ns(t, ours)), _fmt(_ns(t, peer)), _ratio(_ns(t, peer), _ns(t, ours))]
        lines.append(f"| {row} | {peer_row} | " + " | ".join(cells) + " |")
    return lines


PEER_TEXT = {"pool.q": "the pool's q (pose from Pinocchio's kinematics)"}


def c_checks(c: dict) -> list:
    """What was compared before timing, with the largest difference of each pair."""
    lines = []
    for label, result in c.items():
        worst = ", ".join(f"{k.removeprefix('gen.')} vs {PEER_TEXT.get(v['against'], v['against'])} {v['error']:.1e}"
                          for k, v in result["checks"].items())
        spread = max((v["q3_ns"] - v["q1_ns"]) / v["median_ns"] for v in result["timings"].values())
        lines.append(f"- {harness.FLAG_TEXT[label]}: all {result['pool']} pool rows agree (largest difference "
                     f"relative to max(1, |Pinocchio|): {worst}); {result['reps']} repetitions per benchmark, "
                     f"widest interquartile range {100 * spread:.0f}% of its median")
    return lines


def python_table(py: dict) -> list:
    """Table 2: microseconds per sample and the Python pinocchio.rnea loop's cost over each."""
    loop = next(us for name, n, us in py["rows"] if name.startswith("pinocchio.rnea"))
    lines = ["| method | samples timed | µs per sample | pinocchio.rnea loop / this |", "|---|---|---|---|"]
    for name, n, us in py["rows"]:
        lines.append(f"| {name} | {n:.0e} | {us:.3f} | {_ratio(loop, us)} |".replace("e+0", "e"))
    return lines


def single_table(py: dict, c: dict) -> list:
    """The cost of one sample, what a control loop pays per cycle."""
    t = c[next(iter(c))]["timings"]
    lines = ["| single-sample call | µs per call |", "|---|---|"]
    lines += [f"| {name} (Python) | {us:.2f} |" for name, us in py["single"].items()]
    first = harness.FLAG_TEXT[next(iter(c))]
    lines += [f"| scara_inverse_dynamics (C, {first}) | {t['gen.inverse_dynamics']['median_ns'] / 1000:.3f} |",
              f"| Pinocchio rnea (C++, {first}) | {t['pin.rnea']['median_ns'] / 1000:.3f} |"]
    return lines


CALLS = ("sin", "cos", "sqrt", "atan2")


def counts_table(k: dict) -> list:
    """Table 3: operations per call after CSE (as printed), before CSE, and the textbook recursion."""
    lines = ["| function | mul | add | div | " + " | ".join(CALLS) + " | other calls | before CSE: mul | add | div "
             "| CasADi SX textbook RNE, generated C: mul |", "|" + "---|" * (9 + len(CALLS))]
    for name, after in k["counts"].items():
        before = k["before_cse"].get(name)
        other = ", ".join(f"{f} {v}" for f, v in sorted(after.items()) if f not in ("mul", "add", "div", *CALLS))
        peer = k.get("peers", {}).get(name[:-len("_inverse_dynamics")]) if name.endswith("_inverse_dynamics") else None
        cells = [after["mul"], after["add"], after["div"], *(after.get(f, 0) for f in CALLS), other or "—",
                 *((before[f] for f in ("mul", "add", "div")) if before else ("—",) * 3), peer or "—"]
        lines.append(f"| {name} | " + " | ".join(str(x) for x in cells) + " |")
    return lines


def derivation_table(k: dict) -> list:
    """Table 4: the SCARA's derivation, stage by stage (medians of counts.RUNS in-process runs)."""
    lines = ["| stage | s |", "|---|---|"]
    lines += [f"| {stage} | {s:.2f} |" for stage, s in k["stages"].items()]
    lines.append(f"| **total (in process)** | **{k['total']:.2f}** |")
    lines.append(f"| `python -m derive derive/robots/scara.toml` (fresh interpreter, imports included) | "
                 f"{k['cli_seconds']:.2f} |")
    return lines


def headline(c: dict, py: dict, k: dict) -> list:
    """The headline ratios against the issue's targets."""
    t = c["O3-native"]["timings"]
    rnea = t["pin.rnea"]["median_ns"]
    loop = next(us for name, _, us in py["rows"] if name.startswith("pinocchio.rnea"))
    big = max(n for _, n, _ in py["rows"])
    one_call = next(us for name, n, us in py["rows"] if n == big and name == "generated numpy, one call")
    lines = [(f"- C inverse dynamics (double): {rnea / t['gen.inverse_dynamics']['median_ns']:.1f}x faster per call than "
             f"Pinocchio's C++ rnea (-O3 -march=native; target 10x): {t['gen.inverse_dynamics']['median_ns']:.0f} ns vs "
             f"{rnea:.0f} ns, of which the sin/cos floor is {t['gen.sincos_floor']['median_ns']:.0f} ns")]
    if "gen.inverse_dynamics_f" in t:
        lines.append(f"- C inverse dynamics (float): {rnea / t['gen.inverse_dynamics_f']['median_ns']:.1f}x (target 13x): "
                     f"{t['gen.inverse_dynamics_f']['median_ns']:.0f} ns, float sin/cos floor "
                     f"{t['gen.sincos_floor_f']['median_ns']:.0f} ns")
    if "gen.inverse_dynamics_grouped" in t:
        lines.append(f"- C grouped inverse dynamics: {rnea / t['gen.inverse_dynamics_grouped']['median_ns']:.1f}x")
    lines.append(f"- numpy, {big:.0e} samples in one call (the module evaluates them {py['module_chunk']} at a time): "
                 f"{loop / one_call:.1f}x faster per sample than a Python loop over pinocchio.rnea (target 10x): "
                 f"{one_call:.3f} vs {loop:.2f} µs".replace("e+0", "e"))
    grouped = [us for name, n, us in py["rows"] if n == big and "grouped" in name]
    if grouped:
        lines.append(f"- numpy grouped, same trajectory in the caller's chunks of {bench_python.CHUNK}: "
                     f"{loop / grouped[0]:.1f}x")
    lines += single_headline(py["single"], t["gen.inverse_dynamics"]["median_ns"])
    ops = k["counts"]
    lines.append(f"- multiplications per call: scara_inverse_dynamics {ops['scara_inverse_dynamics']['mul']} (target 72); "
                 f"scara_inverse_dynamics_grouped {ops['scara_inverse_dynamics_grouped']['mul']} (target 45), plus "
                 f"{ops['scara_grouped_parameters']['mul']} once per parameter set in scara_grouped_parameters")
    lines.append(f"- derivation of the SCARA: {k['total']:.1f} s in process, {k['cli_seconds']:.1f} s as "
                 f"`python -m derive derive/robots/scara.toml` (target: under 10 s)")
    return lines


def single_headline(single: dict, c_ns: float) -> list:
    """The single-sample call of the generated module (its Python-float path) against pinocchio.rnea
    called from Python, and the generated C's call (c_ns nanoseconds)."""
    one = [us for name, us in single.items() if name.startswith("generated inverse_dynamics, one sample as arrays")]
    if not one or "pinocchio.rnea" not in single:
        return []
    rnea = single["pinocchio.rnea"]
    return [f"- numpy module, one sample per call (arrays of shape (4,), its Python-float path): {one[0]:.1f} µs, "
            f"{one[0] / rnea:.1f}x the {rnea:.2f} µs of pinocchio.rnea from Python; the generated C takes "
            f"{c_ns / 1000:.3f} µs"]


def header_section(info: dict) -> list:
    """Title, date and machine."""
    return ["# Benchmarks of the generated SCARA code", "",
            "Written by `make bench` (benchmarks/run.py); do not edit by hand.", "",
            f"**Date:** {info['date']}  ",
            (f"**Machine:** {info['cpu']}, {info['cores']} cores, {info['os']} (load average at start "
             f"{info['load'][0]:.2f}; the machine may be shared, hence medians of interleaved repetitions)  "),
            f"**Compilers:** {info['cc']}; {info['cxx']}  ",
            (f"**Libraries:** Pinocchio {info['pinocchio']} (C++ headers of the `pin` wheel), Eigen {info['eigen']}, "
             f"numpy {info['numpy']}, Python {info['python']}"), ""]


def c_section(c: dict) -> list:
    """Section 1: the C benchmark."""
    return ["## 1. C, per call", "",
            (f"Median nanoseconds per call over {REPS} interleaved repetitions of ~{REP_MS:.0f} ms, each cycling "
             f"through a pool of {POOL_SIZE} random inputs (results stored per input and checksummed after timing). "
             "The generated C (`scara.c`, its own translation unit) and Pinocchio (compiled from its headers in "
             "`bench_pinocchio.cpp`, joint collection restricted to this robot's joint kinds) get the same gcc/g++ "
             "flags, `-DNDEBUG` included. Pinocchio's rnea, nonLinearEffects and aba are timed without the friction "
             "terms the generated functions include (the check adds them). The floor rows time the sin/cos calls "
             "of inverse dynamics alone; their ratio is the most any code calling them could reach."), "",
            *c_table(c), "", "Checked before timing:", "", *c_checks(c), ""]


def python_section(py: dict, c: dict) -> list:
    """Section 2: the Python benchmark."""
    sweep = ", ".join(f"{chunk}: {us:.3f}" for chunk, us in py["sweep"].items())
    checks = ", ".join(f"{name} {err:.1e}" for name, err in py["checks"].items())
    return ["## 2. Python, per sample", "",
            ("Median of repeated runs over one smooth trajectory (sums of sines). The Python loop over "
             "`pinocchio.rnea` is timed on the trajectory's first samples only and reported per sample; the numeric "
             "recursion is the tests' `tests/reference.py::rnea_numeric`. Every caller is checked first against "
             f"pinocchio.rnea + friction (largest relative difference): {checks}."), "",
            *python_table(py), "", (f"The module's CHUNK (samples it evaluates at a time), swept over the longest "
                                    f"trajectory in one call (µs per sample): {sweep}."), "",
            ("Single-sample calls (one control-loop cycle): one sample, as arrays of shape (4,) or as lists, takes "
             "the generated module's Python-float path; a batch of one sample (shape (1, 4)) takes its numpy path."),
            "", *single_table(py, c), ""]


def counts_section(k: dict) -> list:
    """Section 3: operation counts."""
    return ["## 3. Operation counts", "",
            ("Per call, as printed after CSE (`derive.ir.operation_count`; a subtraction or negation counts as "
             "an addition); before CSE: the same function's expressions with every temporary substituted back. "
             "Inverse kinematics: its printed steps (reach test and clamping aside); forward dynamics: mass matrix "
             f"+ nonlinear effects + the 4x4 Cholesky solve ({counts.CHOLESKY_SOLVE_4}). The float variant runs "
             "the program of scara_inverse_dynamics. CasADi: benchmarks/casadi_peer.py, a textbook recursion traced "
             "in SX with the constants folded, multiplications in the C of CasADi's code generator."), "",
            *counts_table(k), ""]


def peers_section(k: dict) -> list:
    """Section 8: inverse-dynamics multiplications of every shipped robot against the CasADi peer,
    and the scaling table of synthetic chains (benchmarks/scaling.py)."""
    lines = ["## 8. Peers and scaling", "", "| robot | inverse_dynamics mul (generated) | CasADi SX textbook RNE mul |",
             "|---|---|---|"]
    lines += [f"| {name} | {k.get('robot_mul', {}).get(name, '—')} | {mul} |" for name, mul in k.get("peers", {}).items()]
    lines += ["", ("Synthetic chains (benchmarks/chains.py), one fresh process each: seconds of the code-generation "
                   "stages (function specs, CSE, grouped parameters), inverse_dynamics multiplications "
                   "(inverse_dynamics_grouped in brackets), peak RSS. It takes about 15 minutes, so `make bench` "
                   "copies the last measured table from benchmarks/SCALING.md; `BENCH_SCALING=1 make bench` (or "
                   "`.venv/bin/python benchmarks/scaling.py --write`) measures it again."), "",
              *(k.get("scaling") or ["(not measured: benchmarks/SCALING.md is missing)"]), ""]
    return lines


def gauss_section(k: dict) -> list:
    """Section 9: the customized recursion's 3-multiplication rotations against the plain ones."""
    if not k.get("gauss"):
        return []
    return ["## 9. Gauss's rotations", "",
            ("The customized recursion turns vectors by a joint angle with Gauss's three-multiplication product "
             "(`derive.algorithms.customized.Recursion.gauss`, on in the shipped code). Both ways, generated and timed in one "
             "C process (benchmarks/gauss_variant.py; 41 interleaved repetitions of ~4 ms over 512 random inputs, medians):"),
            "", *k["gauss"], ""]


def peer_counts(notes: list) -> dict:
    """{robot: CasADi multiplications}, empty (with a note) when casadi is not installed."""
    try:
        import casadi_peer
    except ImportError:
        notes.append("casadi is not installed (dev extras): no CasADi peer")
        return {}
    return casadi_peer.counts()


def peer_derivative_counts() -> dict:
    """{robot: multiplications of CasADi's Jacobian}, empty when casadi is not installed (peer_counts
    leaves the note)."""
    try:
        import casadi_peer
    except ImportError:
        return {}
    return casadi_peer.derivative_counts()


def urdf_peer_counts(arms: dict) -> dict:
    """{name: (CasADi multiplications, of its Jacobian)} of the URDF arms, empty when casadi is not
    installed (peer_counts leaves the note)."""
    try:
        import casadi_peer
    except ImportError:
        return {}
    return {name: casadi_peer.robot_counts(arm.robot) for name, arm in arms.items()}


def _label(row: dict) -> str:
    # a robot's name in the tables; a URDF arm's marked as such
    return f"{row['name']} (URDF)" if row.get("urdf") else row["name"]


def _ops(counts: dict | None) -> str:
    return "—" if counts is None else f"{counts['mul']} / {counts['add']}"


def _worst(result: dict) -> float:
    return max(v["error"] for v in result["checks"].values())


def _untimed(result: dict | None, width: int) -> list | None:
    """The cells of a robot row that has no timings (not run, or refused by its checks), else None."""
    if result is None:
        return ["—"] * width
    if result.get("refused"):
        return [f"not timed: differs by {_worst(result):.1e}"] + ["—"] * (width - 1)
    return None


def _verdict(ours, theirs, least: float) -> str:
    """met / MISSED for a target of `least` times faster than the peer, or not timed."""
    if ours is None or theirs is None:
        return "not timed"
    return "met" if theirs / ours >= least else "MISSED"


def _robot_timings(result: dict | None) -> list:
    # gen. ns, CasADi ns, ratio, Pinocchio ns, ratio for inverse dynamics; gen. ns, Pinocchio ns, ratio
    # for the mass matrix vs crba
    untimed = _untimed(result, 8)
    if untimed is not None:
        return untimed
    assert result is not None
    t = result["timings"]
    ours = _ns(t, "gen.inverse_dynamics")
    cells = [_fmt(ours), _fmt(_ns(t, "casadi.rnea")), _ratio(_ns(t, "casadi.rnea"), ours), _fmt(_ns(t, "pin.rnea")),
             _ratio(_ns(t, "pin.rnea"), ours)]
    return cells + [_fmt(_ns(t, "gen.mass_matrix")), _fmt(_ns(t, "pin.crba")),
                    _ratio(_ns(t, "pin.crba"), _ns(t, "gen.mass_matrix"))]


_TIMING_HEAD = ("inverse_dynamics ns | CasADi C ns | CasADi / gen. | Pinocchio rnea ns | rnea / gen. | mass_matrix ns "
                "| Pinocchio crba ns | crba / gen.")


def robots_table(rows: list, timings: dict, label: str) -> list:
    """Table 5: one row per shipped robot; the C columns for the flag set `label`."""
    head = ("| robot | n | derive, in process (s) | `python -m derive` (s) | inverse_dynamics mul / add "
            f"| mass_matrix mul / add | CasADi SX RNE mul | {_TIMING_HEAD} |")
    lines = [head, "|" + "---|" * 15]
    for row in rows:
        cells = [row["n"], f"{row['derive_seconds']:.2f}", f"{row['cli_seconds']:.2f}", _ops(row["inverse_dynamics"]),
                 _ops(row["mass_matrix"]), row.get("casadi") or "—",
                 *_robot_timings(timings.get(row["name"], {}).get(label))]
        lines.append(f"| {_label(row)} | " + " | ".join(str(x) for x in cells) + " |")
    return lines


def robots_timing_table(rows: list, timings: dict, label: str) -> list:
    """The C columns of table 5 for another flag set."""
    head = f"| robot | {_TIMING_HEAD} |"
    lines = [head, "|" + "---|" * 9]
    for row in rows:
        lines.append(f"| {_label(row)} | " + " | ".join(_robot_timings(timings.get(row["name"], {}).get(label))) + " |")
    return lines


def robots_checks(rows: list, timings: dict) -> list:
    """What was compared before timing, per robot and flag set."""
    lines = []
    for row in rows:
        per_flag = []
        for label, result in timings.get(row["name"], {}).items():
            errors = ", ".join(f"{k.removeprefix('gen.')} vs {v['against']} {v['error']:.1e}"
                               for k, v in result["checks"].items())
            verdict = "REFUSED, nothing timed" if result.get("refused") else f"all {result['pool']} rows agree"
            if "timings" in result:
                spread = max((v["q3_ns"] - v["q1_ns"]) / v["median_ns"] for v in result["timings"].values())
                verdict += f", widest interquartile range {100 * spread:.0f}% of its median"
            per_flag.append(f"{harness.FLAG_TEXT[label]}: {verdict} ({errors})")
        lines.append(f"- {_label(row)}: " + ("; ".join(per_flag) if per_flag else "not benchmarked (see the notes)"))
    return lines


def robots_summary(rows: list, timings: dict, label: str) -> list:
    """One line: the range of the C speed-ups and of the derivation times."""
    ratios: dict[str, list[float]] = {"rnea": [], "crba": [], "casadi": []}
    for result in (timings.get(row["name"], {}).get(label) for row in rows):
        if result and not result.get("refused"):
            t = result["timings"]
            ratios["rnea"].append(t["pin.rnea"]["median_ns"] / t["gen.inverse_dynamics"]["median_ns"])
            ratios["crba"].append(t["pin.crba"]["median_ns"] / t["gen.mass_matrix"]["median_ns"])
            if "casadi.rnea" in t:
                ratios["casadi"].append(t["casadi.rnea"]["median_ns"] / t["gen.inverse_dynamics"]["median_ns"])
    if not ratios["rnea"]:
        return []
    slow = max(rows, key=lambda r: r["cli_seconds"])
    casadi = (f" and {min(ratios['casadi']):.2f}x to {max(ratios['casadi']):.2f}x faster than the CasADi peer's C"
              if ratios["casadi"] else "")
    return [(f"Over the {len(ratios['rnea'])} robots timed ({harness.FLAG_TEXT[label]}), the generated inverse dynamics "
             f"is {min(ratios['rnea']):.1f}x to {max(ratios['rnea']):.1f}x faster per call than Pinocchio's rnea{casadi}, "
             f"and the generated mass matrix {min(ratios['crba']):.1f}x to {max(ratios['crba']):.1f}x faster than crba; "
             f"the slowest derivation is {slow['name']}'s, {slow['cli_seconds']:.1f} s as `python -m derive`."), ""]


def _target_cells(name: str, t: dict) -> str:
    # each target of the robot with its ratio, met or missed
    out = []
    for peer, least in DERIVATIVE_TARGETS.get(name, {}).items():
        verdict = _verdict(_ns(t, "gen.inverse_dynamics_derivatives"), _ns(t, peer), least)
        out.append(f"{least:g}x vs {DERIVATIVE_PEERS[peer]}: {verdict}")
    return "; ".join(out) or "—"


def _derivative_timings(name: str, result: dict | None, targets: bool = True) -> list:
    # gen., Pinocchio, ratio, CasADi, ratio, (targets) for inverse dynamics derivatives; gen.,
    # Pinocchio, ratio for forward dynamics derivatives
    untimed = _untimed(result, 9 if targets else 8)
    if untimed is not None:
        return untimed
    assert result is not None
    t = result["timings"]
    ours, fd = _ns(t, "gen.inverse_dynamics_derivatives"), _ns(t, "gen.forward_dynamics_derivatives")
    rnea, casadi, aba = _ns(t, "pin.rnea_derivatives"), _ns(t, "casadi.rnea_derivatives"), _ns(t, "pin.aba_derivatives")
    return [_fmt(ours), _fmt(rnea), _ratio(rnea, ours), _fmt(casadi), _ratio(casadi, ours),
            *([_target_cells(name, t)] if targets else []), _fmt(fd), _fmt(aba), _ratio(aba, fd)]


def _derivative_head(targets: bool = True) -> str:
    return ("inverse_dynamics_derivatives ns | computeRNEADerivatives ns | Pinocchio / gen. | CasADi Jacobian C ns "
            f"| CasADi / gen. | {'targets | ' if targets else ''}forward_dynamics_derivatives ns "
            "| computeABADerivatives ns | Pinocchio / gen.")


def derivatives_table(rows: list, timings: dict, k: dict, label: str) -> list:
    """Table 6: per robot, the multiplications of NAME_inverse_dynamics_derivatives and of CasADi's
    Jacobian, and the derivative timings of the flag set `label`."""
    lines = [f"| robot | n | inverse_dynamics_derivatives mul / add | CasADi Jacobian mul | {_derivative_head()} |",
             "|" + "---|" * 13]
    for row in rows:
        cells = [row["n"], _ops(row.get("inverse_dynamics_derivatives")),
                 k.get("peer_derivatives", {}).get(row["name"], "—"),
                 *_derivative_timings(row["name"], timings.get(row["name"], {}).get(label))]
        lines.append(f"| {_label(row)} | " + " | ".join(str(x) for x in cells) + " |")
    return lines


def derivatives_timing_table(rows: list, timings: dict, label: str) -> list:
    """The timing columns of table 6 for another flag set (the targets are the issue's for -O3
    -march=native, so they are marked in table 6 only)."""
    lines = [f"| robot | {_derivative_head(targets=False)} |", "|" + "---|" * 9]
    for row in rows:
        cells = _derivative_timings(row["name"], timings.get(row["name"], {}).get(label), targets=False)
        lines.append(f"| {_label(row)} | " + " | ".join(cells) + " |")
    return lines


def derivatives_headline(timings: dict, rows: list, k: dict, label: str = "O3-native") -> list:
    """The issue's derivative targets, one line per robot that has them."""
    lines = []
    mul = {row["name"]: (row.get("inverse_dynamics_derivatives") or {}).get("mul", "—") for row in rows}
    for name, targets in DERIVATIVE_TARGETS.items():
        result = timings.get(name, {}).get(label)
        if not result or result.get("refused") or "gen.inverse_dynamics_derivatives" not in result["timings"]:
            lines.append(f"- {name} inverse dynamics derivatives: not timed (see the notes)")
            continue
        t = result["timings"]
        ours = _ns(t, "gen.inverse_dynamics_derivatives")
        parts = []
        for peer, least in targets.items():
            theirs = _ns(t, peer)
            if theirs is None or ours is None:
                parts.append(f"{DERIVATIVE_PEERS[peer]} not timed (target {least:g}x)")
            else:
                verdict = "met" if theirs / ours >= least else "missed"
                parts.append(f"{theirs / ours:.1f}x faster than {DERIVATIVE_PEERS[peer]} ({theirs:.0f} ns; target "
                             f"{least:g}x, {verdict})")
        lines.append(f"- {name}_inverse_dynamics_derivatives (C, {harness.FLAG_TEXT[label]}): {_fmt(ours, 0)} ns, "
                     + ", ".join(parts) + f"; {mul.get(name, '—')} mul against CasADi's "
                     f"{k.get('peer_derivatives', {}).get(name, '—')}")
    return lines


def forward_dynamics_section(timings: dict) -> list:
    """Section 6b: forward dynamics, M^-1 and the forward dynamics derivatives of every robot timed,
    against the robot's inverse dynamics, Pinocchio's aba, computeMinverse, computeABADerivatives and
    the CasADi ABA peer and its Jacobian, with the issue's targets (benchmarks/forward_dynamics.py)."""
    label = "O3-native"
    medians = {name: {k: v["median_ns"] for k, v in per_flag[label].get("timings", {}).items()}
               for name, per_flag in timings.items() if label in per_flag and not per_flag[label].get("refused")}
    return ["## 6b. Forward dynamics and M^-1 (C, per call)", "",
            ("From the per-robot runs of section 5: NAME_forward_dynamics, NAME_mass_matrix_inverse and "
             "NAME_forward_dynamics_derivatives against the robot's own inverse dynamics, Pinocchio's `aba`, "
             "`computeMinverse` and `computeABADerivatives` (timed without friction) and the CasADi peers: Featherstone's "
             "ABA as the textbook writes it, traced in SX with constants folded, and CasADi's Jacobian of it in "
             "(q, qd, tau) (benchmarks/casadi_peer.py `textbook_aba`, `textbook_aba_derivatives`), each checked against "
             f"Pinocchio first ({ROBOT_SOLVE_TOLERANCE:.0e}). {harness.FLAG_TEXT[label]}; the issue's targets beside."),
            "", *forward_dynamics.table(medians).splitlines(), ""]


def derivatives_section(rows: list, timings: dict, k: dict) -> list:
    """Section 6: the derivatives of every shipped robot."""
    labels = list(dict.fromkeys(label for per_robot in timings.values() for label in per_robot))
    first, others = (labels[0], labels[1:]) if labels else ("O3-native", [])
    targets = "; ".join(f"{name}: " + ", ".join(f"{least:g}x vs {DERIVATIVE_PEERS[peer]}" for peer, least in t.items())
                        for name, t in DERIVATIVE_TARGETS.items())
    parts = ["## 6. Derivatives (C, per call)", "",
             ("From the per-robot runs of section 5 (the same binaries, pool, parameters, repetitions and process): "
              "NAME_inverse_dynamics_derivatives (d tau/dq and d tau/dqd, viscous friction included) against "
              "Pinocchio's `computeRNEADerivatives` (its dtau_dq, dtau_dv copied out of Data) and against CasADi's "
              "generated C of the Jacobian of the section 5 peer (`ca.jacobian` of the SX textbook recursion in "
              "[q; qd], both blocks dense and row-major, the same (q, qd, qdd, p) interface, default code-generator "
              "options, its own translation unit, the same flags: benchmarks/casadi_peer.py "
              "`textbook_rnea_derivatives`); NAME_forward_dynamics_derivatives (d qdd/dq, d qdd/dqd and M^-1) "
              "against `computeABADerivatives` (ddq_dq, ddq_dv, Minv copied out). Pinocchio is timed without "
              "friction, as in section 5. Checked first on the whole pool: Pinocchio's dtau_dv plus diag(fv), its "
              "ABA derivatives at tau minus friction with ddq_dv - Minv diag(fv) and Minv mirrored; a robot is not "
              f"timed if any side differs by more than {ROBOT_TOLERANCE:.0e} (inverse dynamics derivatives, CasADi's "
              f"Jacobian) or {ROBOT_SOLVE_TOLERANCE:.0e} (forward dynamics derivatives) relative to max(1, "
              "|Pinocchio|). Multiplications: the generated function as printed after CSE (`stages.counts`), "
              "CasADi's counted in its C as in section 3. The issue's targets (-O3 -march=native): "
              f"{targets}, marked in the first table only. The machine is shared: the spread of each robot's "
              "repetitions is in section 5's checks. C columns: "
              f"{harness.FLAG_TEXT[first]}."), "",
             *derivatives_table(rows, timings, k, first), ""]
    for label in others:
        parts += [f"The same at {harness.FLAG_TEXT[label]}:", "", *derivatives_timing_table(rows, timings, label), ""]
    return parts


def _regressor_target(name: str, t: dict) -> str:
    # the robot's target against computeJointTorqueRegressor, met or missed
    least = REGRESSOR_TARGETS.get(name)
    if least is None:
        return "—"
    return f"{least:g}x: {_verdict(_ns(t, 'gen.regressor'), _ns(t, 'pin.joint_torque_regressor'), least)}"


def _regressor_timings(name: str, result: dict | None, targets: bool = True) -> list:
    # gen. ns, Pinocchio ns, ratio, (target)
    untimed = _untimed(result, 4 if targets else 3)
    if untimed is not None:
        return untimed
    assert result is not None
    t = result["timings"]
    ours, theirs = _ns(t, "gen.regressor"), _ns(t, "pin.joint_torque_regressor")
    return [_fmt(ours), _fmt(theirs), _ratio(theirs, ours), *([_regressor_target(name, t)] if targets else [])]


_REGRESSOR_HEAD = "regressor ns | computeJointTorqueRegressor ns | Pinocchio / gen."


def regressor_table(rows: list, timings: dict, label: str) -> list:
    """Table 7: per robot, NB, the multiplications of NAME_regressor and the regressor timings of the
    flag set `label`, with the issue's targets."""
    lines = [f"| robot | n | NB | regressor mul / add | {_REGRESSOR_HEAD} | target |", "|" + "---|" * 8]
    for row in rows:
        cells = [row["n"], row.get("nb") or "—", _ops(row.get("regressor")),
                 *_regressor_timings(row["name"], timings.get(row["name"], {}).get(label))]
        lines.append(f"| {_label(row)} | " + " | ".join(str(x) for x in cells) + " |")
    return lines


def regressor_timing_table(rows: list, timings: dict, label: str) -> list:
    """The timing columns of table 7 for another flag set (no target marks: they are for -O3
    -march=native)."""
    lines = [f"| robot | {_REGRESSOR_HEAD} |", "|" + "---|" * 4]
    for row in rows:
        cells = _regressor_timings(row["name"], timings.get(row["name"], {}).get(label), targets=False)
        lines.append(f"| {_label(row)} | " + " | ".join(cells) + " |")
    return lines


def regressor_headline(timings: dict, rows: list, label: str = "O3-native") -> list:
    """The issue's regressor targets, one line per robot that has one."""
    lines = []
    by_name = {row["name"]: row for row in rows}
    for name, least in REGRESSOR_TARGETS.items():
        result = timings.get(name, {}).get(label)
        if not result or result.get("refused") or "gen.regressor" not in result["timings"]:
            lines.append(f"- {name} regressor: not timed (see the notes)")
            continue
        t = result["timings"]
        ours, theirs = _ns(t, "gen.regressor"), _ns(t, "pin.joint_torque_regressor")
        if ours is None or theirs is None:
            lines.append(f"- {name}_regressor: computeJointTorqueRegressor not timed (target {least:g}x)")
            continue
        row = by_name.get(name, {})
        mul = (row.get("regressor") or {}).get("mul", "—")
        lines.append(f"- {name}_regressor (C, {harness.FLAG_TEXT[label]}, NB = {row.get('nb') or '—'}): {ours:.0f} ns, "
                     f"{theirs / ours:.1f}x faster than computeJointTorqueRegressor ({theirs:.0f} ns; target "
                     f"{least:g}x, {'met' if theirs / ours >= least else 'missed'}); {mul} mul")
    return lines


# The URDF arms of the headline (harness.URDF_ARMS), as the mission names them
URDF_TITLES = {"ur5": "UR5", "panda": "Panda"}
# (generated, CasADi peer, Pinocchio peer, what, Pinocchio's function) of the URDF headline lines
URDF_HEADLINES = (("gen.inverse_dynamics", "casadi.rnea", "pin.rnea", "inverse dynamics", "rnea"),
                  ("gen.inverse_dynamics_derivatives", "casadi.rnea_derivatives", "pin.rnea_derivatives",
                   "inverse dynamics derivatives", "computeRNEADerivatives"))


def _slash(values: list, digits: int | None = None, unit: str = "") -> str:
    # "a / b", each value formatted (a ratio "1.32x", a time "152 ns"), "—" where missing
    return " / ".join("—" if v is None else (f"{v:.3g}{unit}" if digits is None else f"{v:.{digits}f}{unit}")
                      for v in values)


def urdf_headline(timings: dict, rows: list, label: str = "O3-native") -> list:
    """The URDF arms against the mission's "at 6-7 joints our generated code must beat what a user
    gets from CasADi's code generation": one line for inverse dynamics, one for its derivatives,
    each the CasADi and Pinocchio ratios of UR5 / Panda (-O3 -march=native)."""
    names = [name for name in URDF_TITLES if any(row["name"] == name and row.get("urdf") for row in rows)]
    if not names:
        return [f"- {' / '.join(URDF_TITLES.values())} (URDF): not benchmarked (see the notes)"]
    joints = {row["name"]: row["n"] for row in rows}
    title = " / ".join(URDF_TITLES[n] for n in names)
    lines = []
    for ours, casadi, pin, what, function in URDF_HEADLINES:
        gen, cas, pinocchio = [], [], []
        for name in names:
            result = timings.get(name, {}).get(label)
            t = result["timings"] if result and not result.get("refused") else {}
            gen.append(_ns(t, ours))
            cas.append(_ns(t, casadi))
            pinocchio.append(_ns(t, pin))
        casadi_ratio = [None if c is None or g is None else c / g for c, g in zip(cas, gen)]
        pin_ratio = [None if p is None or g is None else p / g for p, g in zip(pinocchio, gen)]
        verdict = ["not timed" if r is None else ("beats CasADi" if r > 1 else "does NOT beat CasADi")
                   for r in casadi_ratio]
        lines.append(f"- {title} {what}: {_slash(casadi_ratio, unit='x')} CasADi-generated C, "
                     f"{_slash(pin_ratio, unit='x')} Pinocchio ({function}) (URDF, {_slash([joints[n] for n in names], 0)} "
                     f"joints, C, {harness.FLAG_TEXT[label]}: {_slash(gen, 0, ' ns')} generated, "
                     f"{_slash(cas, 0, ' ns')} CasADi, {_slash(pinocchio, 0, ' ns')} Pinocchio; {' / '.join(verdict)})")
    return lines


def regressor_section(rows: list, timings: dict) -> list:
    """Section 7: the base regressor of every shipped robot."""
    labels = list(dict.fromkeys(label for per_robot in timings.values() for label in per_robot))
    first, others = (labels[0], labels[1:]) if labels else ("O3-native", [])
    targets = ", ".join(f"{name} {least:g}x" for name, least in REGRESSOR_TARGETS.items())
    parts = ["## 7. Regressor (C, per call)", "",
             ("From the per-robot runs of section 5 (the same binaries, pool, parameters, repetitions and process): "
              "NAME_regressor, the base regressor Y (NQ x NB, row-major, tau = Y beta with beta from "
              "NAME_base_parameters(p), friction and armature included), against Pinocchio's "
              "`computeJointTorqueRegressor(model, data, q, v, a)` (NQ x 10 NQ, the link frames' dynamic parameters, "
              "no friction or armature columns: the peer a user has), its result copied out of Data as the other "
              "Pinocchio rows are. NAME_base_parameters runs once per parameter set and is not timed. Checked first "
              "on the whole pool: Y beta, and Pinocchio's regressor times its model's dynamic parameters "
              "(`model.inertias[i].toDynamicParameters()`) plus friction and armature, both against "
              f"NAME_inverse_dynamics (itself checked against rnea); a robot is not timed if either differs by more "
              f"than {ROBOT_TOLERANCE:.0e} relative to max(1, |tau|). NB: the generated header's NAME_NB; "
              "multiplications: NAME_regressor as printed after CSE (`stages.counts`). The issue's targets (-O3 "
              f"-march=native, computeJointTorqueRegressor / generated): {targets}, marked in the first table only. "
              f"C columns: {harness.FLAG_TEXT[first]}."), "",
             *regressor_table(rows, timings, first), ""]
    for label in others:
        parts += [f"The same at {harness.FLAG_TEXT[label]}:", "", *regressor_timing_table(rows, timings, label), ""]
    return parts


def _urdf_text() -> str:
    # the URDF arms: name, file, locked joints, tip link
    return "; ".join(f"{name}: {relative}" + (f", {' and '.join(lock)} locked" if lock else "") + f", tip {tip}"
                     for name, (relative, lock, tip) in harness.URDF_ARMS.items())


def robots_section(rows: list, timings: dict) -> list:
    """Section 5: every shipped robot."""
    labels = list(dict.fromkeys(label for per_robot in timings.values() for label in per_robot))
    first, others = (labels[0], labels[1:]) if labels else ("O3-native", [])
    parts = ["## 5. Every shipped robot and the URDF arms", "",
             ("One row per description file in `derive/robots/`. Derive: the sum of the robot's stage times in one "
              "in-process `derive.app.generate([path])`, and the wall time of `python -m derive path --out TMP` in "
              "a fresh interpreter (imports included). Operations per call as printed after CSE (`stages.counts`; a "
              "subtraction or negation counts as an addition), beside the multiplications of a textbook recursion traced "
              "in CasADi SX, constants folded (benchmarks/casadi_peer.py). C per call: medians as in section 1 "
              f"({REPS} interleaved repetitions of ~{REP_MS:.0f} ms over a pool of {POOL_SIZE} random inputs), "
              "NAME_inverse_dynamics and NAME_mass_matrix (each robot's generated C its own translation unit, the same "
              "flags) against the CasADi peer's generated C (NAME_casadi_rnea, its own translation unit, the same flags, "
              "the same runtime parameter vector, timed in the same process and interleaved repetitions) and "
              "Pinocchio's C++ rnea and crba on the same robot, built from the same description "
              "(`tests/reference.py::pinocchio_model`, parameters from `random_chain_parameters`; the robots with "
              "published inertial data have only g and friction as parameters). Generated C and CasADi's C are both "
              "compared with Pinocchio on the whole "
              f"pool first (rnea plus friction, crba mirrored) and a robot is not timed if they differ by more than "
              f"{ROBOT_TOLERANCE:.0e} relative to max(1, |Pinocchio|). The SCARA's row uses its own random parameters "
              f"and pool, not those of section 1. "
              "The rows marked (URDF) are real arms read from URDF files of example-robot-data (a dev extra; "
              "skipped with a note where it is missing), derived at bench time into build/bench/urdf/ (not "
              "generated/) by `derive.app.derive_all([urdf], urdf={name, lock})` in process (derive: the sum "
              "of its stages) and by `python -m derive URDF --name NAME [--lock JOINT]` in a fresh interpreter: "
              f"{_urdf_text()}. Their Pinocchio peer is `pinocchio.buildModelFromUrdf` of the same file (the Panda's "
              "`buildReducedModel` with the fingers at 0; its joints RX, RY, RZ as the parser makes them), their "
              "CasADi peer the same textbook recursion traced from `derive.algorithms.placement.chain` of the URDF's chain; "
              "inertia is the URDF's, baked into the generated code; g = 9.81, friction and armature random in "
              "[0.01, 0.5] (Pinocchio's model.armature), checked and timed as the other rows. "
              f"C columns: {harness.FLAG_TEXT[first]}."), "",
             *robots_table(rows, timings, first), ""]
    for label in others:
        parts += [f"The same at {harness.FLAG_TEXT[label]}:", "", *robots_timing_table(rows, timings, label), ""]
    parts += [*robots_summary(rows, timings, first),
              "Checked before timing (largest difference relative to max(1, |Pinocchio|)):", "",
              *robots_checks(rows, timings), ""]
    return parts


def report(info: dict, c: dict, py: dict, k: dict, robots: tuple, timed: dict, notes: list) -> str:
    """The whole markdown report; `timed` holds the generated code as it was when the run started,
    `robots` the rows of section 5 (counts.robot_row) and their C timings (run_robots)."""
    rows, timings = robots
    fresh = {**{rel: text for row in rows for rel, text in row["files"].items()}, **k["files"]}
    stale = [rel for rel, text in timed.items() if rel in fresh and fresh[rel] != text]
    if stale:
        notes.append(f"the timed generated/{', generated/'.join(stale)} differ from what a fresh derivation gives "
                     "(stale, or regenerated during the run): the timings are for the files as they were at the "
                     "start, the counts for the fresh derivation")
    parts = [*header_section(info), "## Headline", "", *headline(c, py, k), *derivatives_headline(timings, rows, k),
             *regressor_headline(timings, rows), *urdf_headline(timings, rows), "",
             *c_section(c),
             *python_section(py, c), *counts_section(k), "## 4. Derivation time of the SCARA", "",
             *derivation_table(k), "", *robots_section(rows, timings), *derivatives_section(rows, timings, k),
             *forward_dynamics_section(timings),
             *regressor_section(rows, timings), *peers_section(k), *gauss_section(k)]
    if notes:
        parts += ["## Notes", "", *(f"- {n}" for n in dict.fromkeys(notes)), ""]
    return "\n".join(parts)


def main() -> int:
    """Run everything and write RESULTS.md."""
    t0 = time.perf_counter()
    notes: list[str] = []
    timed = harness.all_generated_code(notes)
    tools = ensure_toolchain()
    info = machine(tools)
    print("Deriving the URDF arms (example-robot-data) into build/bench/urdf/", flush=True)
    arms = harness.urdf_arms(notes)
    for arm in arms.values():
        timed.update(arm.code())
        print(f"  derived {arm.name} (URDF): {arm.seconds:.1f} s in process", flush=True)
    print("C benchmark (generated C vs Pinocchio C++)", flush=True)
    c, binaries = run_c(tools, timed, notes, {name: arm.robot for name, arm in arms.items()})
    print("C benchmark of every shipped robot (inverse dynamics vs rnea, mass matrix vs crba, derivatives vs "
          "computeRNEADerivatives, computeABADerivatives and CasADi's Jacobian, regressor vs "
          "computeJointTorqueRegressor)", flush=True)
    robot_timings = run_robots(binaries, timed, notes, arms)
    print("Python benchmark (generated numpy vs pinocchio.rnea loop vs numeric recursion)", flush=True)
    py = bench_python.run(timed["python/scara.py"])
    print("Operation counts and derivation time", flush=True)
    k = counts.table()
    rows = []
    for name in harness.robot_names():
        rows.append(counts.robot_row(name, k))
        print(f"  derived {name}: {rows[-1]['derive_seconds']:.1f} s in process, {rows[-1]['cli_seconds']:.1f} s "
              "as python -m derive", flush=True)
    for arm in arms.values():
        rows.append(counts.urdf_row(arm))
        print(f"  derived {arm.name} (URDF): {rows[-1]['cli_seconds']:.1f} s as python -m derive", flush=True)
    print("Peers (CasADi) and the scaling table of synthetic chains", flush=True)
    k["peers"] = peer_counts(notes)
    k["peer_derivatives"] = peer_derivative_counts()
    for name, (mul, derivative_mul) in urdf_peer_counts(arms).items():
        k["peers"][name], k["peer_derivatives"][name] = mul, derivative_mul
    k["robot_mul"] = {r["name"]: (r.get("inverse_dynamics") or {}).get("mul", "—") for r in rows}
    for r in rows:
        r["casadi"] = k["peers"].get(r["name"])
    if os.environ.get("BENCH_SCALING"):
        scaling.write(SCALING_SIZES)
    k["scaling"] = SCALING.read_text().splitlines() if SCALING.exists() else None
    print("Gauss's rotations against the plain ones (PUMA 560)", flush=True)
    k["gauss"] = gauss_variant.lines("puma560", gauss_variant.measure("puma560"))
    text = report(info, c, py, k, (rows, robot_timings), timed, notes)
    RESULTS.write_text(text)
    print(text)
    print(f"wrote {RESULTS.relative_to(harness.ROOT)} in {time.perf_counter() - t0:.0f} s")
    refused = sorted(name for name, per_flag in robot_timings.items() if any(r.get("refused") for r in per_flag.values()))
    if refused:
        print(f"make bench: generated C and Pinocchio disagree on {', '.join(refused)}: not timed", file=sys.stderr)
        return 1
    # a URDF arm that was derived must have been checked and timed (a shipped robot may be left out with a note)
    untimed = sorted(name for name in arms if len(robot_timings.get(name, {})) != len(binaries))
    if untimed:
        print(f"make bench: the URDF arms {', '.join(untimed)} were derived but not timed (see the notes)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
