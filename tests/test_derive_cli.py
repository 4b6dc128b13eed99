"""`make derive` output is fresh and byte-identical under any hash seed: `python -m derive --check`
regenerates in memory and diffs against generated/, file set included."""
import ast
import functools
import json
import os
import re
import subprocess
import sys

import pytest
from paths import GENERATED, ROOT

from derive.output import diff_tree


@functools.cache
def check_run(seed: str) -> subprocess.CompletedProcess:
    """`python -m derive --check` under PYTHONHASHSEED=seed (it also prints the operation counts)."""
    env = {**os.environ, "PYTHONHASHSEED": seed}
    return subprocess.run([sys.executable, "-m", "derive", "--check"], cwd=ROOT, env=env, capture_output=True, text=True)


# Each seed is a full derivation of every robot in a subprocess (25-30 s), more than the fast tier's
# budget allows: this test, and the operation-count tests that read seed 1's run, are the slow tier
# (`make check-generated` is the quick freshness check while developing)
@pytest.mark.slow
@pytest.mark.parametrize("seed", [pytest.param("1", marks=pytest.mark.xdist_group("check-seed-1")), "4242"])
def test_generated_tree_is_fresh_under_any_hash_seed(seed):
    run = check_run(seed)
    assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-2000:]


def printed_operations(function: ast.FunctionDef) -> tuple:
    """(multiplications, additions) in the source of a generated single-sample kernel: binary *,
    binary + and -, and unary minus on anything but a literal."""
    mul = add = 0
    for node in ast.walk(function):
        if isinstance(node, ast.BinOp):
            mul += isinstance(node.op, ast.Mult)
            add += isinstance(node.op, (ast.Add, ast.Sub))
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            add += not isinstance(node.operand, ast.Constant)
    return mul, add


def printed_counts() -> dict:
    """{function: (mul, add)} from the table `python -m derive --check` prints."""
    return {m[1]: (int(m[2]), int(m[3])) for m in re.finditer(r"^  (\w+?) +(\d+) +(\d+) +\d+", check_run("1").stdout, re.M)}


@pytest.mark.slow  # reads check_run("1")
@pytest.mark.xdist_group("check-seed-1")  # on the worker that ran it (check_run is cached per process)
def test_operation_count_targets_hold():
    # issue 5's size targets; counts are deterministic, so this is not a timed test
    counts = printed_counts()
    assert counts["scara_inverse_dynamics"][0] <= 72
    assert counts["scara_inverse_dynamics_grouped"][0] <= 45


@pytest.mark.slow  # reads check_run("1")
@pytest.mark.xdist_group("check-seed-1")  # on the worker that ran it (check_run is cached per process)
def test_operation_counts_are_those_of_the_generated_code():
    # the table make derive prints, against an independent count: the operators in the generated
    # Python of every function that has a single-sample kernel, for every shipped robot
    table = printed_counts()
    compared = 0
    for path in sorted((GENERATED / "python").glob("*.py")):
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.FunctionDef) and node.name.endswith("_scalar"):
                name = f"{path.stem}_{node.name[1:-len('_scalar')]}"
                assert table[name] == printed_operations(node), name
                compared += 1
    assert compared >= 30


def test_check_reports_a_unified_diff_and_the_file_set(tmp_path):
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "scara.h").write_text("old\n")
    (tmp_path / "stray.txt").write_text("x\n")
    diff = diff_tree(tmp_path, {"c/scara.h": "new\n", "python/scara.py": "y\n"})
    assert "-old\n+new\n" in diff
    assert "--- generated/stray.txt" in diff and "+++ /dev/null" in diff
    assert "+++ fresh/python/scara.py" in diff
    assert diff_tree(tmp_path, {"c/scara.h": "old\n", "stray.txt": "x\n"}) == ""


def test_check_compares_bytes_and_ignores_bytecode(tmp_path):
    # issue 12: once a generated module is imported in place, Python writes __pycache__/*.pyc beside
    # it; a PNG or a stray binary must be reported, never decoded as text
    (tmp_path / "python" / "__pycache__").mkdir(parents=True)
    (tmp_path / "python" / "__pycache__" / "scara.cpython-311.pyc").write_bytes(b"\xa7\r\r\n\x00\xff")
    (tmp_path / "python" / "scara.py").write_text("x = 1\n")
    (tmp_path / "fig.png").write_bytes(b"\x89PNG\xff\x00")
    assert diff_tree(tmp_path, {"python/scara.py": "x = 1\n", "fig.png": b"\x89PNG\xff\x00"}) == ""
    assert "Binary file generated/fig.png differs" in diff_tree(tmp_path, {"python/scara.py": "x = 1\n",
                                                                           "fig.png": b"\x89PNG"})
    (tmp_path / "stray.bin").write_bytes(b"\xff\xfe")
    assert "Binary file generated/stray.bin" in diff_tree(tmp_path, {"python/scara.py": "x = 1\n",
                                                                     "fig.png": b"\x89PNG\xff\x00"})


def test_errata_file_names_the_misprints():
    document = json.loads((GENERATED / "errata" / "scara.json").read_text())
    statuses = {e["label"]: e["status"] for e in document["entries"]}
    assert statuses["Gamma_1"] == "misprint" and statuses["Gamma_2"] == "matches"
    manifest = json.loads((GENERATED / "MANIFEST.json").read_text())
    shipped = {name: record for name, record in manifest["robots"].items() if record["shipped"]}
    assert all(set(record["tools"]) == {"sympy", "jinja2", "matplotlib"} for record in shipped.values())
    # every file in generated/ is a shipped robot's (Python's caches and a user's own robots aside)
    others = {rel for record in manifest["robots"].values() if not record["shipped"] for rel in record["files"]}
    present = {p.relative_to(GENERATED).as_posix() for p in GENERATED.rglob("*")
               if p.is_file() and "__pycache__" not in p.parts}
    assert sorted(present - others) == sorted({"MANIFEST.json"}.union(*(r["files"] for r in shipped.values())))


def test_operation_count_counts_what_is_printed(robot):
    import sympy as sp

    from derive.ir import FunctionSpec, Output, Program, operation_count

    x, y, z = sp.symbols("x y z")
    # x*y*z: 2 mul; -x: 1 add (negation); x**3/2: 2 mul + 1 mul (0.5); 1/y: 1 div; sqrt(z): call; x + y + z: 2 add
    exprs = [x * y * z, -x, x ** 3 / 2, 1 / y, sp.sqrt(z), x + y + z, sp.cos(x) * y]
    out = Output("o", sp.Matrix(exprs), "")
    program = Program(FunctionSpec("f", "", (), (out,)), (), (), (), ((out, tuple(exprs)),))
    assert operation_count(program) == {"mul": 6, "add": 3, "div": 1, "sqrt": 1, "cos": 1}
