"""The generated C under AddressSanitizer and UndefinedBehaviorSanitizer, with gcc and with clang:
tests/sanitize/exercise.c calls every function with valid, boundary, NaN/Inf, singular and
unreachable inputs and bad elbow values, every argument in a heap block of exactly its size.

Where a compiler lacks the sanitizer runtime (clang needs Debian's libclang-rt-dev) the test is
skipped with the reason; on CI (env CI set) that is a failure, since .ci/run installs it. Two
deliberately broken programs show that each sanitizer is live and makes the run fail loudly.
"""
import os
import re
import subprocess

import pytest
from generated_code import find_tool, unavailable
from paths import GENERATED, ROOT

SANITIZE = ["-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g", "-fno-omit-frame-pointer"]
FLAGS = ["-std=c99", "-O1", "-Wall", "-Wextra", "-pedantic", *SANITIZE]
ENV = {**os.environ, "ASAN_OPTIONS": "detect_leaks=1:halt_on_error=1:abort_on_error=0",
       "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1"}
EXERCISE = ROOT / "tests" / "sanitize" / "exercise.c"
COMPILERS = ["gcc", "clang"]
pytestmark = pytest.mark.slow  # instrumented builds with two compilers: CI's rigour, not the developer's loop

PROBE = "int main(void) { return 0; }\n"
# inverse dynamics reads p[SCARA_P_IA4], the last entry, from a block one double short:
# AddressSanitizer must stop it
OUT_OF_BOUNDS = """#include <stdlib.h>
#include "scara.h"
int main(void) {
    double *p = calloc(SCARA_NP - 1, sizeof *p), q[4] = {0}, tau[4];
    scara_inverse_dynamics(p, q, q, q, tau);
    free(p);
    return 0;
}
"""
# signed overflow: UndefinedBehaviorSanitizer must stop it
SIGNED_OVERFLOW = """#include <limits.h>
int main(int argc, char **argv) { int x = INT_MAX; (void)argv; x += argc; return x == 0; }
"""


def _sanitizing_compiler(name, directory):
    """The compiler's path, once a trivial program built with the sanitizer flags links and runs."""
    cc = find_tool(name)
    source, binary = directory / "probe.c", directory / "probe"
    source.write_text(PROBE)
    build = subprocess.run([cc, *SANITIZE, str(source), "-o", str(binary)], capture_output=True, text=True)
    run = subprocess.run([str(binary)], capture_output=True, text=True, env=ENV) if build.returncode == 0 else None
    if build.returncode != 0 or run.returncode != 0:
        log = (build.stderr if build.returncode != 0 else run.stderr).strip().splitlines()
        reason = f"{name} cannot build or run with {SANITIZE[0]}: {log[0] if log else '?'}"
        unavailable(reason, "install libclang-rt-dev, as .ci/run does")
    return cc


class Sanitized:
    """One compiler with the sanitizer flags and generated/c/scara.c compiled once by it."""

    def __init__(self, cc, directory):
        self.cc, self.directory = cc, directory
        self.scara = directory / "scara.o"
        self._run_compiler("-c", str(GENERATED / "c" / "scara.c"), "-o", str(self.scara))

    def _run_compiler(self, *args):
        build = subprocess.run([self.cc, *FLAGS, "-I", str(GENERATED / "c"), *args], capture_output=True, text=True)
        assert build.returncode == 0, build.stderr

    def build(self, source, name):
        """An executable of `source` linked with the sanitized scara.o."""
        binary = self.directory / name
        self._run_compiler(str(source), str(self.scara), "-lm", "-o", str(binary))
        return binary


# each compiler's instrumented scara.o is built once, on one xdist worker
@pytest.fixture(scope="module", params=[pytest.param(cc, marks=pytest.mark.xdist_group(f"sanitize-{cc}")) for cc in COMPILERS])
def sanitized(request, tmp_path_factory):
    directory = tmp_path_factory.mktemp(request.param)
    return Sanitized(_sanitizing_compiler(request.param, directory), directory)


def test_generated_c_under_address_and_undefined_sanitizers(sanitized):
    run = subprocess.run([str(sanitized.build(EXERCISE, "exercise"))], capture_output=True, text=True, env=ENV,
                         timeout=120)
    report = re.search(r"exercise: (\d+) checks, (\d+) failed", run.stdout)
    assert run.returncode == 0 and report and report.group(2) == "0", run.stdout + run.stderr[-4000:]
    assert int(report.group(1)) > 10000
    assert "runtime error" not in run.stderr and "Sanitizer" not in run.stderr, run.stderr[-4000:]


@pytest.mark.parametrize("program, sanitizer", [(OUT_OF_BOUNDS, "AddressSanitizer"),
                                                (SIGNED_OVERFLOW, "runtime error: signed integer overflow")])
def test_a_deliberate_bug_fails_loudly(sanitized, program, sanitizer, tmp_path):
    source = tmp_path / "broken.c"
    source.write_text(program)
    run = subprocess.run([str(sanitized.build(source, f"broken_{len(program)}"))], capture_output=True, text=True,
                         env=ENV, timeout=60)
    assert run.returncode != 0 and sanitizer in run.stderr, run.stderr[-2000:]
