"""The Python backend's render model: each program printed as a numpy kernel over a chunk of
samples and a plain-float kernel for one sample, and the public functions that call them.
"""
from __future__ import annotations

import itertools
import keyword
from dataclasses import dataclass, field

import sympy as sp

from derive import naming
from derive.backends.code import CodeModel, assignments, code_model, ik_model
from derive.backends.python.printer import NumpyPrinter, ScalarPrinter
from derive.ir import Derivation, Program, dimension_sizes, operation_count
from derive.model import ModelError, Robot

# Names the generated kernels use themselves: a symbol of one of these names would shadow them.
PYTHON_KERNEL_NAMES = frozenset({"q", "qd", "qdd", "P", "out", "math", "numpy"})


def _python_names(program: Program) -> dict:
    # every symbol a kernel reads is a local of its own name, the joint entries included (`q2 = q[1]`
    # reads an entry of a sample and a contiguous column of a chunk alike)
    used = program.used_symbols
    clashes = sorted(s.name for s in used if s.name in PYTHON_KERNEL_NAMES or not s.name.isidentifier()
                     or keyword.iskeyword(s.name))
    if clashes:
        raise ModelError(f"{program.spec.name}: symbol name(s) {', '.join(clashes)} cannot be Python locals")
    return {s: s.name for s in used}


def _python_locals(program: Program, printer) -> list:
    # (name, value) of what both kernels compute before their outputs; the printer decides where
    # cos and sin come from (numpy for a chunk, math for one sample)
    used = program.used_symbols
    values = [(s.name, f"{a.name}[{k}]") for a in program.spec.inputs for k, s in enumerate(a.symbols) if s in used]
    values += [(p.name, f"P[{k}]") for k, p in program.parameters]
    values += [(s.name, printer.doprint(getattr(sp, fn)(q))) for s, fn, q in program.trig]
    return values + [(t.name, printer.doprint(e)) for t, e in program.temporaries]


def python_function(robot: Robot, program: Program) -> dict:
    """Render model of one generated numpy function and its two kernels: `_<name>` over a chunk of
    samples in numpy, `_<name>_scalar` over one sample in Python floats. Which kernels the public
    function calls, and with which parameter vector, is python_model's choice."""
    spec = program.spec
    names = _python_names(program)
    numpy_printer, scalar_printer = NumpyPrinter(names), ScalarPrinter(names)
    sizes = dimension_sizes(robot)
    outputs = spec.outputs
    shapes = [_shape(o, sizes) for o in outputs]
    # one output keeps its shape; several (or one scalar, an energy) are evaluated as one flat
    # vector (their entries in order) and split by the public function into a tuple (or the scalar)
    split = len(outputs) > 1 or shapes[0] == ()
    shape = shapes[0] if not split else (sum(o.size for o in outputs),)
    offsets = dict(zip((o.name for o in outputs), itertools.accumulate(
        (o.size for o in outputs[:-1]), initial=0)))

    def index(o, k):
        if split:
            return f"..., {offsets[o.name] + k}"
        if len(shape) == 3:  # frame after frame, each a matrix
            return f"..., {k // (shape[1] * shape[2])}, {k // shape[2] % shape[1]}, {k % shape[2]}"
        return f"..., {k}" if o.cols == 1 else f"..., {k // o.cols}, {k % o.cols}"

    own = "_parameters(p)" if spec.vector == "p" else "_grouped(beta)"
    # an internal program gets only its kernels, which the template's public function wraps
    kernel = f"_{spec.name}_kernel" if spec.internal else f"_{spec.name}"
    return {
        "name": spec.name,
        "internal": spec.internal,
        "kernel": kernel,
        "doc": spec.doc,
        "vector": spec.vector,
        "inputs": [a.name for a in spec.inputs],
        "input_docs": [(a.name, sizes[a.dims[0]], a.doc) for a in spec.inputs],
        # the arguments' lengths as _sample and _arrays take them: one NQ for all, or one per argument
        **argument_sizes(robot, [a.dims[0] for a in spec.inputs]),
        "output_docs": [(o.name, _shape_doc(s, spec), o.doc) for o, s in zip(outputs, shapes)],
        "shape": repr(shape),
        "reshape": f".reshape{shape}" if len(shape) > 1 else "",
        "splits": repr(tuple((offsets[o.name], offsets[o.name] + o.size, s)
                             for o, s in zip(outputs, shapes))) if split else "",
        "single": len(outputs) == 1,
        "locals": _python_locals(program, numpy_printer),
        "assignments": [(k, rhs) for _, k, rhs in assignments(program, numpy_printer, index)],
        "scalar_locals": _python_locals(program, scalar_printer),
        "scalar_outputs": [rhs for _, _, rhs in assignments(program, scalar_printer, index)],
        "scalar_comment": _scalar_comment(spec, shape, robot),
        # the kernels the public function calls and their parameter vectors (python_model may reroute)
        "note": "",
        "scalar_kernel": f"{kernel}_scalar",
        "scalar_vector": own,
        "batch_kernel": kernel if spec.inputs else None,
        "batch_vector": own,
    }


def _shape(output, sizes: dict) -> tuple:
    # a 1x1 output is a scalar per sample: shape (); three dimensions (one matrix per frame) are kept
    if output.dims == ():
        return ()
    if len(output.dims) == 3:
        return tuple(sizes[d] if isinstance(d, str) else d for d in output.dims)
    return (output.rows,) if output.cols == 1 else (output.rows, output.cols)


def _shape_doc(shape, spec) -> str:
    if not spec.inputs:
        return repr(shape)
    return "(" + ", ".join(("...", *map(str, shape))) + ")"


def argument_sizes(robot: Robot, dims: list) -> dict:
    """How a public function hands its arguments' lengths to the module's _sample and _arrays:
    `sample` is what precedes the arguments of _sample (nothing where every array is NQ long, as on
    a fixed base; else the tuple of each one's length, NQ or NV), `arrays` the first argument of
    _arrays (NQ, or that tuple)."""
    if robot.nv == robot.nq:
        return {"sample": "", "arrays": "NQ"}
    sizes = "(" + ", ".join(dims) + ("," if len(dims) == 1 else "") + ")"
    return {"sample": sizes + ", ", "arrays": sizes}


def _scalar_comment(spec, shape, robot: Robot) -> str:
    if robot.nv == robot.nq:
        lengths = "NQ floats each"
    else:
        lengths = ", ".join(f"{a.name} {a.dims[0]}" for a in spec.inputs) + " floats"
    inputs = f"one sample in Python floats ({', '.join(a.name for a in spec.inputs)}: {lengths})"
    entries = "the entries row-major" if len(shape) > 1 else "the entries in order"
    return f"{inputs if spec.inputs else 'in Python floats, from P = _parameters(p)'}; returns {entries}"


def _flops(program: Program) -> int:
    counts = operation_count(program)
    return counts["mul"] + counts["add"] + counts["div"]


def _route_to_grouped(functions: dict, programs: dict) -> bool:
    # inverse_dynamics through beta = grouped_parameters(p) (remembered per parameter set by _beta) and
    # the grouped kernels, when they have fewer operations per sample than the function's own
    own, grouped = programs.get("inverse_dynamics"), programs.get("inverse_dynamics_grouped")
    if own is None or grouped is None or _flops(grouped) >= _flops(own):
        return False
    functions["inverse_dynamics"].update(
        note=f"beta once per parameter set, then the grouped kernels: {_flops(grouped)} operations per sample "
             f"instead of {_flops(own)}",
        scalar_kernel="_inverse_dynamics_grouped_scalar", scalar_vector="_beta(_parameters(p))",
        batch_kernel="_inverse_dynamics_grouped", batch_vector="_beta(_parameters(p))")
    return True


@dataclass(frozen=True)
class PythonModel(CodeModel):
    """Render model of generated/python/<robot>.py: the shared part, the parameter names, every
    function (`python_function`), whether inverse dynamics goes through the grouped parameters
    (`beta`) and the inverse kinematics."""

    param_names: tuple = ()
    inertia_hints: tuple = ()
    sample_shape: str = ""
    sized: dict = field(default_factory=dict)
    functions: tuple = ()
    beta: bool = False
    ik: dict | None = None


def inertia_hints(robot: Robot) -> tuple:
    """Per velocity entry, what to give when M is singular there (nothing it moves has inertia about
    its axis): a joint's Izz or armature where they are parameters; a floating base's six entries
    first, which the whole robot's mass and inertia make regular."""
    names = {p.name for p in robot.parameters}
    base = tuple(f"the robot a positive mass and inertia (base velocity entry {k + 1})"
                 for k in range(robot.nv - robot.n))
    hints = []
    for i in range(1, robot.n + 1):
        given = [n for n in (f"Izz{i}", f"Ia{i}") if n in names]
        hints.append(" or ".join(given) + " > 0" if given else f"link {i} inertia about the axis in the description file")
    return base + tuple(hints)


def _sample_shape(robot: Robot) -> str:
    # what one sample of each array argument is, in the module's docstring
    if robot.nv == robot.nq:
        return f"({robot.nq},)"
    return f"({robot.nq},) for q, ({robot.nv},) for qd, qdd and tau"


def python_model(derivation: Derivation, backend) -> PythonModel:
    """Render model of generated/python/<robot>.py from a Derivation (`backend`: the Python
    backend's config, whose reserved words the names are checked against)."""
    robot, programs, ik = derivation.robot, derivation.programs, derivation.ik
    common = code_model(derivation, backend, naming.python_docstring)
    functions = {p.spec.name: python_function(robot, p) for p in programs}
    grouped = _route_to_grouped(functions, {p.spec.name: p for p in programs})
    # only the kernels some public function calls are written
    called = {f[k] for f in functions.values() for k in ("scalar_kernel", "batch_kernel")}
    for f in functions.values():  # the templates' public functions call the internal ones
        f["writes_kernel"] = f["internal"] or f["kernel"] in called
        f["writes_scalar_kernel"] = f["internal"] or f"{f['kernel']}_scalar" in called
    return PythonModel(
        **common.fields(), param_names=tuple(p.name for p in robot.parameters),
        inertia_hints=inertia_hints(robot), sample_shape=_sample_shape(robot),
        sized={"q": argument_sizes(robot, ["NQ"]), "qvv": argument_sizes(robot, ["NQ", "NV", "NV"])},
        functions=tuple(functions.values()),
        beta=grouped, ik=None if ik is None else ik_model(robot, ik, NumpyPrinter, "pose[..., {}]",
                                         lambda p: f"{p.name} = P[{robot.parameters.index(p)}]"))
