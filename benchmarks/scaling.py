"""The scaling table: derive time and inverse-dynamics multiplications of synthetic chains.

For each chain (benchmarks/chains.py: n joints, right-angle or calibrated twists, numeric or
symbolic inertia) one fresh process runs the code-generation stages of `python -m derive`
(function specs, one CSE per function, grouped parameters) and reports their wall time, the
operation count of inverse_dynamics and the process's peak RSS. A fresh process per chain keeps
caches and memory of one chain out of the next one's figures.

    .venv/bin/python benchmarks/scaling.py            # 2..12 joints, all four kinds
    .venv/bin/python benchmarks/scaling.py 3 7 12     # chosen sizes
    .venv/bin/python benchmarks/scaling.py --write    # 2, 3, 5, 7, 9, 12 into benchmarks/SCALING.md (make bench shows it)
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
KINDS = (("right", "numeric"), ("random", "numeric"), ("right", "symbolic"), ("random", "symbolic"))

_CHILD = r"""
import json, resource, sys, time
sys.path.insert(0, "benchmarks")
from chains import chain_description
from derive.readers.toml import parse
from derive.lowering import cse_program, function_specs, grouped_inverse_dynamics
from derive.ir import operation_count
n, twists, inertia = int(sys.argv[1]), sys.argv[2], sys.argv[3]
robot = parse(chain_description(n, twists, inertia)).robot
t0 = time.perf_counter()
programs = [cse_program(s, robot) for s in function_specs(robot)]
programs += list(grouped_inverse_dynamics(robot))
seconds = time.perf_counter() - t0
counts = {p.spec.name: operation_count(p) for p in programs}
print(json.dumps({"seconds": seconds, "mul": counts["inverse_dynamics"]["mul"],
                  "grouped_mul": counts["inverse_dynamics_grouped"]["mul"],
                  "rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def measure(n: int, twists: str, inertia: str, timeout: float = 600) -> dict | None:
    """One chain's figures, or None if it did not finish within `timeout` seconds."""
    try:
        run = subprocess.run([sys.executable, "-c", _CHILD, str(n), twists, inertia], cwd=ROOT, capture_output=True,
                             text=True, timeout=timeout, check=True)
    except subprocess.TimeoutExpired:
        return None
    return json.loads(run.stdout.strip().splitlines()[-1])


def table(sizes) -> str:
    """The markdown table, one row per chain size, one column pair per kind."""
    head = "| joints | " + " | ".join(f"{t} twists, {i} inertia: s / mul (grouped) / MiB" for t, i in KINDS) + " |"
    lines = [head, "|" + "---|" * (len(KINDS) + 1)]
    for n in sizes:
        cells = []
        for twists, inertia in KINDS:
            r = measure(n, twists, inertia)
            cells.append("timeout" if r is None else
                         f"{r['seconds']:.1f} / {r['mul']} ({r['grouped_mul']}) / {r['rss_mib']:.0f}")
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
        print(lines[-1], flush=True)
    return "\n".join(lines)


def write(sizes) -> None:
    """Measure the table and write it, dated, to benchmarks/SCALING.md (make bench includes it)."""
    import datetime

    text = table(sizes)
    date = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    (ROOT / "benchmarks" / "SCALING.md").write_text(f"Measured {date} by `benchmarks/scaling.py --write`:\n\n{text}\n")


if __name__ == "__main__":
    if sys.argv[1:] == ["--write"]:
        write((2, 3, 5, 7, 9, 12))
    else:
        sizes = [int(a) for a in sys.argv[1:]] or list(range(2, 13))
        print(table(sizes))
