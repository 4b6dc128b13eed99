"""The whole derivation for one robot, stage by stage, and the files it produces under generated/.

model -> kinematics, inverse kinematics (a registered family), dynamics -> a paper plug-in's results
-> specs lowered to programs -> each declared backend's render model and templates -> files, plus
the plug-in's own outputs. Each stage is timed. `write_tree` puts a run's files into an output folder
without losing anyone's data: MANIFEST.json there records, per robot, the SHA-256 of every file
the tool wrote, and only files it still recognises by that record are replaced or removed.
"""
from __future__ import annotations

import difflib
import hashlib
import json
import os
import secrets
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from derive import backends, plugins, render
from derive.customized import customizable_chain
from derive.description import ROBOTS, Description, load
from derive.dynamics import derive_dynamics
from derive.inverse_kinematics import InverseKinematicsProgram
from derive.kinematics import arm_matrix
from derive.model import ModelError, Robot
from derive.placement import is_right_angled
from derive.specs import cse_program, expanded_pays, function_specs, grouped_inverse_dynamics, operation_count


@dataclass
class Stages:
    """Runs named stages, recording (and optionally printing) each one's wall time; `counts` holds
    the operation count of each generated function, `notes` the lines plug-ins report (a paper's
    errata)."""

    verbose: bool = True
    times: dict = field(default_factory=dict)
    counts: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    robot: str = ""

    def run(self, name, fn, *args):
        """Run fn(*args) as the stage `name` of the current robot; returns its result."""
        t0 = time.perf_counter()
        result = fn(*args)
        self.times[(self.robot, name)] = elapsed = time.perf_counter() - t0
        if self.verbose:
            print(f"  {name:<24} {elapsed:6.2f} s", flush=True)
        return result


CLOSED_FORM_JOINTS = 4  # expanded closed forms (for the document) up to this many joints
EXPANDED_ARM_JOINTS = 6  # the expanded arm matrix (for the document) of right-angled chains up to this many joints


def arm_matrix_pays(robot) -> bool:
    """Whether the expanded arm matrix T = A_n^0 is derived (and printed in the document): where the
    expanded code paths run anyway (`specs.expanded_pays`), and on right-angled chains of up to
    EXPANDED_ARM_JOINTS joints (the PUMA's takes 1 s). Calibrated twists and offsets make every entry
    of the product a sum that doubles with each joint (a 7-joint calibrated arm: 18 s for T alone,
    and the document's recombination of it did not finish in 300 s); the generated code never needs
    it, the customized recursion evaluates the product link by link."""
    if expanded_pays(robot):
        return True
    chain = customizable_chain(robot)
    return robot.is_dh and chain is not None and robot.n <= EXPANDED_ARM_JOINTS and is_right_angled(chain)


@dataclass(frozen=True)
class Derivation:
    """Everything derived for one robot that a backend may print: the lowered programs of every
    generated function, the inverse kinematics (`closed_ik` its closed form, `ik` its program), the
    assumptions' parameter sets, the closed-form dynamics (small robots), a plug-in's supplement
    of the document and whether the arm matrix was expanded (`arm_matrix_pays`; the document prints
    it, or else the table of generated functions)."""

    robot: Robot
    title: str
    programs: list
    assumptions: list
    ik: InverseKinematicsProgram | None = None
    closed_ik: object = None
    dynamics: object = None
    supplement: object = None
    expanded_arm: bool = True
    source: str = ""  # the description file's name, for the document
    repairs: tuple = ()  # the reader's description.Repair records, for the document


def derive_robot(description: Description, stages: Stages, targets=backends.BACKENDS) -> dict:
    """Every generated file for one robot description, as {relative path: text}: each backend of
    `targets` renders its templates, then a paper plug-in adds its own outputs."""
    robot = description.robot
    paper = plugins.paper(description.paper) if description.paper else None
    family = plugins.inverse_kinematics(description.inverse_kinematics) if description.inverse_kinematics else None
    expanded_arm = arm_matrix_pays(robot)
    if expanded_arm:
        stages.run("forward kinematics", arm_matrix, robot)
    ik = stages.run("inverse kinematics", family.derive, robot) if family else None
    dynamics = None
    if (robot.n <= CLOSED_FORM_JOINTS and expanded_arm) or paper:
        dynamics = stages.run("newton-euler + M, c, g", derive_dynamics, robot)
    results = paper.derive(robot, dynamics, ik, stages) if paper else None
    specs = stages.run("function specs", function_specs, robot)
    programs = stages.run("cse", lambda: [cse_program(s, robot) for s in specs])
    programs += stages.run("grouped parameters", grouped_inverse_dynamics, robot)
    stages.counts.update({f"{robot.name}_{p.spec.name}": operation_count(p) for p in programs})
    derivation = Derivation(robot, description.title, programs, render.assumption_models(robot, description.assumptions),
                            family.program(robot, ik) if family else None, ik, dynamics,
                            paper.supplement(robot, dynamics, results) if paper else None, expanded_arm,
                            Path(description.source).name, description.repairs)
    files, models = {}, {}
    for backend in targets:
        models[backend.name] = stages.run(f"print {backend.name}", backend.render_model, derivation)
        files.update(backend.files(robot.name, models[backend.name]))
    if paper:
        files.update(paper.files(robot, results, files, models, stages))
        stages.notes.extend(paper.summary(results))
    return files


def shipped_robots() -> list:
    """The robot description files shipped in derive/robots/, by name."""
    return sorted(ROBOTS.glob("*.toml"))


@dataclass
class Run:
    """What one run derived, in memory: {robot: {relative path: text, or bytes for images}}, the
    names of the shipped robots among them, whether the run is of every shipped robot, and the
    description file each robot was read from."""

    outputs: dict
    shipped: set
    all_shipped: bool
    sources: dict = field(default_factory=dict)  # {robot: (description file name, its SHA-256)}
    reports: dict = field(default_factory=dict)  # {robot: reader_report}, for the manifest

    @property
    def files(self) -> dict:
        """Every produced file, of every robot of the run."""
        return {rel: content for files in self.outputs.values() for rel, content in files.items()}


def read_description(path, urdf: dict | None = None) -> Description:
    """A robot description file: TOML (derive.description) or, by its suffix, URDF (derive.urdf),
    which takes the options `urdf` ({name, base, tip, lock, strict, repair}, see
    derive.urdf.load_urdf)."""
    if Path(path).suffix.lower() == ".urdf":
        from derive.urdf import load_urdf

        return load_urdf(path, **(urdf or {}))
    given = sorted(k for k, v in (urdf or {}).items() if v)
    if given:
        raise ModelError(f"{path}: {', '.join('--' + k for k in given)} apply to URDF files only")
    return load(path)


def derive_all(paths=None, verbose: bool = True, urdf: dict | None = None) -> tuple:
    """(Run, Stages) for the given description files (default: every shipped robot); `urdf` holds
    the options of URDF files (see `read_description`)."""
    stages = Stages(verbose)
    run = Run({}, set(), not paths)
    owner: dict[str, str] = {}
    for path in paths or shipped_robots():
        stages.robot = Path(path).stem
        if verbose:
            print(f"{Path(path).name}", flush=True)
        description = stages.run("read description", read_description, path, urdf)
        name = description.robot.name
        run.sources[name] = (Path(path).name, description.sha256)
        run.reports[name] = reader_report(description)
        for repair in description.repairs:  # a warning, whether or not the stages are printed
            print(f"warning: {path}: {repair.message}", file=sys.stderr, flush=True)
        stages.notes.extend(report_lines(name, run.reports[name]))
        files = derive_robot(description, stages)
        for rel in files:
            if rel in owner or rel == MANIFEST:
                # two robots of one run would overwrite each other's file
                raise ModelError(f"{path}: robot {name!r} produces {rel}, as {owner.get(rel, 'the manifest')!r} does")
            owner[rel] = name
        run.outputs[name] = files
        if Path(path).resolve().parent == ROBOTS.resolve():
            run.shipped.add(name)
    return run, stages


def reader_report(description: Description) -> dict:
    """What the reader did beyond reading, for the manifest and the summary: "lumped" {moving link:
    [the links lumped into it]} and "repairs" [each description.Repair as a record], each key only
    when it is not empty (so a DH robot's record stays as it was)."""
    lumped = {link.origin.frame: list(link.origin.merged) for link in description.robot.links
              if link.origin is not None and link.origin.merged}
    report: dict = {"lumped": lumped} if lumped else {}
    if description.repairs:
        report["repairs"] = [repair.record() for repair in description.repairs]
    return report


def report_lines(robot: str, report: dict) -> list:
    """The summary's lines of a reader_report: every lumped link and every repair."""
    lines = [f"{robot}: link '{head}' carries (lumped): {', '.join(links)}" for head, links in
             report.get("lumped", {}).items()]
    return lines + [f"{robot}: link '{r['link']}' (into '{r['body']}'): {r['defect']}; {r['action']}"
                    for r in report.get("repairs", [])]


def generate(paths=None, verbose: bool = True) -> tuple:
    """All generated files for the given description files (default: every shipped robot), without
    MANIFEST.json (which depends on the output folder), and the Stages (times and operation
    counts, per robot)."""
    run, stages = derive_all(paths, verbose)
    return run.files, stages


# ---------------------------------------------------------------------------- the output folder

MANIFEST = "MANIFEST.json"


class OutputError(Exception):
    """The output folder cannot take a run's files without losing data that is not the tool's."""


@dataclass
class Plan:
    """What writing a run into `out` does: the files to (re)write ({relative path: bytes}), the stale
    files of the tool's own to remove, the stale ones kept because they were changed since, and
    `tree`, the folder's files afterwards (for --check)."""

    out: Path
    writes: dict
    removals: list
    kept: list
    tree: dict


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _bytes(content) -> bytes:
    return content if isinstance(content, bytes) else content.encode()


def _read(path: Path, strict: bool = True):
    # a file's bytes, None if there is none; where the tool is to write, a folder in its place (or
    # a file in place of its folder) is an error, elsewhere (`strict` false) as good as no file
    try:
        return path.read_bytes()
    except FileNotFoundError:
        return None
    except IsADirectoryError:
        if strict:
            raise OutputError(f"{path} is a folder, where the tool writes a file") from None
    except NotADirectoryError:
        if strict:
            raise OutputError(f"{path}: a file is in the way of its folder") from None
    return None


def read_manifest(out: Path, force: bool = False) -> tuple:
    """(records, known) of the tool's MANIFEST.json in `out`: records {robot: {"shipped", "tools",
    "files": {path: SHA-256}}} and known {path: SHA-256, or None for a path the tool listed without
    a hash (the format before hashes)}. ({}, {}) without a manifest; a MANIFEST.json that is not the
    tool's is an error, unless `force` (then it is overwritten)."""
    data = _read(out / MANIFEST)
    if data is None:
        return {}, {}
    try:
        manifest = json.loads(data)
        generator = manifest["generator"]
        ours = generator.startswith(("scara-derive", "python -m derive"))
    except (ValueError, TypeError, KeyError, AttributeError):
        ours = False
    if not ours:
        if force:
            return {}, {}
        raise OutputError(f"{out / MANIFEST} is not scara-derive's (it records what the tool wrote there): "
                          "move it away, choose another --out, or rerun with --force to overwrite it")
    if "robots" not in manifest:  # the format before hashes: a file list
        return {}, {rel: None for rel in manifest.get("files", [])}
    records = manifest["robots"]
    if not (isinstance(records, dict) and all(isinstance(r, dict) and isinstance(r.get("files"), dict)
                                              and isinstance(r.get("shipped"), bool) for r in records.values())):
        if force:
            return {}, {}
        raise OutputError(f"{out / MANIFEST} is damaged (it was edited): restore it, or rerun with --force to "
                          "overwrite it (stale files it recorded then stay)")
    return records, {rel: sha for record in records.values() for rel, sha in record["files"].items()}


def plan_tree(out: Path, run: Run, force: bool = False) -> Plan:
    """How `run` goes into `out`, decided before anything is written. The run replaces the records
    of its robots (and, when it is of every shipped robot, of every robot recorded as shipped);
    files recorded for them that it no longer produces are removed while their content is the
    recorded one. A produced file is written where there is none, or where the one there is the
    tool's own by the record; any other file in the way is an error (nothing is written), unless
    `force`. Other files, and other robots' records, stay as they are."""
    if out.exists() and not out.is_dir():
        raise OutputError(f"--out {out} is a file, not a folder")
    records, known = read_manifest(out, force)
    produced = {rel: _bytes(content) for rel, content in run.files.items()}
    current = {rel: _read(out / rel, strict=rel in produced) for rel in set(produced) | set(known)}

    def recognised(rel):
        return current[rel] is not None and rel in known and known[rel] in (None, _sha(current[rel]))

    writes = {rel: data for rel, data in produced.items() if current[rel] != data}
    foreign = sorted(rel for rel in writes if current[rel] is not None and not recognised(rel))
    if foreign and not force:
        raise OutputError(f"{len(foreign)} file(s) in {out} are not scara-derive's, or were changed since it wrote "
                          f"them: {', '.join(foreign[:8])}{', ...' if len(foreign) > 8 else ''}. Nothing was "
                          "written: move them away, choose another --out, or rerun with --force to overwrite them")
    covered = set(run.outputs) | ({r for r, rec in records.items() if rec["shipped"]} if run.all_shipped else set())
    stale = sorted({rel for r in covered & set(records) for rel in records[r]["files"]} - set(produced))
    removals = [rel for rel in stale if recognised(rel)]
    kept = [rel for rel in stale if current[rel] is not None and rel not in removals]
    new_records = {r: {**rec, "files": {rel: sha for rel, sha in rec["files"].items() if rel not in produced}}
                   for r, rec in records.items() if r not in covered}
    versions = render.tool_versions()
    new_records.update({r: {"shipped": r in run.shipped, "tools": versions, **_source(run, r),
                            "files": {rel: _sha(produced[rel]) for rel in sorted(files)}}
                        for r, files in run.outputs.items()})
    manifest = render.manifest(new_records).encode()
    if manifest != _read(out / MANIFEST):
        writes[MANIFEST] = manifest
    tree = {**_present(out, exclude=set(removals)), **run.files, MANIFEST: manifest.decode()}
    return Plan(out, writes, removals, kept, tree)


def _source(run: Run, robot: str) -> dict:
    # the description a robot's files were derived from, by name and SHA-256 of its bytes
    if robot not in run.sources:
        return {}
    name, sha = run.sources[robot]
    return {"source": name, "source_sha256": sha, **run.reports.get(robot, {})}


def _present(out: Path, exclude: set) -> dict:
    # the folder's files as they are (bytes), but for `exclude` and Python's caches, which are nobody's output
    if not out.is_dir():
        return {}
    paths = (p for p in out.rglob("*") if p.is_file() and "__pycache__" not in p.relative_to(out).parts)
    return {rel: p.read_bytes() for p in paths if (rel := p.relative_to(out).as_posix()) not in exclude}


def write_atomically(target: Path, data: bytes) -> None:
    """Write `data` to `target` through a temporary file in its folder and os.replace, so that the
    file is either the old or the new one, whatever happens."""
    target.parent.mkdir(parents=True, exist_ok=True)
    temporary = target.with_name(f".{target.name}.{secrets.token_hex(4)}.tmp")
    # O_EXCL: never reuse someone's file; mode 0o666 under the umask, as a plain open() would
    fd = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(temporary, target)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def write_tree(plan: Plan) -> None:
    """Carry out a Plan: the files, then the removals, the manifest last, so that an interrupted run
    leaves the old manifest, whose records still cover every file of the tool's that is left."""
    for rel in sorted(plan.writes.keys() - {MANIFEST}):
        write_atomically(plan.out / rel, plan.writes[rel])
    for rel in plan.removals:
        (plan.out / rel).unlink(missing_ok=True)
    if MANIFEST in plan.writes:
        write_atomically(plan.out / MANIFEST, plan.writes[MANIFEST])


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
