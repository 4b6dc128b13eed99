"""Gauss's three-multiplication rotations (`derive.algorithms.customized.Recursion.gauss`) against the plain
four-multiplication ones: a robot's inverse dynamics generated both ways (prefixes NAMEgauss and
NAMEplain), checked against each other and the shipped generated C, and timed in one C process
(interleaved repetitions, medians) with the flag sets of make bench. Fewer multiplications are not
always faster: the extra additions lengthen the dependency chains.

    .venv/bin/python benchmarks/gauss_variant.py [robot]     # default puma560
"""
from __future__ import annotations

import pathlib
import subprocess
import sys
import tempfile
import tomllib

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from derive import backends  # noqa: E402
from derive.algorithms import customized  # noqa: E402
from derive.app import Stages, derive_robot  # noqa: E402
from derive.readers.toml import ROBOTS, parse  # noqa: E402

sys.path.insert(0, str(ROOT / "benchmarks"))
import harness  # noqa: E402

DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "A.h"
#include "B.h"
#include "S.h"
#define N 512
#define REPS 41
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
static double q[N * NQ], qd[N * NQ], qdd[N * NQ], out[N * NQ], p[NP + 1];
static int cmp(const void *a, const void *b) { double x = *(const double *)a, y = *(const double *)b; return x < y ? -1 : x > y; }
typedef void (*F)(const double *, const double *, const double *, const double *, double *);
static double run(F f, long passes)
{
    double t0 = now();
    for (long r = 0; r < passes; ++r)
        for (int i = 0; i < N; ++i) f(p, q + NQ * i, qd + NQ * i, qdd + NQ * i, out + NQ * i);
    return now() - t0;
}
int main(void)
{
    F fs[3] = {FA, FB, FS};
    double ns[3][REPS], worst = 0, a[NQ], b[NQ];
    srand(3);
    for (int i = 0; i < N * NQ; ++i) {
        q[i] = 6.28 * rand() / RAND_MAX - 3.14; qd[i] = 2.0 * rand() / RAND_MAX - 1; qdd[i] = 2.0 * rand() / RAND_MAX - 1;
    }
    for (int i = 0; i < NP; ++i) p[i] = 0.5 + 1.0 * rand() / RAND_MAX;
    for (int i = 0; i < N; ++i)
        for (int k = 1; k < 3; ++k) {
            fs[0](p, q + NQ * i, qd + NQ * i, qdd + NQ * i, a);
            fs[k](p, q + NQ * i, qd + NQ * i, qdd + NQ * i, b);
            for (int j = 0; j < NQ; ++j) worst = fmax(worst, fabs(a[j] - b[j]) / fmax(1, fabs(a[j])));
        }
    for (int r = 0; r < REPS; ++r)
        for (int k = 0; k < 3; ++k) ns[k][r] = run(fs[k], 60) / (60.0 * N) * 1e9;
    for (int k = 0; k < 3; ++k) qsort(ns[k], REPS, sizeof(double), cmp);
    printf("%.1e %.1f %.1f %.1f\n", worst, ns[0][REPS / 2], ns[1][REPS / 2], ns[2][REPS / 2]);
    return worst < 1e-10 ? 0 : 3;
}
"""


def variant(name: str, gauss: bool, folder: pathlib.Path) -> dict:
    """Generate NAME{gauss|plain}'s C into `folder`; its inverse_dynamics operation count."""
    init = customized.Recursion.__init__

    def patched(self, *args, **kwargs):
        init(self, *args, **kwargs)
        self.gauss = gauss
    setattr(customized.Recursion, "__init__", patched)  # noqa: B010 (mypy forbids assigning a method)
    try:
        data = tomllib.loads((ROBOTS / f"{name}.toml").read_text())
        data["name"] = prefix = f"{name}{'gauss' if gauss else 'plain'}"
        stages = Stages(verbose=False)
        files = derive_robot(parse(data), stages, targets=[b for b in backends.BACKENDS if b.name == "C"])
    finally:
        setattr(customized.Recursion, "__init__", init)  # noqa: B010
    for suffix in ("c", "h"):
        (folder / f"{prefix}.{suffix}").write_text(files[f"c/{prefix}.{suffix}"])
    return stages.counts[f"{prefix}_inverse_dynamics"]


def measure(name: str = "puma560") -> dict:
    """{"counts": {True: Gauss's, False: plain inverse_dynamics counts}, "ns": {flag label: (Gauss,
    plain, shipped) medians}, "worst": largest relative difference between them}."""
    tools = harness.toolchain()
    counts: dict = {}
    ns: dict = {}
    worst_seen = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(tmp)
        counts.update({g: variant(name, g, folder) for g in (True, False)})
        for suffix in ("c", "h"):
            (folder / f"{name}.{suffix}").write_text((ROOT / "generated" / "c" / f"{name}.{suffix}").read_text())
        upper = name.upper()
        driver = DRIVER.replace('"A.h"', f'"{name}gauss.h"').replace('"B.h"', f'"{name}plain.h"').replace(
            '"S.h"', f'"{name}.h"')
        (folder / "driver.c").write_text(driver)
        defines = [f"-DNQ={upper}_NQ", f"-DNP={upper}_NP", f"-DFA={name}gauss_inverse_dynamics",
                   f"-DFB={name}plain_inverse_dynamics", f"-DFS={name}_inverse_dynamics"]
        for label, flags in harness.FLAG_SETS.items():
            objects = []
            for stem in (f"{name}gauss", f"{name}plain", name):
                subprocess.run([tools.cc, "-std=c99", *flags, "-c", folder / f"{stem}.c", "-o", folder / f"{stem}.o"],
                               check=True)
                objects.append(folder / f"{stem}.o")
            binary = folder / f"driver_{label}"
            subprocess.run([tools.cc, "-std=c99", *flags, *defines, "-I", folder, folder / "driver.c", *objects, "-lm",
                            "-o", binary], check=True)
            worst, gauss, plain, shipped = subprocess.run([binary], capture_output=True, text=True,
                                                          check=True).stdout.split()
            ns[label] = (float(gauss), float(plain), float(shipped))
            worst_seen = max(worst_seen, float(worst))
    return {"counts": counts, "ns": ns, "worst": worst_seen}


def lines(name: str, result: dict) -> list:
    """The report's lines for `measure(name)`."""
    g, p = result["counts"][True], result["counts"][False]
    out = [f"{name} inverse_dynamics: Gauss {g['mul']} mul / {g['add']} add, plain {p['mul']} mul / {p['add']} add"]
    out += [f"- {harness.FLAG_TEXT[label]}: Gauss {a:.1f} ns, plain {b:.1f} ns, the shipped generated C {c:.1f} ns"
            for label, (a, b, c) in result["ns"].items()]
    return out + [f"- the three agree to {result['worst']:.1e} relative on the pool"]


def main(name: str = "puma560") -> None:
    print("\n".join(lines(name, measure(name))))


if __name__ == "__main__":
    main(*sys.argv[1:])
