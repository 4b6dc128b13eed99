"""The generated C compiles warning-free under gcc and clang with the contract's flags, includes
nothing but <math.h>, the example program builds with the README's one command and prints the
paper's torques (the LaTeX documents' build: tests/test_document.py)."""
import re
import subprocess

import numpy as np
import pytest
from generated_code import find_tool, import_module_from
from paths import GENERATED, ROOT

FLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic"]


@pytest.mark.parametrize("compiler", ["gcc", "clang"])
def test_c_compiles_without_a_warning(compiler, tmp_path):
    cc = find_tool(compiler)
    for source in ("scara.c", "example.c"):
        subprocess.run([cc, *FLAGS, "-I", str(GENERATED / "c"), "-c", str(GENERATED / "c" / source),
                        "-o", str(tmp_path / (source + ".o"))], check=True, capture_output=True, text=True)


def test_c_includes_only_math_h():
    for name in ("scara.c", "scara.h"):
        includes = re.findall(r'^#include\s+(\S+)', (GENERATED / "c" / name).read_text(), re.M)
        assert set(includes) <= {"<math.h>", '"scara.h"'}, (name, includes)


def test_example_builds_with_the_readme_command_and_prints_the_paper_torques(tmp_path):
    find_tool("cc")
    readme = (ROOT / "README.md").read_text()
    command = re.search(r"^(cc -std=c99 .*example\.c.*)$", readme, re.M).group(1)
    subprocess.run(command.replace("-o build/scara_example", f"-o {tmp_path / 'scara_example'}"), shell=True, cwd=ROOT,
                   check=True)
    out = subprocess.run([str(tmp_path / "scara_example")], check=True, capture_output=True, text=True).stdout
    tau = np.array([float(v) for v in re.search(r"tau = \[(.*?)\]", out).group(1).split(",")])
    py = import_module_from(GENERATED / "python" / "scara.py", "scara_py")
    p = py.paper_params(0.35, 0.3, 0.2, 0.1, 10.0, 5.0, 0.5, 0.5, 9.81)
    # the paper's closed forms at rest, theta = 0, both accelerations 1 rad/s^2 (section 3.2):
    l1, l2, m1, m2, m3, m4, g = 0.35, 0.3, 10.0, 5.0, 0.5, 0.5, 9.81
    x, y, lam = m2 + m3 + m4, m2 / 2 + m3 + m4, m2 / 3 + m3 + m4
    gamma1 = (l1 ** 2 * (x + m1 / 3) + l2 ** 2 * lam + 2 * l1 * l2 * y) + (l2 ** 2 * lam + l1 * l2 * y)
    gamma2 = (l1 * l2 * y + l2 ** 2 * lam) + l2 ** 2 * lam
    np.testing.assert_allclose(tau, [gamma1, gamma2, -(m3 + m4) * g, 0.0], atol=5e-7)
    np.testing.assert_allclose(tau, py.inverse_dynamics([0, 0, 0.1, 0], [0] * 4, [1, 1, 0, 0], p), atol=5e-7)
