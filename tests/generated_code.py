"""The checked-in generated code as a user gets it: the numpy module imported from its file and the C
compiled into a shared library and called through ctypes (numpy in, numpy out, return codes kept).

Shared by the tests that load generated code, which import every module of it through
`import_module_from` and find every compiler and TeX tool through `find_tool`. Fixtures are imported
by name into the test modules that use them.
"""
import ctypes
import importlib.util
import os
import shutil
import subprocess
import types
from pathlib import Path
from typing import NoReturn

import numpy as np
import pytest
from paths import GENERATED

DOUBLE_P = ctypes.POINTER(ctypes.c_double)
ON_CI = bool(os.environ.get("CI"))

# The header's return codes (generated/c/scara.h), spelled out so that a renumbering fails here.
SCARA_OK, SCARA_UNREACHABLE, SCARA_SINGULAR, SCARA_INVALID_INPUT, SCARA_NON_PHYSICAL = range(5)
RETURNS_CODE = ("inverse_kinematics", "forward_dynamics", "mass_matrix_inverse")


def import_module_from(path, name: str) -> types.ModuleType:
    """The Python file at `path` imported as module `name` (not entered in sys.modules), as a user's
    copy of a generated module would be."""
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot import {path} as a module")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def load_python() -> types.ModuleType:
    """generated/python/scara.py imported from its path."""
    return import_module_from(GENERATED / "python" / "scara.py", "scara_generated")


def unavailable(reason: str, remedy: str = ".ci/run installs it") -> NoReturn:
    """The rule for whatever CI provides (compilers, TeX, sanitizer runtimes, dev extras) and is
    missing: a failure on CI (env CI set), where .ci/run must provide it; a skip with the reason on a
    developer's machine."""
    if ON_CI:
        pytest.fail(f"{reason} on CI ({remedy})")
    pytest.skip(f"{reason} ({remedy})")


def find_tool(name: str) -> str:
    """The path of a tool; where it is missing, `unavailable`."""
    path = shutil.which(name)
    if path is None:
        unavailable(f"{name} is not installed")
    return path


class CLibrary:
    """ctypes front of the generated C. Outputs start as NaN, so an untouched output is visible."""

    def __init__(self, path):
        self.lib = ctypes.CDLL(str(path))
        self.lib.scara_check_parameters.restype = ctypes.c_int
        for name in RETURNS_CODE:
            getattr(self.lib, f"scara_{name}").restype = ctypes.c_int

    def call(self, name, p, *inputs, out_size, elbow=None):
        """(return code or None, output array) of scara_<name>(p, *inputs[, elbow], out)."""
        fn = getattr(self.lib, f"scara_{name}")
        arrays = [np.ascontiguousarray(x, float) for x in (p, *inputs)]
        out = np.full(out_size, np.nan)
        args = [a.ctypes.data_as(DOUBLE_P) for a in arrays]
        if elbow is not None:
            args.append(ctypes.c_int(elbow))
        args.append(out.ctypes.data_as(DOUBLE_P))
        if name not in RETURNS_CODE:
            fn.restype = None
        return fn(*args), out

    def check_parameters(self, p):
        """(return code, bad_link) of scara_check_parameters."""
        bad_link = ctypes.c_int(-1)
        p = np.ascontiguousarray(p, float)
        return self.lib.scara_check_parameters(p.ctypes.data_as(DOUBLE_P), ctypes.byref(bad_link)), bad_link.value

    def paper_params(self, l1, l2, l3, d2, m1, m2, m3, m4, g=9.81):
        """The 56-vector of scara_paper_params."""
        p = np.empty(56)
        self.lib.scara_paper_params(*(ctypes.c_double(v) for v in (l1, l2, l3, d2, m1, m2, m3, m4, g)),
                                    p.ctypes.data_as(DOUBLE_P))
        return p


def compile_library(directory, compiler="cc", flags=("-O2",)):
    """generated/c/scara.c as a shared library built by `compiler` in `directory`."""
    lib = directory / "libscara.so"
    subprocess.run([find_tool(compiler), "-std=c99", *flags, "-shared", "-fPIC", "-o", str(lib),
                    str(GENERATED / "c" / "scara.c"), "-lm"], check=True)
    return CLibrary(lib)


# GCC's optimizers take minutes on megabytes of straight-line generated code (TALOS on a floating
# base: 5 MB of C, 4 min at -O1, 5 s at -O0) and change no result here (no -ffast-math, and C99
# forbids contracting a * b + c across statements): a file above this size is compiled at -O0 when
# it is compiled to be evaluated; the warning checks keep their flags
LARGE_SOURCE = 1_000_000


def optimization(source, flag: str) -> str:
    """`flag` (an -O level), or -O0 for a generated C file above LARGE_SOURCE bytes."""
    return "-O0" if Path(source).stat().st_size > LARGE_SOURCE else flag


def compile_shared(source, out_dir):
    """The C file `source` compiled by cc (-O2, -O0 if large: `optimization`) into a shared library in
    `out_dir`, loaded."""
    compiler = find_tool("cc")
    lib = out_dir / (source.stem + ".so")
    subprocess.run([compiler, "-std=c99", optimization(source, "-O2"), "-shared", "-fPIC", "-o", str(lib), str(source),
                    "-lm"], check=True)
    return ctypes.CDLL(str(lib))


def vector(py, p):
    """A parameter mapping as the C's flat vector, in PARAM_NAMES order."""
    return np.array([float(p[name]) for name in py.PARAM_NAMES])


@pytest.fixture(scope="module")
def py():
    return load_python()


@pytest.fixture(scope="session")
def c(tmp_path_factory):
    return compile_library(tmp_path_factory.mktemp("c"))


@pytest.fixture(scope="session")
def generated(tmp_path_factory):
    """name -> (robot, Python module, C library) of a shipped robot's generated code, each built once
    per session (xdist worker)."""
    from derive.readers.toml import ROBOTS, load

    cache = {}

    def get(name):
        if name not in cache:
            robot = load(ROBOTS / f"{name}.toml").robot
            module = import_module_from(GENERATED / "python" / f"{name}.py", f"{name}_derivatives")
            lib = compile_shared(GENERATED / "c" / f"{name}.c", tmp_path_factory.mktemp(name))
            cache[name] = (robot, module, lib)
        return cache[name]
    return get
