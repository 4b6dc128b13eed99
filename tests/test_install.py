"""The package as a user installs it: the sdist carries what its own tests need, the wheel is built
from the sdist, and installed in a fresh virtual environment (dependencies from PyPI) its
`scara-derive` command turns the README's myarm.toml into C that compiles and Python that imports,
from a folder that has nothing to do with the repository."""
import os
import re
import shutil
import subprocess
import sys
import tarfile

import pytest
from generated_code import find_tool
from paths import ROOT

# both tests share the module's wheel: one xdist worker builds it (make test's --dist loadgroup)
pytestmark = pytest.mark.xdist_group("wheel")

# Not part of the source a user gets: local environments, caches and build output.
IGNORED = shutil.ignore_patterns(".git", ".venv", "build", "dist", "*.egg-info", "__pycache__", ".pytest_cache",
                                 ".hypothesis", ".ipynb_checkpoints", ".mypy_cache", ".ruff_cache")


def venv(path):
    """A fresh virtual environment at `path`; returns its bin folder."""
    subprocess.run([sys.executable, "-m", "venv", str(path)], check=True)
    return path / "bin"


def pip(bin_, *args):
    subprocess.run([str(bin_ / "python"), "-m", "pip", "install", "-q", *args], check=True)


def readme_description() -> str:
    """The README's myarm.toml."""
    found = re.search(r"```toml\n(# myarm\.toml\n.*?)```", (ROOT / "README.md").read_text(), re.S)
    assert found is not None, "the README has no myarm.toml block"
    return found.group(1)


def clean_env() -> dict:
    # nothing of the repository's environment: no PYTHONPATH, no virtualenv of the tests
    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}


@pytest.fixture(scope="module")
def dist(tmp_path_factory):
    """(sdist, wheel) built from a copy of the source tree (the build writes next to its sources)."""
    tmp = tmp_path_factory.mktemp("dist")
    shutil.copytree(ROOT, tmp / "src", ignore=IGNORED)
    tools = venv(tmp / "tools")
    pip(tools, "build")
    # without --sdist/--wheel, build makes the sdist and then the wheel from the unpacked sdist
    subprocess.run([str(tools / "python"), "-m", "build", "--outdir", str(tmp / "out"), str(tmp / "src")], check=True,
                   capture_output=True, env=clean_env())
    (sdist,), (wheel,) = (tmp / "out").glob("*.tar.gz"), (tmp / "out").glob("*.whl")
    return tmp / "src", sdist, wheel


@pytest.mark.slow
def test_the_sdist_carries_the_whole_source_tree(dist):
    src, sdist, _ = dist
    with tarfile.open(sdist) as tar:
        members = {name.split("/", 1)[1] for name in tar.getnames() if "/" in name}
    expected = {p.relative_to(src).as_posix() for p in src.rglob("*") if p.is_file()} - {".gitignore", ".gitattributes"}
    assert sorted(expected - members) == []
    assert {"tests/test_install.py", "generated/MANIFEST.json", "templates/c/robot.h.j2", "docs/conventions.md",
            "LICENSE"} <= members


@pytest.mark.slow
def test_the_installed_wheel_generates_working_code_from_an_unrelated_folder(dist, tmp_path):
    _, _, wheel = dist
    bin_ = venv(tmp_path / "env")
    pip(bin_, str(wheel))
    user = tmp_path / "user"
    user.mkdir()
    (user / "myarm.toml").write_text(readme_description())
    env = clean_env()
    help_text = subprocess.run([str(bin_ / "scara-derive"), "--help"], cwd=user, env=env, check=True,
                               capture_output=True, text=True).stdout
    help_text = " ".join(help_text.split())  # argparse wraps its lines
    assert "without files: ./generated)" in help_text and "site-packages" not in help_text
    run = subprocess.run([str(bin_ / "scara-derive"), "myarm.toml", "--out", "out"], cwd=user, env=env,
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr[-3000:]
    out = user / "out"
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()) == [
        "MANIFEST.json", "c/myarm.c", "c/myarm.h", "latex/myarm.tex", "python/myarm.py"]
    subprocess.run([find_tool("cc"), "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic", "-c",
                    str(out / "c" / "myarm.c"), "-o", str(tmp_path / "myarm.o")], check=True)
    check = ("import sys; sys.path.insert(0, 'out/python'); import myarm; "
             "p = dict.fromkeys(myarm.PARAM_NAMES, 1.0); print(myarm.inverse_dynamics([0.1, 0.2, 0.3], [0] * 3, [0] * 3, p))")
    tau = subprocess.run([str(bin_ / "python"), "-c", check], cwd=user, env=env, check=True, capture_output=True,
                         text=True).stdout
    assert tau.startswith("[")
    # the toolkit came from the wheel, not from the repository
    where = subprocess.run([str(bin_ / "python"), "-c", "import derive; print(derive.__file__)"], cwd=user, env=env,
                           check=True, capture_output=True, text=True).stdout
    assert "site-packages" in where and str(ROOT) not in where
