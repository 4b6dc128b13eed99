"""The wall-clock budgets that used to be assertions in the tests, timed where a time belongs: in `make
bench`, on an idle machine (a test's clock fails on a busy machine and says nothing on a fast one).
The tests keep a machine-independent guard for each (tests/operation_bounds.py, step counts).

Each budget's time is the median of RUNS runs in this process (the median leaves out the first run's
imports). Prints one line per budget and exits 1 if any median exceeds its budget.

    .venv/bin/python benchmarks/budgets.py [--runs N] [--only SUBSTRING]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import cast

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT))

RUNS = 3


def _base_parameters(robot):
    from derive.algorithms.base_parameters import base_parameters

    return lambda: base_parameters(robot)


def _derive(path, urdf=None):
    from derive.app import derive_all

    return lambda: derive_all([path], verbose=False, urdf=urdf)


def budgets(folder: Path) -> list:
    """(what, seconds allowed, where the budget comes from, the job) of every budget."""
    import test_base_parameters as tbp
    import test_big_robots as tbr
    import test_urdf_reader as tur
    from urdf_robots import URDFS, urdf_path

    from derive.readers.toml import ROBOTS, load
    from derive.readers.urdf import MAX_TREE, load_urdf

    jobs = [(f"base_parameters({p.stem})", 5.0, "tests/test_base_parameters.py, every shipped robot",
             _base_parameters(load(p).robot)) for p in sorted(ROBOTS.glob("*.toml"))]
    jobs.append(("base_parameters(7-joint arm, five symbolic lengths)", 10.0, "test_symbolic_seven_joint_arm",
                 _base_parameters(tbp.symbolic_arm())))
    jobs.append(("base_parameters(7-joint URDF-style arm, float rotations)", 10.0,
                 "test_float_rotations_fall_back_to_numerics", _base_parameters(tbp.urdf_arm()[0])))
    arm7 = tbr.description_file(folder)
    jobs.append(("derive the calibrated 7-joint arm", 15.0, "issue 14 (the test allowed 90 s)", _derive(arm7)))
    for name, (relative, options) in sorted(URDFS.items()):
        urdf = {"name": name, **cast(dict, options)}  # options: str -> str or list
        jobs.append((f"derive {name} (URDF)", 15.0, "issue 15 (the test allowed 60 s)", _derive(urdf_path(relative), urdf)))
    chain = [tur.link("base"), tur.link("l1"), tur.joint("j1", "revolute", "base", "l1")]
    turned = '<origin xyz="0.1 0.2 0.3" rpy="0.3 0.2 0.1"/>'
    for k in range(MAX_TREE - 2):
        chain += [tur.link(f"f{k}", origin=turned),
                  tur.joint(f"k{k}", "fixed", f"f{k - 1}" if k else "l1", f"f{k}", turned)]
    tree = tur.write(folder, tur.document(*chain))
    jobs.append((f"read a URDF of {MAX_TREE} links", 30.0, "test_the_largest_tree_is_read_in_bounded_time",
                 lambda: load_urdf(tree)))
    return jobs


def median_seconds(job, runs: int) -> float:
    """The median wall time of `runs` calls of job()."""
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        job()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=RUNS)
    parser.add_argument("--only", default="", help="time only the budgets whose name contains this")
    args = parser.parse_args()
    over = 0
    with tempfile.TemporaryDirectory() as tmp:
        for what, allowed, source, job in budgets(Path(tmp)):
            if args.only not in what:
                continue
            seconds = median_seconds(job, args.runs)
            verdict = "ok" if seconds <= allowed else "OVER"
            over += seconds > allowed
            print(f"{what:<60} {seconds:7.2f} s  (budget {allowed:.0f} s, {source}): {verdict}", flush=True)
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
