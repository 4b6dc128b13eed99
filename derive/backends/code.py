"""The parts of the C and Python render models they share: the parameter macros' names, the
assumptions' parameter sets, the physical checks of the parameter vector, the base parameters'
names, the inverse kinematics' steps and the joint vector in words, each printed by the backend's
own printer.
"""
from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TypedDict

import sympy as sp

from derive import naming
from derive.algorithms.articulated import METHOD_WORDS
from derive.algorithms.regressor import robot_base_parameters
from derive.backends.c.printer import CPrinter
from derive.backends.python.printer import NumpyPrinter
from derive.backends.render import wrapped
from derive.ir import Derivation, InverseKinematicsProgram, NumericInverseKinematics, Program
from derive.model import REVOLUTE, Robot


def macro(prefix: str, name: str) -> str:
    return f"{prefix.upper()}_P_{name.upper()}"


def assignments(program: Program, printer, index) -> list:
    lines = []
    for out, entries in program.outputs:
        for k, e in enumerate(entries):
            lines.append((out.name, index(out, k), printer.doprint(e)))
    return lines


def ik_model(robot: Robot, ik: InverseKinematicsProgram, printer_for: Callable, pose: str, parameter_line: Callable) -> dict:
    """Render model of the inverse kinematics in one language: each step printed, by symbol name.
    `pose` formats the k-th pose entry, `parameter_line` the statement that reads a parameter."""
    if ik.branches:
        return all_solutions_model(robot, ik, printer_for, parameter_line)
    names = {s: pose.format(k) for k, s in enumerate(ik.pose)}
    names[ik.elbow] = "s_elbow"
    names.update({s: s.name for s, _ in ik.steps})
    names.update({p: p.name for p in ik.parameters})
    printer = printer_for(names)
    return {
        "family": ik.family,
        "params": [parameter_line(p) for p in ik.parameters],
        "steps": {s.name: printer.doprint(e) for s, e in (*ik.steps, *ik.extras)},
        "reach": [printer.doprint(b) for b in ik.reach],
        "joints": [q.name for q in robot.q],
    }


def all_solutions_model(robot: Robot, ik: InverseKinematicsProgram, printer_for: Callable,
                        parameter_line: Callable) -> dict:
    """Render model of a closed form with every branch (inverse_kinematics_all): the pose entries
    (name, row, column) that the code reads into locals, the steps before the first choice, and per
    branch (outermost first) its radicand, scale, root, sign and steps, each (name, printed value);
    `joints` the joint values' names, `solutions` how many branches there are."""
    symbols = [*ik.pose, *ik.parameters, *((ik.free,) if ik.free is not None else ()), *(s for s, _ in ik.steps),
               *(s for b in ik.branches for s in (b.root, b.sign, *(t for t, _ in b.steps)))]
    printer = printer_for({s: s.name for s in symbols})
    used = set().union(*(e.free_symbols for _, e in ik.steps),
                       *(e.free_symbols for b in ik.branches for _, e in b.steps),
                       *(b.radicand.free_symbols | b.scale.free_symbols for b in ik.branches))

    def printed(steps):
        return [(s.name, printer.doprint(e)) for s, e in steps]

    return {
        "family": ik.family,
        "params": [parameter_line(p) for p in ik.parameters],
        "pose": [(s.name, k // 4, k % 4) for k, s in enumerate(ik.pose) if s in used],
        "prelude": printed(ik.steps),
        "branches": [{"radicand": printer.doprint(b.radicand), "scale": printer.doprint(b.scale),
                      "root": b.root.name, "sign": b.sign.name, "steps": printed(b.steps)} for b in ik.branches],
        "joints": [q.name for q in ik.joints],
        "revolute": [link.joint == REVOLUTE for link in robot.links],
        "solutions": ik.solutions,
        # the free joint's number (1-based; 0: none), whose value is the argument `free`
        "free": ik.joints.index(ik.free) + 1 if ik.free is not None else 0,
        # the solution's slot: branch i's bit, the outermost most significant
        "slot": " + ".join(f"{2 ** (len(ik.branches) - 1 - i)} * b{i}" for i in range(len(ik.branches))),
    }


@dataclass(frozen=True)
class NumericModel:
    """The numeric inverse kinematics (derive.ir.NumericInverseKinematics) as both templates place
    it: the damped system's order and form, `clamps` (joint index, lower, upper) printed for each
    joint with a range, `wraps` the revolute joints without one, `lower`/`upper` every joint's
    bound as a Python list (inf where it has none), `ranges`, the ranges in words, and the restart
    points: `restarts` (joint index, lower, width, step) printed for each joint they are drawn for,
    `restart_lower`/`restart_width`/`restart_step` as Python lists (width 0 where a joint keeps
    the seed's value)."""

    size: int
    task_space: bool
    clamps: tuple
    wraps: tuple
    lower: str
    upper: str
    ranges: str
    restarts: tuple
    restart_lower: str
    restart_width: str
    restart_step: str


def numeric_model(numeric: NumericInverseKinematics) -> NumericModel:
    """The render model of the numeric inverse kinematics (floats printed as Python's repr, which C reads as the same double)."""
    limited = [(k, limits) for k, limits in enumerate(numeric.limits) if limits is not None]

    def bounds(side, infinite):
        return "[" + ", ".join(repr(limits[side]) if limits is not None else infinite for limits in numeric.limits) + "]"

    ranges = (" of the description (" + ", ".join(f"q{k + 1}" for k, _ in limited) + ")" if limited
              else " (the description gives none)")
    return NumericModel(
        size=numeric.size, task_space=numeric.task_space,
        clamps=tuple((k, repr(lo), repr(hi)) for k, (lo, hi) in limited),
        wraps=tuple(k for k, (revolute, limits) in enumerate(zip(numeric.revolute, numeric.limits))
                    if revolute and limits is None),
        lower=bounds(0, "-numpy.inf"), upper=bounds(1, "numpy.inf"), ranges=ranges,
        restarts=tuple((k, repr(drawn[0]), repr(drawn[1]), repr(step))
                       for k, (drawn, step) in enumerate(zip(numeric.restart_ranges, numeric.restart_steps))
                       if drawn is not None),
        restart_lower=_listed(drawn[0] if drawn else 0.0 for drawn in numeric.restart_ranges),
        restart_width=_listed(drawn[1] if drawn else 0.0 for drawn in numeric.restart_ranges),
        restart_step=_listed(numeric.restart_steps))


def _listed(values) -> str:
    # a Python list of floats, each as its repr (the same double when C or Python reads it back)
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"


def base_parameter_names(robot: Robot, programs) -> dict:
    # NB and the base parameters' names, where the base regressor is generated

    if not any(p.spec.name == "base_parameters" for p in programs):
        return {"nb": 0, "base_names": [], "base_lines": []}
    base = robot_base_parameters(robot)
    assert base is not None  # the base_parameters program exists only when it does
    names = base.names
    return {"nb": len(names), "base_names": list(names), "base_lines": wrapped(", ".join(names) + ".", 88)}


def check_names(backend, robot: Robot, assumptions) -> None:
    # the last gate before text: every name a description (or the model API) put in the robot is an
    # identifier of this backend, whichever reader built it
    backend.check_identifier(robot.name, f"robot {robot.name!r}")
    names = [p.name for p in robot.parameters]
    for name in names:
        backend.check_identifier(name, f"robot {robot.name!r}: parameter")
    for a in assumptions:
        for name in [a["name"], *a["c_args"]]:
            backend.check_identifier(name, f"robot {robot.name!r}: assumption {a['name']!r}")
    if backend.folds_case:
        naming.check_case_clashes(names, f"robot {robot.name!r}: parameters")


def nonnegative_parameters(robot: Robot) -> list:
    """(link, parameter) for every friction or armature entry that is a parameter."""
    names = set(robot.parameters)
    return [(i, v) for i, link in enumerate(robot.links, start=1) for v in (link.fv, link.fc, link.Ia) if v in names]


def inertial_checks(robot: Robot) -> list:
    """Per link whose mass and inertia are parameters: its number and the parameter indices of
    m, Ixx, Ixy, Ixz, Iyy, Iyz, Izz (for the generated check_parameters)."""
    index = {p: k for k, p in enumerate(robot.parameters)}
    checks = []
    for i, link in enumerate(robot.links, start=1):
        entries = (link.m, *link.inertia)
        if all(e in index for e in entries):
            checks.append({"link": i, "names": [e.name for e in entries], "indices": [index[e] for e in entries],
                           "macros": [macro(robot.name, e.name) for e in entries]})
    return checks


def assumption_models(robot: Robot, assumptions: Iterable) -> list[AssumptionModel]:
    """Per named parameter set (derive.ir.Assumption): the generated function's name,
    arguments, defaults and every parameter's value, printed for C and Python."""
    out = []
    for a in assumptions:
        values = {p: a.values.get(p, p if p in a.arguments else sp.S.Zero) for p in robot.parameters}
        c_printer = CPrinter({s: s.name for s in a.arguments}, robot.name)
        py_printer = NumpyPrinter({s: s.name for s in a.arguments})
        out.append(AssumptionModel(**{
            "name": f"{a.name}_params",
            # free text, escaped for where it lands: a C comment (the header) and a Python docstring
            "doc_lines": wrapped(naming.c_comment(a.doc)),
            "py_doc_lines": wrapped(naming.python_docstring(a.doc)),
            "c_args": [s.name for s in a.arguments],
            # an argument no value uses (a C parameter -Wextra would call unused)
            "c_unused": [s.name for s in a.arguments
                         if not any(s in sp.sympify(v).free_symbols for v in values.values())],
            "py_args": [s.name + (f"={float(a.defaults[s.name])!r}" if s.name in a.defaults else "")
                        for s in a.arguments],
            "c_entries": [(macro(robot.name, p.name), c_printer.doprint(values[p])) for p in robot.parameters],
            "py_values": [(p.name, py_printer.doprint(values[p])) for p in robot.parameters],
        }))
    return out


def joints_doc(robot: Robot) -> str:
    """The joint vector in words, e.g. 'q1 (revolute, theta1 = q1), ..., q3 (prismatic, d3 = -q3)';
    for joints from a URDF, their names there: 'q1 (revolute joint shoulder_pan_joint, moves
    shoulder_link), ...', and the frames the kinematics are of. Free text: escape it per backend."""
    words = []
    for i, link in enumerate(robot.links, start=1):
        kind, slot = ("revolute", "theta") if link.joint != "P" else ("prismatic", "d")
        if link.is_dh:
            words.append(f"q{i} ({kind}, {slot}{i} = {sp.sstr(link.joint_slot)})")
        else:
            words.append(f"q{i} ({kind} joint {link.origin.name}, moves {link.origin.frame})")
    frames = f". Kinematics: frame {robot.tool_frame} in frame {robot.base_frame}" if robot.tool_frame else ""
    return ", ".join(words) + frames


def floating_base_doc(robot: Robot) -> str:
    """A floating base's conventions in words (Pinocchio's free-flyer), '' on a fixed base. Free
    text: escape it per backend."""
    if not robot.floating:
        return ""
    n = robot.n
    return (f"Floating base (Pinocchio's free-flyer, JointModelFreeFlyer): the configuration q has NQ = 7 + {n} "
            f"= {robot.nq} entries [x, y, z, qx, qy, qz, qw, joint positions]: the base frame's origin in the world "
            "(m), then its orientation in the world as a quaternion in (qx, qy, qz, qw) order, w last, as "
            "Pinocchio and Eigen store it. The quaternion must be unit: the caller normalises it; nothing "
            "checks or normalises it, and one off unit length gives wrong results. The velocity qd (Pinocchio's "
            f"v), the acceleration qdd (a) and the generalized forces tau have NV = 6 + {n} = {robot.nv} entries "
            "[linear velocity of the base origin, angular velocity, joint velocities], the base's both in the base "
            "frame (Pinocchio's LOCAL convention; qdd the derivative of these base-frame coordinates), and the "
            "base's generalized force is the wrench [force, moment about the base origin] in the base frame. "
            "M is NV x NV. Derivatives with respect to q are along q's tangent space (NV directions, the base's "
            "a displacement and a rotation vector in the base frame), as Pinocchio's computeRNEADerivatives. "
            f"Gravity is (0, 0, -g) in the world. The joints below are q[7:] and qd[6:].")


class AssumptionModel(TypedDict):
    """One named parameter set, printed for C and Python (see `assumption_models`)."""

    name: str
    doc_lines: list
    py_doc_lines: list
    c_args: list
    c_unused: list
    py_args: list
    c_entries: list
    py_values: list


@dataclass(frozen=True)
class ForwardDynamics:
    """How the templates' hand-written forward_dynamics, mass_matrix_inverse and
    forward_dynamics_derivatives compute: each wraps its generated kernel (checking its pivots
    before it writes) where one was kept, else factors the generated M by Cholesky; `method` and
    `inverse_method`, `derivatives_method` say how, in words, for the header and the docstrings.
    `parents` is a tree's parent of each velocity entry (-1: none; `velocity_parents`): its M is
    zero but where one entry is an ancestor of the other, so the C factors M = L^T L from the
    leaves up without fill-in (Featherstone's LTL); () for a chain (a dense Cholesky)."""

    method: str
    inverse_method: str
    derivatives_method: str
    kernel: bool
    inverse: bool
    derivatives: bool
    parents: tuple = ()

    @property
    def ancestors(self) -> tuple:
        """(start, flat): each velocity entry's ancestors, nearest first, as one flat list, entry k's
        at flat[start[k]:start[k + 1]] (a table the C reads without chasing parents); flat is (0,),
        never read, when no entry has an ancestor (C has no empty arrays)."""
        start, flat = [0], []
        for k in range(len(self.parents)):
            i = self.parents[k]
            while i >= 0:
                flat.append(i)
                i = self.parents[i]
            start.append(len(flat))
        return tuple(start), tuple(flat) or (0,)

    @property
    def cholesky(self) -> bool:
        """Whether some function still needs the templates' Cholesky factorization."""
        return not (self.kernel and self.inverse and self.derivatives)


def velocity_parents(robot) -> tuple:
    """A tree's parent of each of its NV velocity entries, -1 for none: a floating base's six
    directions each on the previous one, a joint on its link's parent joint (on the base's last
    direction for a link on the base); () for a serial chain."""
    if not robot.is_tree:
        return ()
    k = robot.nv - robot.n
    base = tuple(range(-1, k - 1))
    return base + tuple(k + p if p >= 0 else k - 1 for p in (robot.parents or tuple(range(-1, robot.n - 1))))


def forward_dynamics_model(programs, parents: tuple = ()) -> ForwardDynamics:
    """The ForwardDynamics of a robot's lowered programs (see derive.lowering.cheapest_forward_dynamics);
    `parents`: velocity_parents of a tree."""
    kernels = {p.spec.name: p for p in programs if p.spec.internal}

    def method(name, otherwise="cholesky"):
        return METHOD_WORDS[kernels[name].method if name in kernels else otherwise]
    return ForwardDynamics(method("forward_dynamics"), method("mass_matrix_inverse", "cholesky_inverse"),
                           method("forward_dynamics_derivatives", "cholesky_derivatives"),
                           "forward_dynamics" in kernels, "mass_matrix_inverse" in kernels,
                           "forward_dynamics_derivatives" in kernels, tuple(parents))


@dataclass(frozen=True)
class CodeModel:
    """What the C and the Python render models share, built once by `code_model`: the robot's
    prefix, the vector sizes (`nq` the configuration's, `nv` the velocity's, `velocity` the name of
    the latter's dimension: "NQ" unless they differ), a floating base's conventions in words
    (`conventions`, escaped; empty on a fixed base), a tree's named frames (`nf`, `frame_names` as
    the source spells them), the base parameters' names, the assumptions' parameter sets, the joint
    vector in words (escaped for the backend), the physical checks of the parameter vector,
    whether the derivatives are generated, how forward dynamics is computed (`forward`) and the
    numeric inverse kinematics of a serial chain (`numeric`)."""

    prefix: str
    nq: int
    nv: int
    velocity: str
    nf: int
    frame_names: list
    conventions: list
    ng: int
    nb: int
    base_names: list
    base_lines: list
    assumptions: list
    joints: list
    checks: list
    nonnegative: list
    nonnegative_names: list
    derivatives: bool
    forward: ForwardDynamics
    numeric: NumericModel | None = None

    def fields(self) -> dict:
        """The model's fields by name, as the templates see them."""
        return dict(vars(self))


def code_model(derivation: Derivation, backend, escape: Callable[[str], str]) -> CodeModel:
    """The shared part of a code backend's render model; `backend` checks the names (its reserved
    words), `escape` makes free text safe where it lands (a C comment, a Python docstring)."""
    robot, programs = derivation.robot, derivation.programs
    assumptions = assumption_models(robot, derivation.assumptions)
    check_names(backend, robot, assumptions)
    return CodeModel(
        prefix=robot.name, nq=robot.nq, nv=robot.nv, velocity="NQ" if robot.nv == robot.nq else "NV",
        conventions=wrapped(escape(floating_base_doc(robot))) if robot.floating else [],
        nf=len(robot.frames), frame_names=[name for name, _, _ in robot.frames],
        ng=next((len(p.spec.vector_symbols) for p in programs if p.spec.vector != "p"), 0),
        **base_parameter_names(robot, programs), assumptions=assumptions,
        joints=wrapped(escape("Joint vector: " + joints_doc(robot) + ".")), checks=inertial_checks(robot),
        nonnegative=[(i, macro(robot.name, v.name)) for i, v in nonnegative_parameters(robot)],
        nonnegative_names=[(i, v.name) for i, v in nonnegative_parameters(robot)],
        derivatives=any(p.spec.name == "inverse_dynamics_derivatives" for p in programs),
        forward=forward_dynamics_model(programs, velocity_parents(robot)),
        numeric=numeric_model(derivation.numeric_ik) if derivation.numeric_ik is not None else None)
