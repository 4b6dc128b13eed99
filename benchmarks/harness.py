"""The C benchmark's harness, shared by `run.py` (make bench) and tests/test_benchmark_harness.py.

It finds the toolchain (g++, gcc, Eigen, Pinocchio's headers in the `pin` wheel's cmeel prefix),
reads which optional functions the generated SCARA header declares, builds `scara_bench` (a
snapshot of every shipped robot's generated C, bench_generated.c for the SCARA and one instance of
bench_robot.c per robot as C99, bench_pinocchio.cpp as C++17 once, all with one set of flags; each
object is reused while its sources, flags and compilers are unchanged), writes the model and input
files that it reads, and runs it in its check or timing mode, for the SCARA's full set of functions
or for any robot's inverse dynamics, mass matrix and (where its header declares them) inverse and
forward dynamics derivatives and base regressor (`robot=`).
"""
from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
HERE = ROOT / "benchmarks"
BUILD = ROOT / "build" / "bench"
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT))  # derive, from this checkout (as an editable install gives it)

# Both sides get the same flags; NDEBUG as in any release build (Eigen's and Pinocchio's asserts off).
FLAG_SETS = {"O3-native": ["-O3", "-march=native", "-DNDEBUG"], "O2": ["-O2", "-DNDEBUG"]}
FLAG_TEXT = {"O3-native": "-O3 -march=native", "O2": "-O2"}
# Pinocchio's own compile definitions (its CMake target pinocchio::pinocchio_headers).
PINOCCHIO_DEFINES = ["-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
                     "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", "-DBOOST_FUSION_INVOKE_MAX_ARITY=12"]
# Optional generated functions: the header declares all the names of one feature, or it is skipped.
FEATURES = {
    "float": ("scara_inverse_dynamics_f",),
    "grouped": ("scara_grouped_parameters", "scara_inverse_dynamics_grouped"),
}


class ToolchainMissing(RuntimeError):
    """A compiler or a header set the C++ benchmark needs is not installed."""


class Disagreement(RuntimeError):
    """The generated C and Pinocchio disagree on the pool: nothing was timed. `result` holds the
    checks (each with its error and tolerance)."""

    def __init__(self, message: str, result: dict):
        super().__init__(message)
        self.result = result


@dataclass(frozen=True)
class Toolchain:
    """Compilers and include folders of the C/C++ benchmark."""

    cc: str
    cxx: str
    pinocchio: Path  # include folder of Pinocchio and boost (the cmeel prefix)
    eigen: Path

    def versions(self) -> dict:
        """First line of `--version` of each compiler."""
        return {name: _run([path, "--version"]).stdout.splitlines()[0] for name, path in (("cc", self.cc), ("cxx", self.cxx))}


def cmeel_prefix() -> Path:
    """The prefix where the `pin` wheel (through cmeel) installs Pinocchio's and boost's C++ headers."""
    import cmeel

    return Path(cmeel.__file__).resolve().parent.parent / "cmeel.prefix"


def eigen_include() -> Path | None:
    """Eigen's include folder: PyPI's cmeel-eigen in the virtualenv, else Debian's libeigen3-dev."""
    for folder in (cmeel_prefix() / "include" / "eigen3", Path("/usr/include/eigen3"), Path("/usr/local/include/eigen3")):
        if (folder / "Eigen" / "Core").exists():
            return folder
    return None


def eigen_version(folder: Path) -> str:
    """Eigen's version from its Macros.h."""
    text = (folder / "Eigen" / "src" / "Core" / "util" / "Macros.h").read_text()
    parts = [re.search(rf"#define EIGEN_{k}_VERSION (\d+)", text) for k in ("WORLD", "MAJOR", "MINOR")]
    return ".".join(m.group(1) for m in parts if m)


def toolchain(cc: str = "gcc", cxx: str = "g++") -> Toolchain:
    """The compilers and includes, or ToolchainMissing naming what is absent and where it comes from."""
    missing = [name for name in (cc, cxx) if shutil.which(name) is None]
    eigen = eigen_include()
    if eigen is None:
        missing.append("Eigen (PyPI cmeel-eigen, in the dev extras; or Debian libeigen3-dev)")
    if not (cmeel_prefix() / "include" / "pinocchio").exists():
        missing.append("Pinocchio headers (PyPI pin)")
    cc_path, cxx_path = shutil.which(cc), shutil.which(cxx)
    if missing or cc_path is None or cxx_path is None or eigen is None:
        raise ToolchainMissing("missing: " + ", ".join(missing))
    return Toolchain(cc_path, cxx_path, cmeel_prefix() / "include", eigen)


def generated_code(robot: str = "scara") -> dict:
    """{path under generated/: text} of the robot's generated C and Python, as they are now: the
    benchmarks build and import this snapshot, so what is timed is what the report names."""
    return {rel: (ROOT / "generated" / rel).read_text() for rel in (f"c/{robot}.h", f"c/{robot}.c", f"python/{robot}.py")}


def robot_names() -> list:
    """The shipped robots: the stems of derive/robots/*.toml, sorted."""
    from derive.app import shipped_robots

    return [path.stem for path in shipped_robots()]


def all_generated_code(notes: list | None = None) -> dict:
    """generated_code() of every shipped robot whose generated files exist (the SCARA's must), merged;
    a robot without them gets a note and is left out."""
    code = {}
    for name in robot_names():
        try:
            code.update(generated_code(name))
        except FileNotFoundError as missing:
            if name == "scara":
                raise
            if notes is not None:
                notes.append(f"{name}: no generated code ({missing.filename}): not benchmarked")
    return code


def snapshot_robots(code: dict) -> list:
    """The robots whose C (header and source) are in the snapshot `code`, sorted."""
    return sorted(rel[2:-2] for rel in code if rel.startswith("c/") and rel.endswith(".h")
                  and f"c/{rel[2:-2]}.c" in code)


def declared_features(header: str) -> dict:
    """{feature: True/False}: whether the generated header text declares every function of the feature."""
    return {name: all(re.search(rf"\b{f}\s*\(", header) for f in functions) for name, functions in FEATURES.items()}


def _config_header(folder: Path, features: dict) -> None:
    lines = ["/* Written by benchmarks/harness.py from generated/c/scara.h. */"]
    lines += [f"#define BENCH_HAVE_{name.upper()} {int(on)}" for name, on in sorted(features.items())]
    (folder / "bench_config.h").write_text("\n".join(lines) + "\n")


def _run(command: list, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([str(c) for c in command], check=False, cwd=cwd, capture_output=True, text=True)


def _c_command(tools: Toolchain, flags: list, folder: Path, source: Path, target: Path | None = None) -> list:
    # folder holds bench_config.h and the snapshot of the generated C
    return [tools.cc, "-std=c99", *flags, "-I", folder, "-I", HERE, "-c", source,
            "-o", target or folder / (source.stem + ".o")]


def usable_features(tools: Toolchain, flags: list, folder: Path, notes: list) -> dict:
    """The features the snapshot's header declares and whose functions compile with the signatures
    bench_generated.c assumes; each one dropped (not declared, or a signature mismatch) gets a note."""
    features = declared_features((folder / "scara.h").read_text())
    for name in FEATURES:
        if not features[name]:
            notes.append(f"{name} variant not in generated/c/scara.h: skipped")
    for name in [n for n, on in features.items() if on]:
        _config_header(folder, {n: n == name for n in FEATURES})
        probe = _run(_c_command(tools, flags, folder, HERE / "bench_generated.c", folder / "probe.o"))
        if probe.returncode != 0:
            features[name] = False
            notes.append(f"{name} variant declared but does not compile with the assumed signature: skipped "
                         f"({probe.stderr.strip().splitlines()[0] if probe.stderr.strip() else 'no message'})")
    _config_header(folder, features)
    return features


@functools.cache
def _versions(tools: Toolchain) -> tuple:
    return tuple(sorted(tools.versions().items()))


def _object_key(tools: Toolchain, command: list, inputs: list) -> str:
    # everything an object depends on: its command (flags, defines, include folders), the compilers'
    # versions and the text of its sources and headers
    digest = hashlib.sha256(repr(([str(c) for c in command], _versions(tools))).encode())
    for source in inputs:
        digest.update(str(source).encode() + b"\0" + (source.read_bytes() if source.exists() else b"(missing)"))
    return digest.hexdigest()


def _compile(tools: Toolchain, command: list, inputs: list, target: Path) -> tuple:
    """(ran, CompletedProcess or None): run `command` unless `target` was built by the same command
    from the same inputs (its .key file)."""
    stamp = target.with_suffix(".key")
    key = _object_key(tools, command, inputs)
    if target.exists() and stamp.exists() and stamp.read_text() == key:
        return False, None
    stamp.unlink(missing_ok=True)
    done = _run(command)
    if done.returncode == 0:
        stamp.write_text(key)
    return True, done


def _pinocchio_headers(tools: Toolchain) -> list:
    # stand-ins for the installed Pinocchio and Eigen: their version headers
    return [tools.pinocchio / "pinocchio" / "config.hpp", tools.eigen / "Eigen" / "src" / "Core" / "util" / "Macros.h"]


def _registry(folder: Path, robots: list) -> Path:
    """bench_robots.c: the `bench_robots` table of bench_robot.h over `robots`."""
    lines = ["/* Written by benchmarks/harness.py: the robots built into scara_bench. */", '#include "bench_robot.h"', ""]
    lines += [f"extern const BenchRobot bench_robot_{name};" for name in robots]
    lines += ["", "const BenchRobot *const bench_robots[] = {", *(f"    &bench_robot_{name}," for name in robots),
              "    0};"]
    path = folder / "bench_robots.c"
    text = "\n".join(lines) + "\n"
    if not path.exists() or path.read_text() != text:
        path.write_text(text)
    return path


def _snapshot(folder: Path, code: dict) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for rel, text in code.items():
        if not rel.startswith("c/"):
            continue
        target = folder / rel[2:]
        if not target.exists() or target.read_text() != text:
            target.write_text(text)


# The CasADi peers of each robot (casadi_peer.py): {kind: (entry point suffix, the -D of its work size)}
CASADI_PEERS = {"rnea": ("casadi_rnea", "BENCH_CASADI_W"),
                "rnea_derivatives": ("casadi_rnea_derivatives", "BENCH_CASADI_DERIVATIVES_W"),
                "aba": ("casadi_aba", "BENCH_CASADI_ABA_W"),
                "aba_derivatives": ("casadi_aba_derivatives", "BENCH_CASADI_ABA_DERIVATIVES_W")}


def casadi_sources(robots: list, notes: list, descriptions: dict | None = None) -> dict:
    """{robot: {kind: (C source, work vector size)}} of the CasADi peers (casadi_peer.py) of each
    robot, traced from its description: "rnea" (the textbook recursion) and "rnea_derivatives" (its
    Jacobian in q and qd), "aba" (the textbook articulated-body algorithm) and "aba_derivatives" (its
    Jacobian in q, qd and tau); empty, with a note, when casadi is not installed. `descriptions`:
    {name: derive.model.Robot} of robots that are not shipped (the URDF arms, `urdf_arms`); the
    others are read from derive/robots/NAME.toml."""
    try:
        import casadi_peer
    except ImportError:
        notes.append("casadi is not installed (dev extras): no CasADi peer in the C benchmark")
        return {}
    from derive.readers.toml import ROBOTS, load

    out = {}
    for name in robots:
        robot = (descriptions or {}).get(name) or load(ROBOTS / f"{name}.toml").robot
        rnea = casadi_peer.textbook_rnea(robot)
        aba = casadi_peer.textbook_aba(robot)
        functions = {"rnea": rnea, "rnea_derivatives": casadi_peer.textbook_rnea_derivatives(robot, rnea),
                     "aba": aba, "aba_derivatives": casadi_peer.textbook_aba_derivatives(robot, aba)}
        out[name] = {kind: (casadi_peer.generated_c(f), int(f.sz_w())) for kind, f in functions.items()}
    return out


# The generated derivatives the per-robot mode times when the robot's header declares both
# (bench_robot.c is compiled with -DBENCH_DERIVATIVES=1 then).
DERIVATIVES = ("inverse_dynamics_derivatives", "forward_dynamics_derivatives")


def declares_derivatives(header: str, robot: str) -> bool:
    """Whether the generated header text declares NAME_inverse_dynamics_derivatives and
    NAME_forward_dynamics_derivatives."""
    return all(re.search(rf"\b{robot}_{f}\s*\(", header) for f in DERIVATIVES)


# The base regressor the per-robot mode times when the robot's header declares both (bench_robot.c is
# compiled with -DBENCH_REGRESSOR=1 then): NAME_regressor (nq x NB) and NAME_base_parameters.
REGRESSOR = ("regressor", "base_parameters")


def declares_regressor(header: str, robot: str) -> bool:
    """Whether the generated header text declares NAME_regressor and NAME_base_parameters."""
    return all(re.search(rf"\b{robot}_{f}\s*\(", header) for f in REGRESSOR)


def base_parameter_count(header: str, prefix: str) -> int | None:
    """<PREFIX>_NB of the generated header (the base parameters, the columns of NAME_regressor), or
    None where it has none."""
    found = re.search(rf"#define {prefix.upper()}_NB (\d+)", header)
    return int(found.group(1)) if found else None


def build(tools: Toolchain, label: str, flags: list, notes: list, code: dict | None = None,
          casadi: dict | None = None) -> tuple:
    """Compile and link scara_bench for one flag set under build/bench/LABEL from `code` (default:
    generated/ now, every shipped robot); returns (binary, features). Each object built from the
    same sources, flags and compilers is reused; a robot whose generated C does not compile with
    bench_robot.c gets a note and is left out of the per-robot mode (`built_robots`). `casadi`
    (casadi_sources) adds each robot's CasADi peer, compiled with the same flags."""
    folder = BUILD / label
    code = code or all_generated_code(notes)
    _snapshot(folder, code)
    features = usable_features(tools, flags, folder, notes)
    robots = snapshot_robots(code)
    cxx = [tools.cxx, "-std=c++17", *flags, *PINOCCHIO_DEFINES, "-I", folder, "-I", HERE,
           "-isystem", tools.pinocchio, "-isystem", tools.eigen, "-c", HERE / "bench_pinocchio.cpp",
           "-o", folder / "bench_pinocchio.o"]
    # {(robot or None, object): (command, inputs, target)}; the C++ translation unit first: it is the long one
    jobs = {
        (None, "bench_pinocchio"): (
            cxx, [HERE / "bench_pinocchio.cpp", HERE / "bench_generated.h", HERE / "bench_robot.h",
                  folder / "bench_config.h", folder / "scara.h", *_pinocchio_headers(tools)],
            folder / "bench_pinocchio.o"),
        (None, "bench_generated"): (
            _c_command(tools, flags, folder, HERE / "bench_generated.c"),
            [HERE / "bench_generated.c", HERE / "bench_generated.h", folder / "bench_config.h", folder / "scara.h"],
            folder / "bench_generated.o"),
    }
    casadi = {name: peers for name, peers in (casadi or {}).items() if name in robots}
    peer_objects = []
    for name, peers in casadi.items():
        for kind, (source, _) in peers.items():
            stem = f"{name}_{CASADI_PEERS[kind][0]}"
            path = folder / f"{stem}.c"
            if not path.exists() or path.read_text() != source:
                path.write_text(source)
            jobs[name, stem] = (_c_command(tools, flags, folder, path), [path], folder / f"{stem}.o")
            peer_objects.append((name, folder / f"{stem}.o"))
    for name in robots:
        jobs[name, name] = (_c_command(tools, flags, folder, folder / f"{name}.c"),
                            [folder / f"{name}.c", folder / f"{name}.h"], folder / f"{name}.o")
        peer = [f"-D{CASADI_PEERS[kind][1]}={w}" for kind, (_, w) in casadi.get(name, {}).items()]
        if declares_derivatives((folder / f"{name}.h").read_text(), name):
            peer.append("-DBENCH_DERIVATIVES=1")
        else:
            notes.append(f"{name}: generated/c/{name}.h does not declare {' and '.join(f'{name}_{f}' for f in DERIVATIVES)}:"
                         " its derivatives are not benchmarked")
        if f"int {name}_mass_matrix_inverse(" in (folder / f"{name}.h").read_text():
            peer.append("-DBENCH_FORWARD=1")
        if declares_regressor((folder / f"{name}.h").read_text(), name):
            peer.append("-DBENCH_REGRESSOR=1")
        else:
            notes.append(f"{name}: generated/c/{name}.h does not declare {' and '.join(f'{name}_{f}' for f in REGRESSOR)}:"
                         " its regressor is not benchmarked")
        jobs[name, f"bench_robot_{name}"] = (
            [tools.cc, "-std=c99", *flags, f"-DBENCH_ROBOT={name}", f"-DBENCH_ROBOT_UPPER={name.upper()}",
             f'-DBENCH_HEADER="{name}.h"', *peer, "-I", folder, "-I", HERE, "-c", HERE / "bench_robot.c",
             "-o", folder / f"bench_robot_{name}.o"],
            [HERE / "bench_robot.c", HERE / "bench_robot.h", folder / f"{name}.h"], folder / f"bench_robot_{name}.o")
    with ThreadPoolExecutor(max_workers=max(1, os.cpu_count() or 1)) as pool:
        futures = {job: pool.submit(_compile, tools, *args) for job, args in jobs.items()}
        results = {job: f.result() for job, f in futures.items()}
    for (robot, _), (_, done) in results.items():
        if done is None or done.returncode == 0:
            continue
        if robot is None or robot == "scara":  # the SCARA's full benchmark needs them
            raise RuntimeError(f"build failed: {' '.join(map(str, done.args))}\n{done.stderr[-4000:]}")
        if robot in robots:
            robots.remove(robot)
            first = done.stderr.strip().splitlines()[0] if done.stderr.strip() else "no message"
            notes.append(f"{robot}: its generated C does not build for the benchmark ({first}): not benchmarked")
    registry = _registry(folder, robots)
    _, done = _compile(tools, _c_command(tools, flags, folder, registry), [registry, HERE / "bench_robot.h"],
                       folder / "bench_robots.o")
    if done is not None and done.returncode != 0:
        raise RuntimeError(f"build failed: {' '.join(map(str, done.args))}\n{done.stderr[-4000:]}")
    objects = [folder / "bench_pinocchio.o", folder / "bench_generated.o", folder / "bench_robots.o",
               *(folder / f"{name}.o" for name in robots), *(folder / f"bench_robot_{name}.o" for name in robots),
               *(path for name, path in peer_objects if name in robots)]
    binary = folder / "scara_bench"
    link = [tools.cxx, *flags, *objects, "-lm", "-o", binary]
    stamp = folder / "scara_bench.key"
    key = _object_key(tools, link, objects)
    if not (binary.exists() and stamp.exists() and stamp.read_text() == key):
        stamp.unlink(missing_ok=True)
        done = _run(link)
        if done.returncode != 0:
            raise RuntimeError(f"link failed:\n{done.stderr[-4000:]}")
        stamp.write_text(key)
    return binary, features


def built_robots(binary: Path) -> dict:
    """{name: (nq, np)} of the robots scara_bench's per-robot mode knows (`--robots`)."""
    done = _run([binary, "--robots"])
    if done.returncode != 0:
        raise RuntimeError(f"{binary} --robots failed: {done.stderr}")
    return {name: (int(nq), int(np_)) for name, nq, np_ in (line.split() for line in done.stdout.splitlines())}


def build_all(tools: Toolchain, flag_sets: dict, notes: list, code: dict, descriptions: dict | None = None) -> dict:
    """{label: (binary, features)} for every flag set, built side by side (one C++ compile per core),
    each robot with its CasADi peer where casadi is installed (`descriptions`: as casadi_sources)."""
    casadi = casadi_sources(snapshot_robots(code), notes, descriptions)
    with ThreadPoolExecutor(max_workers=len(flag_sets)) as pool:
        jobs = {label: pool.submit(build, tools, label, flags, notes, code, casadi) for label, flags in flag_sets.items()}
        return {label: job.result() for label, job in jobs.items()}


# ---------------------------------------------------------------------------------------------
# the robot and the inputs, as files for scara_bench
# ---------------------------------------------------------------------------------------------


def robot_and_parameters(seed: int = 5):
    """(robot, p, model, data, chain): the SCARA with physically valid random parameters (contract
    order), the Pinocchio model of tests/reference.py built from its DH rows, and its NumericChain."""
    import reference

    from derive.padhy1992.scara import scara

    robot = scara()
    p = reference.random_parameters(np.random.default_rng(seed))
    model, data = reference.pinocchio_model(robot, p)
    return robot, p, model, data, reference.numeric_chain(robot, p)


def shipped_robot(name: str, seed: int = 5):
    """(robot, p, model, data, chain) for the shipped robot derive/robots/NAME.toml: random values of
    its symbolic parameters (tests/reference.py::random_chain_parameters; a robot with numeric
    inertial data has only a few, e.g. g and friction), the Pinocchio model built from the same
    description (tests/reference.py::pinocchio_model), and its NumericChain."""
    import reference

    from derive.readers.toml import ROBOTS, load

    robot = load(ROBOTS / f"{name}.toml").robot
    p = reference.random_chain_parameters(np.random.default_rng(seed), robot)
    model, data = reference.pinocchio_model(robot, p)
    return robot, p, model, data, reference.numeric_chain(robot, p)


# The URDF arms of the per-robot mode, from example-robot-data (a dev extra): {name: (path under its
# robots/, joints held at 0, the tip link: the default tip of derive.readers.urdf, the generated code's
# kinematics frame, and the model file's tool frame)}. The Panda's fingers are locked, its hand
# lumped into panda_link7, as tests/urdf_robots.py derives it.
# The URDF arms' derive times are medians of this many in-process runs (as counts.RUNS).
DERIVE_RUNS = 3

URDF_ARMS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", (), "wrist_3_link"),
    "panda": ("panda_description/urdf/panda.urdf", ("panda_finger_joint1", "panda_finger_joint2"), "panda_link7"),
}


@dataclass(frozen=True)
class UrdfArm:
    """One URDF arm derived at bench time: its file, locked joints, tip link, description, generated
    files ({relative path: text}: c/NAME.c, c/NAME.h, python/NAME.py, latex/NAME.tex), operation
    counts of its functions (`stages.counts`), the seconds of its derivation's stages and the wall
    time of the in-process derive_all (each the median of DERIVE_RUNS runs)."""

    name: str
    path: Path
    lock: tuple
    tip: str
    description: object
    files: dict
    counts: dict
    stage_seconds: float
    seconds: float

    @property
    def robot(self):
        """The derive.model.Robot of the chain."""
        return self.description.robot  # type: ignore[attr-defined]

    def code(self) -> dict:
        """Its C and Python, keyed as generated_code() keys a shipped robot's."""
        return {rel: text for rel, text in self.files.items() if rel.startswith(("c/", "python/"))}


def urdf_file(relative: str) -> Path | None:
    """example-robot-data's robots/RELATIVE, or None where the wheel (or the file) is missing."""
    from importlib import metadata

    try:
        root = metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots")
    except metadata.PackageNotFoundError:
        return None
    path = Path(str(root)) / relative
    return path if path.is_file() else None


def derive_urdf_arm(name: str, out: Path | None = None) -> UrdfArm:
    """Derive the URDF arm `name` of URDF_ARMS in process (derive.app.derive_all, as a user's
    file) and write its files under `out` (default: build/bench/urdf/NAME); FileNotFoundError where
    example-robot-data is missing."""
    from derive.app import derive_all
    from derive.readers.urdf import load_urdf

    relative, lock, tip = URDF_ARMS[name]
    path = urdf_file(relative)
    if path is None:
        raise FileNotFoundError(f"example-robot-data's {relative}")
    walls, sums = [], []
    for _ in range(DERIVE_RUNS):  # the median of several: one run on a shared machine can be twice another
        t0 = time.perf_counter()
        run, stages = derive_all([path], verbose=False, urdf={"name": name, "lock": list(lock)})
        walls.append(time.perf_counter() - t0)
        # the stage times of this robot (keyed by the URDF's robot name, the stage name), or of the run
        sums.append(sum([t for k, t in stages.times.items() if isinstance(k, tuple)] or list(stages.times.values())))
    seconds = statistics.median(walls)
    files = dict(run.outputs[name])
    folder = out or BUILD / "urdf" / name
    for rel, text in files.items():
        (folder / rel).parent.mkdir(parents=True, exist_ok=True)
        (folder / rel).write_text(text)
    description = load_urdf(path, name=name, lock=list(lock))
    counts = {k: v for k, v in stages.counts.items() if k.startswith(f"{name}_")}
    return UrdfArm(name, path, tuple(lock), tip, description, files, counts, statistics.median(sums), seconds)


def urdf_arms(notes: list, names=tuple(URDF_ARMS)) -> dict:
    """{name: UrdfArm} of the URDF arms, derived now into build/bench/urdf/; where
    example-robot-data is missing, empty with a note (their rows are skipped, the bench goes on)."""
    arms = {}
    for name in names:
        try:
            arms[name] = derive_urdf_arm(name)
        except FileNotFoundError as missing:
            notes.append(f"{name} (URDF): {missing} is not installed (example-robot-data, a dev extra): not benchmarked")
    return arms


def urdf_robot(arm: UrdfArm, seed: int = 5):
    """(robot, p, model, data, chain) for a URDF arm: g = 9.81 and random friction and armature
    (fv, fc, Ia of each joint in [0.01, 0.5]; the inertia is the URDF's, baked into the generated
    code), Pinocchio's model of the same file (pinocchio.buildModelFromUrdf, reduced with the locked
    joints at 0 as tests/urdf_robots.py::pinocchio_reference builds it) with that armature and
    gravity, and the per-joint friction and armature as `chain.links` (fv, fc, Ia), as
    NumericChain gives them for a shipped robot."""
    import pinocchio as pin

    robot = arm.robot
    rng = np.random.default_rng(seed)
    p = {name: 9.81 if name == "g" else float(rng.uniform(0.01, 0.5)) for name in robot.parameter_names}
    model = pin.buildModelFromUrdf(str(arm.path))
    if arm.lock:
        model = pin.buildReducedModel(model, [model.getJointId(j) for j in arm.lock], pin.neutral(model))
    if model.nq != robot.n or model.nv != robot.n:
        raise ValueError(f"{arm.name}: Pinocchio's model has nq {model.nq}, nv {model.nv}; the chain {robot.n} joints")
    links = [SimpleNamespace(fv=p[f"fv{i}"], fc=p[f"fc{i}"], Ia=p[f"Ia{i}"]) for i in range(1, robot.n + 1)]
    model.armature = np.array([link.Ia for link in links])
    model.gravity.linear = np.array([0.0, 0.0, -p["g"]])
    return robot, p, model, model.createData(), SimpleNamespace(links=links)


def parameter_order(header: str, prefix: str) -> list:
    """The parameter vector's entries in the order of the generated header's <PREFIX>_P_<NAME>
    macros (upper-case names), checked against <PREFIX>_NP."""
    upper = prefix.upper()
    count = re.search(rf"#define {upper}_NP (\d+)", header)
    indices = {int(k): name for name, k in re.findall(rf"#define {upper}_P_(\w+) (\d+)", header)}
    if count is None or sorted(indices) != list(range(int(count.group(1)))):
        raise ValueError(f"{prefix}.h: the {upper}_P_* macros do not number 0 .. {upper}_NP - 1")
    return [indices[k] for k in range(len(indices))]


def parameter_vector(robot, p: dict, header: str) -> list:
    """p in the generated C's order: the robot's parameter_names, checked against the header's macros."""
    names = list(robot.parameter_names)
    order = parameter_order(header, robot.name)
    if [n.upper() for n in names] != order:
        raise ValueError(f"{robot.name}: generated/c/{robot.name}.h orders the parameters {order}, the description "
                         f"{[n.upper() for n in names]} (stale generated code?)")
    return [float(p[n]) for n in names]


def _joint_line(model, j: int) -> str:
    kind = model.joints[j].shortname().removeprefix("JointModel")
    axis = getattr(model.joints[j].extract(), "axis", np.zeros(3))
    m = model.jointPlacements[j]
    values = [*axis, *m.rotation.reshape(-1), *m.translation]
    return f"joint {kind} {model.parents[j]} " + " ".join(f"{v:.17g}" for v in values)


def _body_line(inertia) -> str:
    i = inertia.inertia
    values = [inertia.mass, *inertia.lever, i[0, 0], i[0, 1], i[0, 2], i[1, 1], i[1, 2], i[2, 2]]
    return "body " + " ".join(f"{v:.17g}" for v in values)


def write_model(path: Path, model, p, chain, tool: str = "tool") -> Path:
    """Serialise the Pinocchio model (joints, bodies, tool frame: the frame named `tool`, armature,
    gravity), the friction the generated code adds (fv, fc of each link of the NumericChain `chain`)
    and the parameter vector (a dict in the SCARA's PARAM_NAMES order, or the list of
    parameter_vector) into the text format bench_pinocchio.cpp reads."""
    if isinstance(p, dict):
        from derive.padhy1992.scara import PARAM_NAMES

        p = [float(p[name]) for name in PARAM_NAMES]
    if not model.existFrame(tool):
        raise ValueError(f"the Pinocchio model has no frame {tool!r}")
    frame = model.frames[model.getFrameId(tool)]
    lines = ["# scara_bench model: written by benchmarks/harness.py from a Pinocchio model"]
    for j in range(1, model.njoints):
        lines += [_joint_line(model, j), _body_line(model.inertias[j])]
    lines.append(f"tool {frame.parentJoint} " + " ".join(
        f"{v:.17g}" for v in [*frame.placement.rotation.reshape(-1), *frame.placement.translation]))
    lines.append("armature " + " ".join(f"{v:.17g}" for v in model.armature))
    lines.append("friction " + " ".join(f"{v:.17g}" for link in chain.links for v in (link.fv, link.fc)))
    lines.append("gravity " + " ".join(f"{v:.17g}" for v in model.gravity.linear))
    lines.append("params " + " ".join(f"{v:.17g}" for v in p))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


def random_inputs(rng: np.random.Generator, n: int) -> dict:
    """n random rows of q (angles in [-pi, pi], d3 in [0, 0.3] m), qd, qdd and joint forces tau."""
    q = rng.uniform(-math.pi, math.pi, (n, 4))
    q[:, 2] = rng.uniform(0.0, 0.3, n)
    return {"q": q, "qd": rng.uniform(-2.0, 2.0, (n, 4)), "qdd": rng.uniform(-5.0, 5.0, (n, 4)),
            "tau": rng.uniform(-20.0, 20.0, (n, 4))}


def random_robot_inputs(robot, rng: np.random.Generator, n: int) -> dict:
    """n random rows for any robot: revolute q in [-pi, pi], prismatic q in [0, 0.3] m; qd, qdd and
    tau as in random_inputs."""
    from derive.model import PRISMATIC

    q = rng.uniform(-math.pi, math.pi, (n, robot.n))
    for j, link in enumerate(robot.links):
        if link.joint == PRISMATIC:
            q[:, j] = rng.uniform(0.0, 0.3, n)
    shape = (n, robot.n)
    return {"q": q, "qd": rng.uniform(-2.0, 2.0, shape), "qdd": rng.uniform(-5.0, 5.0, shape),
            "tau": rng.uniform(-20.0, 20.0, shape)}


def write_pool(path: Path, inputs: dict) -> Path:
    """One line per row: q, qd, qdd, tau."""
    rows = np.hstack([inputs[k] for k in ("q", "qd", "qdd", "tau")])
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(" ".join(f"{v:.17g}" for v in row) + "\n" for row in rows))
    return path


def _robot_args(robot: str | None) -> list:
    return [] if robot is None else ["--robot", robot]


def run_check(binary: Path, model: Path, pool: Path, robot: str | None = None) -> dict:
    """scara_bench --check: {result name: array (rows, values)} of both sides; with `robot`, the
    per-robot mode (gen.inverse_dynamics, gen.mass_matrix, pin.rnea, pin.crba, the derivatives'
    gen.inverse_dynamics_derivatives, gen.forward_dynamics_derivatives, pin.rnea_derivatives,
    pin.aba_derivatives, the regressors' gen.regressor (Y, nq x NB row-major), gen.base_parameters
    (one row), gen.regressor_tau (Y base), pin.joint_torque_regressor (nq x 10 nq row-major),
    pin.regressor_tau (it times the model's dynamic parameters, plus friction and armature), and the
    CasADi peers' casadi.rnea, casadi.rnea_derivatives)."""
    done = _run([binary, *_robot_args(robot), model, pool, "--check"])
    if done.returncode != 0:
        raise RuntimeError(f"{binary} --check failed: {done.stderr}")
    rows: dict[str, dict[int, list[float]]] = {}
    for line in done.stdout.splitlines():
        name, index, *values = line.split()
        rows.setdefault(name, {})[int(index)] = [float(v) for v in values]
    return {name: np.array([r[i] for i in sorted(r)]) for name, r in rows.items()}


def run_timing(binary: Path, model: Path, pool: Path, reps: int, ms: float, robot: str | None = None) -> dict:
    """scara_bench --time: the in-process check and the per-call medians, as a dict (with `robot`,
    the per-robot mode); RuntimeError, and nothing timed, if the two sides disagree."""
    done = _run([binary, *_robot_args(robot), model, pool, "--time", reps, ms])
    if done.returncode not in (0, 3):
        raise RuntimeError(f"{binary} --time failed ({done.returncode}): {done.stderr}")
    result = json.loads(done.stdout)
    if not result["checked"]:
        bad = {k: v for k, v in result["checks"].items() if v["error"] > v["tolerance"]}
        raise Disagreement(f"generated C and Pinocchio disagree{f' on {robot}' if robot else ''}, nothing timed: {bad}",
                           result)
    return result
