"""The stages in order, for one robot and for many: read (derive.readers) -> kinematics, inverse
kinematics (a registered family), closed-form dynamics (small robots) -> a paper plug-in's results
-> the catalogue's functions lowered to programs (derive.lowering) -> a typed Derivation -> each
backend's render model and templates (derive.backends) -> files, plus the plug-in's own outputs.
Each stage is timed. Writing the files is derive.output's transaction.
"""
from __future__ import annotations

import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from derive import backends, plugins
from derive.algorithms.axes import classify
from derive.algorithms.closed_forms import short_forms
from derive.algorithms.customized import customizable_chain
from derive.algorithms.dynamics import closed_form_energies, derive_dynamics
from derive.algorithms.kinematics import arm_matrix, link_transforms
from derive.algorithms.listing import inverse_dynamics_listing, mass_matrix_listing, program_listing
from derive.algorithms.numeric_ik import numeric_inverse_kinematics
from derive.algorithms.placement import is_right_angled
from derive.algorithms.regressor import robot_base_parameters
from derive.ir import Derivation, Description, Listing, operation_count
from derive.lowering import cheapest_forward_dynamics, cse_program, expanded_pays, function_specs, grouped_inverse_dynamics
from derive.model import ModelError
from derive.output import MANIFEST, Run
from derive.readers import ROBOTS, read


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

    def merge(self, other: Stages) -> None:
        """Take in another run's times, counts and notes (a robot derived in a worker process), in
        its order, printing its stage lines as `run` would have where the other run did not."""
        for (robot, name), elapsed in other.times.items():
            self.times[(robot, name)] = elapsed
            if self.verbose and not other.verbose:
                print(f"  {name:<24} {elapsed:6.2f} s", flush=True)
        self.counts.update(other.counts)
        self.notes.extend(other.notes)


CLOSED_FORM_JOINTS = 4  # expanded closed forms (for the document) up to this many joints
EXPANDED_ARM_JOINTS = 6  # the expanded arm matrix (for the document) of right-angled chains up to this many joints


def arm_matrix_pays(robot) -> bool:
    """Whether the expanded arm matrix T = A_n^0 is derived (and printed in the document): where the
    expanded code paths run anyway (`specs.expanded_pays`), and on right-angled chains of up to
    EXPANDED_ARM_JOINTS joints (the PUMA's takes 1 s). Calibrated twists and offsets make every entry
    of the product a sum that doubles with each joint (a 7-joint calibrated arm: 18 s for T alone,
    and the document's recombination of it did not finish in 300 s); the generated code never needs
    it, the customized recursion evaluates the product link by link. A tree (a TOML file with
    `parent` fields) has no single arm matrix."""
    if robot.is_tree:
        return False
    if expanded_pays(robot):
        return True
    chain = customizable_chain(robot)
    return robot.is_dh and chain is not None and robot.n <= EXPANDED_ARM_JOINTS and is_right_angled(chain)


@dataclass(frozen=True)
class Derived:
    """What the stages before printing make of one description: the Derivation the backends print,
    and the paper plug-in with its results (None without a paper), which writes its own files."""

    derivation: Derivation
    paper: Any = None
    results: Any = None


def derive_description(description: Description, stages: Stages) -> Derived:
    """Every stage up to printing for one robot description: kinematics, inverse kinematics, the
    closed forms the document prints, a paper's results, and each generated function lowered."""
    robot = description.robot
    paper = plugins.paper(description.paper) if description.paper else None
    serial = not robot.is_tree  # a tree has its dynamics only (derive.algorithms.tree), none of the chain's extras
    if not serial:
        stages.notes.append(tree_summary(robot))
    free = description.free_joint
    geometry = stages.run("classify axes", classify, robot, free) if serial else None
    if geometry is not None:
        stages.notes.append(f"{robot.name}: " + (f"closed-form family {description.inverse_kinematics} (named by "
                                                  f"the description)" if description.inverse_kinematics else
                                                  geometry.summary()))
    named = description.inverse_kinematics or (geometry.family if geometry is not None else None)
    family = plugins.inverse_kinematics(named) if named else None
    expanded_arm = arm_matrix_pays(robot)
    if expanded_arm:
        stages.run("forward kinematics", arm_matrix, robot)
    ik = stages.run("inverse kinematics", family.derive, robot, free) if family else None
    dynamics = None
    if (robot.n <= CLOSED_FORM_JOINTS and expanded_arm) or paper:
        dynamics = stages.run("newton-euler + M, c, g", derive_dynamics, robot)
    results = paper.derive(robot, dynamics, ik, stages) if paper else None
    specs = stages.run("function specs", function_specs, robot)
    programs = stages.run("cse", lambda: [cse_program(s, robot) for s in specs])
    if serial:
        programs = cheapest_forward_dynamics(programs, robot)  # or the templates' Cholesky, where cheaper
        programs += stages.run("grouped parameters", grouped_inverse_dynamics, robot)
    # an internal program is printed as <name>_kernel (static in C, private in Python): counted under that name
    stages.counts.update({f"{robot.name}_{p.spec.name}{'_kernel' if p.spec.internal else ''}": operation_count(p)
                          for p in programs})
    chain = customizable_chain(robot) if serial else None
    coriolis, potential = stages.run("coriolis, energies", closed_form_energies, robot, dynamics) if dynamics else (None, None)
    derivation = Derivation(
        robot, description.title, programs, tuple(description.assumptions), family.program(robot, ik) if family else None,
        ik, dynamics, paper.supplement(robot, dynamics, results) if paper else None, expanded_arm,
        Path(description.source).name, link_transforms(robot) if serial else (),
        arm_matrix(robot) if expanded_arm else None,
        coriolis, potential, robot_base_parameters(robot) if chain is not None else None, description.repairs,
        stages.run("listing", inverse_dynamics_listing, chain, robot) if chain is not None else None,
        None if dynamics or not serial else stages.run("short closed forms", short_forms, robot, programs),
        geometry.summary() if geometry is not None else "",
        stages.run("mass matrix listing", mass_matrix_listing, chain, robot) if chain is not None else None,
        _forward_listing(programs, robot) if dynamics else None,
        numeric_inverse_kinematics(robot) if serial else None)
    return Derived(derivation, paper, results)


def tree_summary(robot) -> str:
    """The summary's line of a tree: its base, joints and vector lengths (nq of q, nv of qd, qdd, tau)."""
    base = "floating base (Pinocchio's free-flyer: q = [x, y, z, qx, qy, qz, qw, joints], unit quaternion)" \
        if robot.floating else "fixed base"
    return f"{robot.name}: kinematic tree of {robot.n} joints on a {base}: nq = {robot.nq}, nv = {robot.nv}"


def _forward_listing(programs: list, robot) -> Listing | None:
    # the forward dynamics' kernel (LTDL, articulated body or M^-1 (tau - h)) as the document lists it
    # beside the closed forms; None where the templates' Cholesky was cheaper
    kernel = next((p for p in programs if p.spec.name == "forward_dynamics"), None)
    return program_listing(kernel, robot) if kernel is not None else None


def derive_robot(description: Description, stages: Stages, targets=backends.BACKENDS) -> dict:
    """Every generated file for one robot description, as {relative path: text}: each backend of
    `targets` renders its templates, then a paper plug-in adds its own outputs."""
    derived = derive_description(description, stages)
    derivation, paper, results, robot = derived.derivation, derived.paper, derived.results, description.robot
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


def derive_one(path, urdf: dict | None = None, verbose: bool = False) -> tuple:
    """(description's name, source, reader report, files, Stages) of one description file: the
    unit of work of derive_all, run in a worker process when there are several files. What the
    reader repaired is a warning on stderr, and a line of the summary."""
    stages = Stages(verbose)
    stages.robot = Path(path).stem
    description = stages.run("read description", read, path, urdf)
    name = description.robot.name
    report = reader_report(description)
    for repair in description.repairs:  # a warning, whether or not the stages are printed
        print(f"warning: {path}: {repair.message}", file=sys.stderr, flush=True)
    stages.notes.extend(report_lines(name, report))
    files = derive_robot(description, stages)
    return name, (Path(path).name, description.sha256), report, files, stages


def _workers(paths: list) -> int:
    # one process per core, at most one per robot; one robot (or one core) derives in process, so
    # that its stage lines stream as they finish
    return min(len(paths), len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)


def _derived(paths: list, urdf: dict | None, verbose: bool):
    # derive_one of each path, in the paths' order (whatever order the workers finish in): the
    # output and the messages do not depend on the scheduling. A worker's error is raised here,
    # for its file, after the files before it are reported
    workers = _workers(paths)
    if workers <= 1:
        for path in paths:
            if verbose:
                print(f"{Path(path).name}", flush=True)
            yield derive_one(path, urdf, verbose)
        return
    with ProcessPoolExecutor(workers) as pool:
        futures = [pool.submit(derive_one, path, urdf) for path in paths]
        try:
            for path, future in zip(paths, futures):
                if verbose:
                    print(f"{Path(path).name}", flush=True)
                yield future.result()
        finally:  # an error (or a caller that stops early) need not wait for the robots not started
            for future in futures:
                future.cancel()


def derive_all(paths=None, verbose: bool = True, urdf: dict | None = None) -> tuple:
    """(Run, Stages) for the given description files (default: every shipped robot); `urdf` holds
    the options of URDF files (see `read_description`). Several files are derived in parallel,
    one process per core; the result is the same as one after the other."""
    run = Run({}, set(), not paths)
    paths = list(paths or shipped_robots())
    stages = Stages(verbose)
    owner: dict[str, str] = {}
    for path, (name, source, report, files, robot_stages) in zip(paths, _derived(paths, urdf, verbose)):
        stages.merge(robot_stages)
        run.sources[name], run.reports[name] = source, report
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
    [the links lumped into it]} and "repairs" [each Repair as a record], each key only when it is
    not empty (so a DH robot's record stays as it was)."""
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
