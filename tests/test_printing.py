"""The fast walk of the code printers (derive.backends.code_printer.FastPrinting) against sympy's own
printers: on every statement of every program of every shipped robot and of two URDF arms (their
numbers are Floats), for C (double and float) and both Python printers, the text must be the same
bytes, and the walk must print nearly all of them itself (a fallback on everything would pass the
comparison and gain nothing)."""
import pytest
import sympy as sp
from urdf_robots import URDFS, urdf_path

from derive.app import shipped_robots
from derive.backends.c.printer import CPrinter
from derive.backends.code_printer import FastPrinting, Unreproduced
from derive.backends.python.printer import NumpyPrinter, ScalarPrinter
from derive.lowering import cse_program, function_specs, grouped_inverse_dynamics
from derive.readers import read

ROBOTS = [path.stem for path in shipped_robots()] + ["ur5", "panda"]
HEAVY = {"puma560", "stanford", "scara", "panda"}  # seconds to derive each: the slow tier


def description(name):
    """The shipped robot NAME, or the URDF arm NAME of tests/urdf_robots.py."""
    if name in URDFS:
        relative, options = URDFS[name]
        return read(urdf_path(relative), {**options, "name": name})
    return read(next(p for p in shipped_robots() if p.stem == name))


def programs(name: str) -> tuple:
    """(robot, its programs) as derive.app lowers them: one CSE per function, grouped parameters."""
    robot = description(name).robot
    return robot, [cse_program(s, robot) for s in function_specs(robot)] + list(grouped_inverse_dynamics(robot))


def statements(program) -> list:
    """Every expression a backend prints for the program: trig inputs, temporaries, outputs."""
    exprs = [getattr(sp, fn)(q) for _, fn, q in program.trig] + [e for _, e in program.temporaries]
    return exprs + [sp.sympify(e) for _, entries in program.outputs for e in entries]


def printers(robot, program) -> dict:
    """The four printers, named as the render models name the program's symbols."""
    names = {s: s.name for s in program.used_symbols}
    return {"C": CPrinter(names, robot.name), "C float": CPrinter(names, robot.name, single=True),
            "numpy": NumpyPrinter(names), "scalar": ScalarPrinter(names)}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in HEAVY else n for n in ROBOTS])
def test_the_fast_walk_prints_what_sympy_prints(name):
    robot, progs = programs(name)
    fast = total = 0
    for program in progs:
        for label, printer in printers(robot, program).items():
            for expr in statements(program):
                expected = super(FastPrinting, printer).doprint(expr)  # sympy's printer, as before the walk
                total += 1
                try:
                    text = printer.fast_statement(expr)
                except Unreproduced:
                    text = expected
                else:
                    fast += 1
                assert text == expected, f"{name} {program.spec.name} {label}: {sp.srepr(expr)}"
                assert printer.doprint(expr) == expected
    assert fast >= 0.95 * total, f"the walk printed only {fast} of {total} statements itself"


def test_unreproduced_nodes_fall_back_to_sympy():
    x, y = sp.symbols("x y")
    printer = CPrinter({x: "x", y: "y"}, "robot")
    for expr in (sp.pi * x, x + sp.Abs(y)):
        with pytest.raises(Unreproduced):
            printer.fast_statement(expr)
        assert printer.doprint(expr) == super(FastPrinting, printer).doprint(expr)
    # a power it does not expand is printed by the printer's own method, inside the walk
    assert printer.fast_statement(x ** sp.Rational(1, 3) - 2 * y) == "cbrt(x) - 2.0*y"
