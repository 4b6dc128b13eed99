"""`python -m derive [ROBOT.toml ...] [--out DIR] [--check]`: derive robots and write their code.

Without files it regenerates every robot shipped in derive/robots/ into generated/ (`make
derive`). Prints one line per stage with its time, the errata of the paper when the SCARA is
among them, and the operation counts. Output is byte-identical from run to run.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from derive.model import ModelError
from derive.pipeline import diff_tree, generate, write_tree

ROOT = Path(__file__).resolve().parent.parent


def print_counts(stages) -> None:
    """The operation counts of every generated function, one line each."""
    print("\noperations per call of the generated functions (mul, add, div; calls):")
    for name, counts in stages.counts.items():
        calls = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()) if k not in ("mul", "add", "div"))
        print(f"  {name:<32} {counts['mul']:4d} {counts['add']:4d} {counts['div']:3d}   {calls}")


def main(argv=None) -> int:
    """Regenerate every output into --out (default generated/); returns the exit code."""
    parser = argparse.ArgumentParser(prog="python -m derive", description=__doc__.splitlines()[0])
    parser.add_argument("robots", nargs="*", type=Path, help="robot description files (default: every shipped robot)")
    parser.add_argument("--out", type=Path, default=None, help="output folder (default: generated/, or ./generated "
                        "next to the given files)")
    parser.add_argument("--check", action="store_true",
                        help="write nothing; fail with a unified diff if the output folder is not what a fresh run gives")
    args = parser.parse_args(argv)

    out = args.out or (ROOT / "generated" if not args.robots else Path.cwd() / "generated")
    start = time.perf_counter()
    try:
        files, stages = generate(args.robots or None)
    except ModelError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    args.out = out
    if args.check:
        diff = diff_tree(args.out, files)
        if diff:
            sys.stdout.write(diff)
            print(f"\n{args.out} is stale or not reproducible: run `make derive` and commit the result.")
            return 1
        print_counts(stages)
        print(f"{args.out} is up to date ({len(files)} files).")
        return 0
    write_tree(args.out, files)
    print(f"  {'total':<24} {time.perf_counter() - start:6.2f} s")

    if "errata/scara.json" in files:
        errata = json.loads(files["errata/scara.json"])
        wrong = [e for e in errata["entries"] if e["status"] != "matches"]
        print(f"\n{len(errata['entries'])} printed results of the paper checked, {len(wrong)} differ from the derivation:")
        for e in wrong:
            print(f"  {e['label']:<18} {e['status']}")
    print_counts(stages)
    print(f"wrote {len(files)} files to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
