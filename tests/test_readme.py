"""The README works as written: its Python snippet runs from the repository root, its C example
commands build and run the example, `make example` and `make pdf` build into build/ (pdf with
its cross-references settled), and no file of the repository names a path outside it."""
import os
import re
import shutil
import subprocess
import sys

import pytest
from generated_code import find_tool
from paths import GENERATED, ROOT

README = (ROOT / "README.md").read_text()


def block(language: str, containing: str) -> str:
    """The README's first code block in `language` that contains `containing`."""
    return next(b for b in re.findall(rf"```{language}\n(.*?)```", README, re.S) if containing in b)


def test_the_python_snippet_runs_from_the_repository_root():
    code = block("python", "import scara") + "assert np.isfinite(tau).all() and np.isfinite(qdd).all()\n"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr[-3000:]


def test_the_c_example_commands_run_as_written(tmp_path):
    find_tool("cc")
    shutil.copytree(GENERATED / "c", tmp_path / "generated" / "c")  # its own build/, not the repository's
    run = subprocess.run(block("sh", "example.c"), shell=True, cwd=tmp_path, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr[-3000:]
    assert "tau = [2.725833, 0.847500, -9.810000, 0.000000]" in run.stdout
    assert (tmp_path / "build" / "scara_example").is_file()


# the bench harness test (on another xdist worker otherwise) is the one test that writes ROOT/build
@pytest.mark.slow  # pdflatex two to four times on a clean build/
@pytest.mark.xdist_group("bench-harness")
def test_make_example_and_make_pdf_build_into_build(tmp_path):
    make, _, _ = find_tool("make"), find_tool("cc"), find_tool("pdflatex")
    before = _root_entries()
    run = subprocess.run([make, "example", "pdf", f"BUILD={tmp_path}"], cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    assert "tau = [2.725833" in run.stdout
    assert (tmp_path / "scara.pdf").stat().st_size > 10000
    assert "Rerun" not in (tmp_path / "scara.log").read_text()
    assert _root_entries() == before


def _root_entries() -> list:
    # .hypothesis: the example database the property tests create, maybe on another xdist worker at the
    # time; no make target writes it
    return sorted(p.name for p in ROOT.iterdir() if p.name != ".hypothesis")


# this test's own patterns
KNOWN = {"tests/test_readme.py"}


def test_no_file_names_a_path_outside_the_repository():
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    files = tracked.stdout.split() if tracked.returncode == 0 else [
        p.relative_to(ROOT).as_posix() for p in ROOT.rglob("*") if p.is_file() and ".venv" not in p.parts]
    outside = re.compile(r"shared/contract|/work/|\.\./\.\./")
    offenders = []
    for rel in files:
        if rel.endswith(".png") or rel in KNOWN:
            continue
        text = (ROOT / rel).read_text(errors="replace")
        offenders += [f"{rel}: {m.group(0)}" for m in outside.finditer(text)]
    assert offenders == []
