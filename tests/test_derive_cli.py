"""`make derive` output is fresh and byte-identical under any hash seed: `python -m derive --check`
regenerates in memory and diffs against generated/, file set included."""
import json
import os
import subprocess
import sys

import pytest

from derive.pipeline import diff_tree
from paths import GENERATED, ROOT


@pytest.mark.parametrize("seed", ["1", "4242"])
def test_generated_tree_is_fresh_under_any_hash_seed(seed):
    env = {**os.environ, "PYTHONHASHSEED": seed}
    run = subprocess.run([sys.executable, "-m", "derive", "--check"], cwd=ROOT, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-2000:]


def test_check_reports_a_unified_diff_and_the_file_set(tmp_path):
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "scara.h").write_text("old\n")
    (tmp_path / "stray.txt").write_text("x\n")
    diff = diff_tree(tmp_path, {"c/scara.h": "new\n", "python/scara.py": "y\n"})
    assert "-old\n+new\n" in diff
    assert "--- generated/stray.txt" in diff and "+++ /dev/null" in diff
    assert "+++ fresh/python/scara.py" in diff
    assert diff_tree(tmp_path, {"c/scara.h": "old\n", "stray.txt": "x\n"}) == ""


def test_errata_file_names_the_misprints():
    document = json.loads((GENERATED / "errata" / "scara.json").read_text())
    statuses = {e["label"]: e["status"] for e in document["entries"]}
    assert statuses["Gamma_1"] == "misprint" and statuses["Gamma_2"] == "matches"
    manifest = json.loads((GENERATED / "MANIFEST.json").read_text())
    assert set(manifest["tools"]) == {"sympy", "jinja2", "matplotlib"}
    assert sorted(p.relative_to(GENERATED).as_posix() for p in GENERATED.rglob("*") if p.is_file()) == manifest["files"]


def test_operation_count_counts_what_is_printed(robot):
    from derive.specs import FunctionSpec, Output, Program, operation_count
    import sympy as sp

    x, y, z = sp.symbols("x y z")
    # x*y*z: 2 mul; -x: 1 add (negation); x**3/2: 2 mul + 1 mul (0.5); 1/y: 1 div; sqrt(z): call; x + y + z: 2 add
    exprs = [x * y * z, -x, x ** 3 / 2, 1 / y, sp.sqrt(z), x + y + z, sp.cos(x) * y]
    out = Output("o", sp.Matrix(exprs), "")
    program = Program(FunctionSpec("f", "", (), (out,)), (), (), (), ((out, tuple(exprs)),))
    assert operation_count(program) == {"mul": 6, "add": 3, "div": 1, "sqrt": 1, "cos": 1}
