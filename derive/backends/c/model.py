"""The C backend's render model: each program printed as a C99 function (inputs read into locals
first, so every function is alias-safe), the header's macros and array sizes.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive import naming
from derive.backends.c.printer import CPrinter
from derive.backends.code import CodeModel, assignments, code_model, ik_model, macro
from derive.ir import Derivation, Program, dimension_sizes
from derive.model import Robot


def _vector_size(robot: Robot, spec) -> str:
    return f"{robot.name.upper()}_{'NP' if spec.vector == 'p' else 'NG'}"


def _vector_entry(robot: Robot, spec, index: int, symbol) -> str:
    return f"{spec.vector}[{macro(robot.name, symbol.name) if spec.vector == 'p' else index}]"


def output_size(robot: Robot, output) -> str:
    """An output array's size in the header's macros (SCARA_NQ * SCARA_NQ, 6 * SCARA_NQ), from the
    spec's dimensions, so that it follows the robot; one number per sample (dims ()) is one entry.
    Numbers multiply out (4 * 4 is 16); NQ and NV must match the output's own shape."""
    text, size = array_size(robot, output.dims or (1,))
    if size is not None and size != output.size:
        raise ValueError(f"{output.name}: size {text} is not its {output.rows}x{output.cols} entries")
    return text


def array_size(robot: Robot, dims: tuple) -> tuple:
    """(text, entries) of an array of dimensions `dims` (ints, "NQ", "NV", "NB", "NG"): the text in
    the header's macros, numbers multiplied out; entries None where a dimension is not the robot's
    (NB, NG: known only to the programs)."""
    sizes = dimension_sizes(robot)
    numbers = [d for d in dims if isinstance(d, int)]
    size = 1
    for d in numbers:
        size *= d
    if len(numbers) == len(dims):
        text = str(size)
    else:
        text = " * ".join(str(d) if isinstance(d, int) else f"{robot.name.upper()}_{d}" for d in dims)
    if not set(dims) <= {*sizes, *numbers}:
        return text, None
    for d in dims:
        size *= sizes.get(d, 1) if isinstance(d, str) else 1
    return text, size


def _locals_c(robot: Robot, program: Program, printer: CPrinter) -> list:
    # (name, value) of every local, in evaluation order: every input entry is read into a local
    # before any output is written, so the function is alias-safe (an output may be the same array
    # as an input) at no cost in operations; the template writes the declarations
    spec, used = program.spec, program.used_symbols
    values = [(s.name, f"{a.name}[{k}]") for a in spec.inputs for k, s in enumerate(a.symbols) if s in used]
    values += [(p.name, _vector_entry(robot, spec, k, p)) for k, p in program.parameters]
    values += [(s.name, printer.doprint(getattr(sp, fn)(q))) for s, fn, q in program.trig]
    return values + [(t.name, printer.doprint(e)) for t, e in program.temporaries]


def c_function(robot: Robot, program: Program, real: str = "double") -> dict:
    """Render model of one generated C function; `real` is double, or float for the _f variant."""
    spec = program.spec
    symbols = [s for s, _, _ in program.trig] + [t for t, _ in program.temporaries] + [p for _, p in program.parameters]
    symbols += [s for a in spec.inputs for s in a.symbols]
    printer = CPrinter({s: s.name for s in symbols}, robot.name, single=real == "float")
    args = [f"const {real} {spec.vector}[{_vector_size(robot, spec)}]"]
    args += [f"const {real} {a.name}[{array_size(robot, a.dims)[0]}]" for a in spec.inputs]
    args += [f"{real} {o.name}[{output_size(robot, o)}]" for o in spec.outputs]
    return {
        # an internal kernel is static, beside the public function of the same name that wraps it
        "name": f"{robot.name}_{spec.name}" + ("_kernel" if spec.internal else "") + ("_f" if real == "float" else ""),
        "static": spec.internal,
        "doc": spec.doc + (" Single precision." if real == "float" else ""),
        "args": args,
        "inputs": [(a.name, a.doc) for a in spec.inputs],
        "outputs": [(o.name, o.doc) for o in spec.outputs],
        "real": real,
        "unused": list(program.unused_inputs + (() if program.parameters else (spec.vector,))),
        "locals": _locals_c(robot, program, printer),
        "assignments": assignments(program, printer, lambda o, k: k),
    }


@dataclass(frozen=True)
class CModel(CodeModel):
    """Render model of generated/c/<robot>.h and .c: the shared part, the macros' prefix, the
    parameter macros (macro, index, name), every function (`c_function`) and the inverse kinematics."""

    PREFIX: str = ""
    np: int = 0
    parameters: tuple = ()
    frame_comments: tuple = ()  # the named frames, escaped for a C comment
    functions: tuple = ()
    ik: dict | None = None


def c_model(derivation: Derivation, backend, single: tuple = ()) -> CModel:
    """Render model of generated/c/<robot>.h and .c from a Derivation (`backend`: the C backend's
    config, whose reserved words the names are checked against); `single` names the programs that
    also get a float variant (<name>_f)."""
    robot, programs, ik = derivation.robot, derivation.programs, derivation.ik
    prefix = robot.name
    common = code_model(derivation, backend, naming.c_comment)
    return CModel(
        **common.fields(), PREFIX=prefix.upper(), np=len(robot.parameters),
        parameters=tuple((macro(prefix, p.name), k, p.name) for k, p in enumerate(robot.parameters)),
        frame_comments=tuple(naming.c_comment(name) for name in common.frame_names),
        functions=tuple([c_function(robot, p) for p in programs]
                        + [c_function(robot, p, "float") for p in programs if p.spec.name in single]),
        ik=None if ik is None else ik_model(robot, ik, lambda names: CPrinter(names, prefix), "pose[{}]",
                           lambda p: f"const double {p.name} = p[{macro(prefix, p.name)}];"))
