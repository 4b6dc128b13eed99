"""C++ code includes every generated header (extern "C" guards) and links against the C objects,
under g++ and clang++: one program calls each robot's mass matrix, sized by its NQ and NP macros,
and agrees with the generated Python."""
import subprocess

import numpy as np
import pytest
from generated_code import find_tool, import_module_from
from paths import GENERATED

ROBOTS = sorted(p.stem for p in (GENERATED / "c").glob("*.h"))
CXXFLAGS = ["-std=c++11", "-O1", "-Wall", "-Wextra", "-Werror", "-pedantic"]


def program() -> str:
    """A C++ program printing, per robot, M(q) at q_k = 0.1 (k + 1) with every parameter 0.5 + 0.01 k."""
    lines = ["#include <cstdio>"] + [f'#include "{r}.h"' for r in ROBOTS] + ["int main() {"]
    for r in ROBOTS:
        R = r.upper()
        lines += ["    {",
                  f"        double p[{R}_NP], q[{R}_NQ], M[{R}_NQ * {R}_NQ];",
                  f"        for (int k = 0; k < {R}_NP; ++k) p[k] = 0.5 + 0.01 * k;",
                  f"        for (int k = 0; k < {R}_NQ; ++k) q[k] = 0.1 * (k + 1);",
                  f"        {r}_mass_matrix(p, q, M);",
                  f'        std::printf("{r}");',
                  f'        for (int k = 0; k < {R}_NQ * {R}_NQ; ++k) std::printf(" %.17g", M[k]);',
                  '        std::printf("\\n");',
                  "    }"]
    return "\n".join(lines + ["    return 0;", "}"]) + "\n"


def python_mass_matrix(robot: str) -> np.ndarray:
    """The generated Python's M at the program's q and parameters, row-major."""
    module = import_module_from(GENERATED / "python" / f"{robot}.py", f"{robot}_cpp_check")
    p = {name: 0.5 + 0.01 * k for k, name in enumerate(module.PARAM_NAMES)}
    return module.mass_matrix(0.1 * np.arange(1, module.NQ + 1), p).ravel()


def test_headers_have_c_linkage_guards():
    for robot in ROBOTS:
        text = (GENERATED / "c" / f"{robot}.h").read_text()
        assert '#ifdef __cplusplus\nextern "C" {' in text and text.count("#ifdef __cplusplus") == 2, robot


@pytest.mark.parametrize("cc, cxx", [("gcc", "g++"), ("clang", "clang++")])
def test_cpp_includes_every_header_and_links_the_c(cc, cxx, tmp_path):
    cc, cxx = find_tool(cc), find_tool(cxx)
    objects = []
    for robot in ROBOTS:
        objects.append(tmp_path / f"{robot}.o")
        subprocess.run([cc, "-std=c99", "-O1", "-c", str(GENERATED / "c" / f"{robot}.c"), "-o", str(objects[-1])],
                       check=True)
    (tmp_path / "main.cpp").write_text(program())
    build = subprocess.run([cxx, *CXXFLAGS, "-I", str(GENERATED / "c"), str(tmp_path / "main.cpp"),
                            *map(str, objects), "-lm", "-o", str(tmp_path / "main")], capture_output=True, text=True)
    assert build.returncode == 0, build.stderr[-3000:]
    out = subprocess.run([str(tmp_path / "main")], check=True, capture_output=True, text=True).stdout
    rows = dict(line.split(" ", 1) for line in out.splitlines())
    assert sorted(rows) == ROBOTS
    for robot in ROBOTS:
        np.testing.assert_allclose(np.array(rows[robot].split(), float), python_mass_matrix(robot), rtol=1e-12,
                                   atol=1e-12, err_msg=robot)
