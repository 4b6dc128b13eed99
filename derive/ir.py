"""The typed hand-offs between the layers, a leaf of the package (it knows the model and nothing
above it):

- `Description`, `Assumption`: what a reader (derive.readers) makes of a robot file;
- `Argument`, `Output`, `FunctionSpec`: what a generated function takes and returns, and
  `Program`, the straight-line code it is lowered to (derive.lowering), with its operation count;
- `InverseKinematicsProgram`, `Branch`, `WrapAngle`: the steps of a closed-form inverse kinematics
  (`Decomposition`: one with every branch, as the document explains it); `NumericInverseKinematics`:
  what the templates' damped least-squares iteration needs to know of a chain;
- `NewtonEuler`, `Dynamics`, `InverseKinematics`, `BaseParameters`: closed forms the algorithms
  derive and the document prints; `Supplement`: a plug-in's sections of the document;
- `Derivation`: everything derived for one robot, which the backends only print.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import NamedTuple

import sympy as sp

from derive.model import Robot
from derive.model.inertia import NSL, about_origin, entries, tensor
from derive.simplification import operation_counts


@dataclass(frozen=True)
class Argument:
    """An input array: its name, the symbols of its entries in order, what it is, and its length
    as the C header writes it (`dims`: "NQ", the configuration's entries, or "NV", the velocity's,
    which differ on a floating base)."""

    name: str
    symbols: tuple
    doc: str
    dims: tuple = ("NQ",)


@dataclass(frozen=True)
class Output:
    """An output array: its name, its value (a matrix; a column for vectors; None where an
    algorithm's builder gives the entries, see derive.lowering.catalogue), what it is, and its
    dimensions as the C header writes them (`dims`: ints or "NQ", "NV", "NF", "NB", "NG"; () for one number
    per sample, such as an energy). `shape` (rows, cols) is the value's, or given where there is none."""

    name: str
    value: sp.Matrix | None
    doc: str
    dims: tuple = ("NQ",)
    shape: tuple = ()

    @property
    def rows(self) -> int:
        """Rows of the output (entries of a vector)."""
        return self.value.rows if self.value is not None else self.shape[0]

    @property
    def cols(self) -> int:
        """Columns of the output (1 for a vector or a scalar)."""
        return self.value.cols if self.value is not None else self.shape[1]

    @property
    def size(self) -> int:
        """Entries of the output, row-major."""
        return self.rows * self.cols


@dataclass(frozen=True)
class FunctionSpec:
    """One generated function: name (without the robot prefix), summary, inputs besides the
    parameter vector, and outputs. The parameter vector is the robot's `p` unless `vector` names
    another one (its entries `vector_symbols`), such as the grouped parameters `beta`."""

    name: str
    doc: str
    inputs: tuple
    outputs: tuple
    vector: str = "p"
    vector_symbols: tuple = ()
    alternatives: tuple = ()  # other output tuples with the same values (other recursion variants)
    # a kernel of a hand-written public function of the code templates, which checks what it returns
    # (forward dynamics: the pivots D): C emits it static and undeclared, Python only as private kernels
    internal: bool = False


class Candidate(NamedTuple):
    """One recorded program for a generated function, as an algorithm's builder gives it: the
    temporaries (symbol, expr) in evaluation order, the reduced outputs (row-major, output after
    output), and the method that built it where a function has several (`Program.method`)."""

    temporaries: list
    reduced: list
    method: str = ""


@dataclass(frozen=True)
class Program:
    """A spec after CSE: the trigonometric inputs it needs (symbol, function, joint variable), the
    entries of its parameter vector it reads (as (index, symbol), in vector order), temporaries
    (symbol, expr) in evaluation order, and each output's entries (row-major) in terms of them."""

    spec: FunctionSpec
    trig: tuple
    parameters: tuple
    temporaries: tuple
    outputs: tuple
    method: str = ""  # the Candidate's method, where its builder names one

    @property
    def used_symbols(self) -> set:
        """Every symbol the function reads: inputs, parameters, trig symbols' joint variables, temporaries."""
        return set().union(*(sp.sympify(e).free_symbols for _, es in self.outputs for e in es),
                           *(e.free_symbols for _, e in self.temporaries), *(q.free_symbols for _, _, q in self.trig))

    @property
    def unused_inputs(self) -> tuple:
        """Names of inputs the outputs do not depend on (C must say so to compile warning-free)."""
        used = self.used_symbols
        return tuple(a.name for a in self.spec.inputs if not used & set(a.symbols))


def dimension_sizes(robot: Robot) -> dict:
    """The sizes the named dimensions of `Argument.dims` and `Output.dims` stand for: NQ entries of
    the configuration, NV of the velocity (equal on a fixed base; 7 + n and 6 + n on a floating one),
    NF named frames of a tree."""
    return {"NQ": robot.nq, "NV": robot.nv, "NF": len(robot.frames)}


def operation_count(program: Program) -> dict:
    """Floating-point operations of a generated function as printed (see
    `derive.simplification.operation_counts`), its sin/cos calls included."""
    exprs = [e for _, e in program.temporaries] + [e for _, es in program.outputs for e in es]
    return operation_counts(exprs + [sp.Function(fn)(q) for _, fn, q in program.trig])


@dataclass(frozen=True)
class Assumption:
    """A named parameter set: `<robot>_<name>_params(arguments)` in the generated code."""

    name: str
    arguments: tuple
    defaults: dict
    values: dict
    doc: str = ""


@dataclass(frozen=True)
class Description:
    """A parsed robot file: the robot and the options that pick the derived extras. `convention` is
    "standard" or "modified" (DH tables) or "urdf"; `source` names the file, `sha256` is the
    SHA-256 of its bytes (recorded in the output's manifest)."""

    robot: Robot
    title: str
    convention: str
    assumptions: tuple = ()
    inverse_kinematics: str | None = None
    paper: str | None = None
    source: str = ""
    sha256: str = ""
    repairs: tuple = ()  # Repair, one per link whose non-physical inertial data the reader let through
    free_joint: int | None = None  # 1-based: the joint whose value the caller gives the closed-form IK


@dataclass(frozen=True)
class Repair:
    """What a reader did about a link's non-physical inertial data: `link` is the link, `body` the
    chain's moving link whose dynamics it enters (itself, or the one it is lumped into), `defect`
    what is wrong and by how much, `action` one of "clamped" (to the nearest physical inertia),
    "dropped" (a mass that is not positive: the link left out) or "kept as written"."""

    link: str
    body: str
    defect: str
    action: str

    @property
    def message(self) -> str:
        """One line for a person: the link, where it goes, the defect and what was done."""
        into = "a moving link of the chain" if self.link == self.body else f"lumped into '{self.body}'"
        return f"link '{self.link}' ({into}): {self.defect}; {self.action}"

    def record(self) -> dict:
        """The manifest's entry (derive.output)."""
        return {"link": self.link, "body": self.body, "defect": self.defect, "action": self.action}


class WrapAngle(sp.Function):
    """An angle reduced to [-pi, pi] (the IEEE remainder modulo 2 pi); printed per language."""

    nargs = 1


class FoldAngle(sp.Function):
    """An angle known to lie in [-3 pi, 3 pi] brought into [-pi, pi] by at most one turn (a
    comparison instead of WrapAngle's remainder); printed per language."""

    nargs = 1


@dataclass(frozen=True)
class Branch:
    """One binary choice of a closed form with every branch: the square root it takes, of
    `radicand` (the branch exists when radicand >= -tolerance * scale, and the root is that of
    max(radicand, 0) then), named `root`; `sign` (+1, then -1) picks the root's sign; `steps`
    (symbol, expression) follow the choice, in evaluation order."""

    radicand: sp.Expr
    scale: sp.Expr
    root: sp.Symbol
    sign: sp.Symbol
    steps: tuple


@dataclass(frozen=True)
class InverseKinematicsProgram:
    """A closed-form inverse kinematics for code: its family (which names its templates), the pose
    and elbow inputs, each named step (symbol, expression) in evaluation order, the reachable set's
    bounds, the parameters it reads, and `extras`, further named expressions its templates print
    (the SCARA's C2 as numerator and denominator).

    A closed form with every branch (inverse_kinematics_all) has `branches`, nested in order (the
    steps of each follow its parent's), `steps` the part before the first choice, `pose` the tip
    pose's entries T[i][j] (rows 0-2), no elbow, and `joints`, the symbols of the joint values that
    the innermost steps define; solution k takes branch b's sign -1 where bit (len - 1 - b) of k is set."""

    family: str
    pose: tuple
    elbow: sp.Symbol | None
    steps: tuple
    reach: tuple
    parameters: tuple
    extras: tuple = ()
    branches: tuple = ()
    joints: tuple = ()
    free: sp.Symbol | None = None  # a free joint's value, an input (it is also among `joints`)

    @property
    def solutions(self) -> int:
        """The most solutions (branches) there are: 2 per binary choice."""
        return 2 ** len(self.branches)


@dataclass(frozen=True)
class NumericInverseKinematics:
    """The numeric inverse kinematics of a serial chain (derive.algorithms.numeric_ik): damped
    least squares on the generated forward kinematics and Jacobian, which the templates
    c/ik/numeric.j2 and python/ik/numeric.py.j2 write by hand. Per joint: whether it is revolute,
    and its range (lower, upper) or None where it has none; `task_space` when the damped system
    is solved in the 6 pose rows (more than 6 joints: (J J^T + mu I) y = e, dq = J^T y) rather than
    in the joints ((J^T J + mu I) dq = J^T e), whichever is smaller. `restart_steps`: the steps of
    the low-discrepancy sequence a stalled descent restarts from (derive.algorithms.numeric_ik)."""

    revolute: tuple
    limits: tuple
    restart_steps: tuple

    @property
    def restart_ranges(self) -> tuple:
        """Per joint, the (lower, width) a restart point is drawn in: its range, a revolute joint's
        turn [-pi, pi] where it has none, or None (a slide without a range keeps the seed's value)."""
        def drawn(revolute, limits):
            if limits is not None:
                return limits[0], limits[1] - limits[0]
            return (-math.pi, 2.0 * math.pi) if revolute else None
        return tuple(drawn(r, lim) for r, lim in zip(self.revolute, self.limits))

    @property
    def task_space(self) -> bool:
        """Whether the damped system is solved in the 6 pose rows: more joints than rows."""
        return len(self.revolute) > 6

    @property
    def size(self) -> int:
        """The order of the damped linear system: min(joints, 6)."""
        return 6 if self.task_space else len(self.revolute)


@dataclass(frozen=True)
class Decomposition:
    """A closed form with every branch, for the document: the family, the facts about the axes
    that put the chain in it, each joint's step in words (joint index, subproblem, what it solves),
    and the program (InverseKinematicsProgram) whose steps are the formulas."""

    family: str
    facts: tuple
    solved: tuple
    program: InverseKinematicsProgram


@dataclass(frozen=True)
class NewtonEuler:
    """Per-link results of the recursion (index 0 is link 1), every vector in its own link frame:
    R_0^i omega_i, R_0^i omegadot_i, R_0^i vdot_i, R_0^i a_i (centre of mass), R_0^i f_i, R_0^i n_i,
    and the joint forces tau (a column, conjugate to q, friction and armature included)."""

    omega: tuple
    omegad: tuple
    vdot: tuple
    acom: tuple
    f: tuple
    n: tuple
    tau: sp.Matrix


@dataclass(frozen=True)
class Dynamics:
    """tau = mass_matrix qdd + coriolis_forces + gravity + friction, all symbolic: coriolis_forces is
    the vector c(q, qd) of velocity-product forces (the matrix C with c = C qd is `coriolis_matrix`),
    gravity is g(q), friction is fv qd + fc sign(qd)."""

    recursion: NewtonEuler
    mass_matrix: sp.Matrix
    coriolis_forces: sp.Matrix
    gravity: sp.Matrix
    friction: sp.Matrix

    @property
    def tau(self) -> sp.Matrix:
        """The joint forces from the recursion."""
        return self.recursion.tau


@dataclass(frozen=True)
class InverseKinematics:
    """The closed-form solution q(pose, elbow) for pose = (px, py, pz, phi), as the paper writes it:
    ordered `steps` (symbol, expression), each using the pose, `elbow` and earlier steps' symbols:
    r2 = px^2 + py^2, C2, S2, theta2, theta1, d3, theta4.

    `reach` = (r_min^2, r_max^2) bounds the annulus r_min^2 <= r2 <= r_max^2 of reachable poses;
    `N`, `M` are the paper's l1 + l2 C2 and l2 S2.
    """

    steps: tuple
    reach: tuple
    N: sp.Expr
    M: sp.Expr


@dataclass(frozen=True)
class BaseParameters:
    """The base parameters of a robot: tau = Y_std phi = Y_std[:, independent] beta.

    `standard`: the symbols phi (M1, MX1, ..., IA<n>); `independent`: indices into `standard` of the kept
    columns, increasing; `names`: the kept standard name, with an "R" suffix when other parameters were
    grouped into it; `beta`: beta_k = phi_{independent[k]} + sum_j X_kj phi_j, with the geometric
    parameters symbolic; `unidentifiable`: names of the standard parameters in no beta; `exact`: False when
    the float fallback was used."""

    standard: tuple
    independent: tuple
    names: tuple
    beta: tuple
    unidentifiable: tuple
    exact: bool = True

    @property
    def nb(self) -> int:
        """Number of base parameters."""
        return len(self.beta)

    def matrix(self, values: Mapping | None = None) -> sp.Matrix:
        """K (NB x 13 n) with beta = K phi; `values` ({symbol or name: number}) substitutes geometry."""
        subs = _by_symbol(values or {})
        return sp.Matrix([[sp.diff(b, s).xreplace(subs) for s in self.standard] for b in self.beta])

    def in_robot_parameters(self, robot: Robot) -> tuple:
        """beta in the robot's own parameters (m1, cx1, ..., Izz1 about the centre of mass, fv1, fc1, Ia1 and
        the geometric ones), by phi's definition (as `derive.identification.standard_parameters`):
        M = m, MX = m cx, XX = Ixx + m (cy^2 + cz^2), XY = Ixy - m cx cy, ..., FV = fv, FC = fc, IA = Ia."""
        subs: dict = {}
        for i, link in enumerate(robot.links):
            m, c = sp.sympify(link.m), sp.Matrix([sp.sympify(x) for x in link.com])
            inertia = tensor([sp.sympify(v) for v in link.inertia])
            values = (m, *(m * c), *entries(about_origin(inertia, m, c)), sp.sympify(link.fv), sp.sympify(link.fc),
                      sp.sympify(link.Ia))
            subs.update(zip(self.standard[i * NSL:(i + 1) * NSL], values))
        if robot.base_inertial:  # a floating base's body: M0 ... ZZ0 after the links' (about the base origin)
            m, c, inertia = (sp.sympify(robot.base_inertial[0]), sp.Matrix([sp.sympify(x) for x in robot.base_inertial[1]]),
                             tensor([sp.sympify(v) for v in robot.base_inertial[2]]))
            subs.update(zip(self.standard[robot.n * NSL:], (m, *(m * c), *entries(about_origin(inertia, m, c)))))
        return tuple(sp.expand(b.xreplace(subs)) for b in self.beta)


def _by_symbol(values: Mapping) -> dict:
    return {(sp.Symbol(k, real=True) if isinstance(k, str) else k): v for k, v in values.items()}


@dataclass(frozen=True)
class Supplement:
    """What one source adds to a robot's document, as plain data: `notation` (symbol name ->
    LaTeX, for the printer), `title_lines` and `date` for the title page (LaTeX, fixed by the
    source so the output is deterministic), `parts(tex)` -> extra sections (dicts whose `template`
    names the template that places them, after the generic sections) and `references` ((key,
    entry) pairs for the bibliography)."""

    notation: dict = field(default_factory=dict)
    title_lines: tuple = ()
    date: str = ""
    parts: Callable = lambda tex: []
    references: tuple = ()


@dataclass(frozen=True)
class Listing:
    """A recorded program as the document prints it (derive.algorithms.listing): `blocks` in
    evaluation order, each (kind, link index or None, ((symbol, expression), ...)); `labels` names
    the entries of the recursion's vectors ({symbol: (quantity, link index, component)}, the
    quantities "omega", "omegad", "vdot", "u", "F", "N", "f", "n"); `outputs` ((symbol,
    expression), ...) the function's results; `counts` the operations of the listing as printed."""

    blocks: tuple
    labels: dict
    outputs: tuple
    counts: dict


@dataclass(frozen=True)
class ShortForms:
    """The entries of the dynamics that are short in closed form (derive.algorithms.closed_forms),
    each an expression or None where it is long: the gravity vector g, the mass matrix M (row-major,
    None below the diagonal), the Coriolis matrix C (row-major), the potential energy V; `limit` is
    the most terms a short entry has."""

    gravity: tuple
    mass: tuple
    coriolis: tuple
    potential: sp.Expr | None
    limit: int


@dataclass(frozen=True)
class Derivation:
    """Everything derived for one robot that a backend may print: the lowered programs of every
    generated function, the inverse kinematics (`closed_ik` its closed form, `ik` its program), the
    assumptions' parameter sets, the closed forms the document prints (each computed by
    derive.algorithms: the link transforms, the arm matrix where it was expanded, M, c, g, C and V
    for small robots, the base parameters), a plug-in's supplement of the document and whether the
    arm matrix was expanded (`arm_matrix_pays`; the document prints it, or else the table of
    generated functions). The backends only print it."""

    robot: Robot
    title: str
    programs: list
    assumptions: tuple
    ik: InverseKinematicsProgram | None = None
    closed_ik: InverseKinematics | Decomposition | None = None
    dynamics: Dynamics | None = None
    supplement: Supplement | None = None
    expanded_arm: bool = True
    source: str = ""  # the description file's name, for the document
    link_transforms: tuple = ()  # A_i^{i-1}, for the document
    arm: sp.Matrix | None = None  # the expanded arm matrix T = A_n^0 where it pays (`expanded_arm`)
    coriolis: sp.Matrix | None = None  # C(q, qd) in closed form, where `dynamics` is
    potential: sp.Expr | None = None  # V(q), zero at q = 0, where `dynamics` is
    base: BaseParameters | None = None  # the base parameters, where the regressor is generated
    repairs: tuple = ()  # the reader's Repair records, for the document
    listing: Listing | None = None  # the inverse dynamics as the customized recursion, for the document
    short: ShortForms | None = None  # the dynamics' entries that are short in closed form, for the document
    axes: str = ""  # the axes' classification in words (derive.algorithms.axes): the family, or why none
    mass_listing: Listing | None = None  # the mass matrix by composite bodies, for the document
    forward_listing: Listing | None = None  # the forward dynamics kernel, where the closed forms are printed
    numeric_ik: NumericInverseKinematics | None = None  # every serial chain's damped least-squares IK
