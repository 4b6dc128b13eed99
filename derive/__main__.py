"""`python -m derive`: derive the SCARA of Padhy (1992) and regenerate everything under generated/.

Prints one line per stage with its time, then a summary of the errata. Output is byte-identical
from run to run (same input, same bytes, under any PYTHONHASHSEED).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from derive.pipeline import diff_tree, generate, write_tree

ROOT = Path(__file__).resolve().parent.parent


def main(argv=None) -> int:
    """Regenerate every output into --out (default generated/); returns the exit code."""
    parser = argparse.ArgumentParser(prog="python -m derive", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "generated", help="output folder (default: generated/)")
    parser.add_argument("--check", action="store_true",
                        help="write nothing; fail with a unified diff if the output folder is not what a fresh run gives")
    args = parser.parse_args(argv)

    print("Deriving the SCARA (Padhy 1992)", flush=True)
    start = time.perf_counter()
    files, stages = generate()
    if args.check:
        diff = diff_tree(args.out, files)
        if diff:
            sys.stdout.write(diff)
            print(f"\n{args.out} is stale or not reproducible: run `make derive` and commit the result.")
            return 1
        print(f"{args.out} is up to date ({len(files)} files).")
        return 0
    write_tree(args.out, files)
    print(f"  {'total':<24} {time.perf_counter() - start:6.2f} s")

    errata = json.loads(files["errata/scara.json"])
    wrong = [e for e in errata["entries"] if e["status"] != "matches"]
    print(f"\n{len(errata['entries'])} printed results checked, {len(wrong)} differ from the derivation:")
    for e in wrong:
        print(f"  {e['label']:<18} {e['status']}")
    print("\noperations per call of the generated functions (mul, add, div; calls):")
    for name, counts in stages.counts.items():
        calls = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()) if k not in ("mul", "add", "div"))
        print(f"  {name:<28} {counts['mul']:4d} {counts['add']:4d} {counts['div']:3d}   {calls}")
    print(f"wrote {len(files)} files to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
