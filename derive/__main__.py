"""`scara-derive [ROBOT.toml | ROBOT.urdf ...] [--out DIR] [--check] [--force] [--name NAME]
[--base LINK] [--tip LINK] [--lock JOINT]... [--free JOINT] [--tree] [--floating] [--frame LINK]...
[--strict | --repair]` (or `python -m derive`): derive robots and write their C, Python and LaTeX.

Without files it derives every robot shipped with the toolkit (`make derive`). Prints one line per
stage with its time, what plug-ins report (a paper's errata) and the operation counts. Output is
byte-identical from run to run. It writes only the files it generates, each atomically, and
replaces or removes only files that its record in DIR/MANIFEST.json says it wrote and that nobody
changed since; a run that fails writes nothing.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from derive.app import Stages, derive_all
from derive.model import ModelError
from derive.output import OutputError, Plan, diff_tree, plan_tree, write_tree

ROOT = Path(__file__).resolve().parent.parent


def source_checkout() -> Path | None:
    """The repository this package runs from, if it runs from one (not from an installed wheel)."""
    return ROOT if (ROOT / "pyproject.toml").is_file() and (ROOT / "templates").is_dir() else None


def default_out(robots: list) -> Path:
    """Where output goes without --out: ./generated; for the shipped robots run from a source
    checkout, the checkout's generated/ (what `make derive` regenerates)."""
    checkout = source_checkout()
    return checkout / "generated" if checkout and not robots else Path("generated")


def print_counts(stages: Stages) -> None:
    """The operation counts of every generated function, one line each."""
    print("\noperations per call of the generated functions (mul, add, div; calls):")
    for name, counts in stages.counts.items():
        calls = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()) if k not in ("mul", "add", "div"))
        print(f"  {name:<32} {counts['mul']:4d} {counts['add']:4d} {counts['div']:3d}   {calls}")


def parser() -> argparse.ArgumentParser:
    """The command line, its help stating the real default output folder."""
    out = default_out([])
    shipped_out = str(out) if out.is_absolute() else f"./{out}"
    parser = argparse.ArgumentParser(prog="scara-derive", description="Derive robots' kinematics and dynamics and "
                                     "write their C, Python and LaTeX (also run as `python -m derive`).",
                                     epilog=__doc__.split("\n\n")[1].replace("\n", " "))
    parser.add_argument("robots", nargs="*", type=Path, help="robot description files (default: every shipped robot)")
    parser.add_argument("--out", type=Path, default=None,
                        help=f"output folder (default: ./generated; without files: {shipped_out}). Other files "
                        "there, and other robots' files, are left alone")
    parser.add_argument("--check", action="store_true",
                        help="write nothing; fail with a unified diff if writing would change the output folder")
    parser.add_argument("--force", action="store_true",
                        help="overwrite files at the output paths that the tool does not recognise as its own")
    urdf = parser.add_argument_group("URDF files", "the serial chain to derive from a URDF's tree")
    urdf.add_argument("--name", help="prefix of the generated code (default: the URDF's robot name, made an identifier)")
    urdf.add_argument("--base", metavar="LINK", help="the chain's first link, fixed (default: the root link)")
    urdf.add_argument("--tip", metavar="LINK", help="the chain's last link, whose frame the kinematics give "
                      "(default: the one leaf the moving joints reach)")
    urdf.add_argument("--lock", metavar="JOINT", action="append", default=[],
                      help="hold this joint at 0, lumping what it carries into its parent (repeatable)")
    urdf.add_argument("--free", metavar="JOINT",
                      help="a 7-joint arm's free joint (its name, or its number from 1), whose value the closed-form "
                      "inverse kinematics takes as its argument `free` (default: none)")
    urdf.add_argument("--tree", action="store_true",
                      help="every moving joint of the tree (no --tip), numbered as Pinocchio numbers them: the "
                      "dynamics over the tree")
    urdf.add_argument("--floating", action="store_true",
                      help="a tree on a floating base (Pinocchio's free-flyer: q = [x, y, z, qx, qy, qz, qw, joints])")
    urdf.add_argument("--frame", metavar="LINK", action="append", dest="frames", default=None,
                      help="a link whose pose and Jacobians a tree's code computes (repeatable; default: every leaf "
                      "link a moving joint carries, the feet)")
    judging = urdf.add_mutually_exclusive_group()
    judging.add_argument("--strict", action="store_true",
                         help="refuse non-physical inertial data on a lumped link (default: lump it, with a "
                         "warning; clamp it when it is within 1e-6 of physical)")
    judging.add_argument("--repair", action="store_true",
                         help="clamp every non-physical inertia the chain uses to the nearest physical one, a "
                         "moving link's included (default: refuse a moving link's), and report it")
    return parser


def urdf_options(args: argparse.Namespace) -> dict:
    """The URDF options given on the command line (derive.readers.read)."""
    return {k: getattr(args, k) for k in ("name", "base", "tip", "lock", "strict", "repair", "tree", "floating",
                                          "frames", "free") if getattr(args, k)}


def main(argv: list[str] | None = None) -> int:
    """Derive, then write into (or --check) the output folder; returns the exit code."""
    args = parser().parse_args(argv)
    out = args.out or default_out(args.robots)
    start = time.perf_counter()
    try:
        if out.exists() and not out.is_dir():  # before deriving, which takes seconds (plan_tree checks it too)
            raise OutputError(f"--out {out} is a file, not a folder")
        options = urdf_options(args)
        if options and len(args.robots) != 1:
            raise ModelError(f"{', '.join('--' + k for k in options)} apply to one URDF file; "
                             f"{len(args.robots)} files were given")
        run, stages = derive_all(args.robots or None, urdf=options)
        plan = plan_tree(out, run, force=args.force or args.check)  # --check reports what is in the way
        if args.check:
            return check(plan, stages)
        write_tree(plan)
    except (ModelError, OutputError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # e.g. no permission or a full disk: every file is either old or new
        print(f"error: writing {out}: {err}", file=sys.stderr)
        return 1
    print(f"  {'total':<24} {time.perf_counter() - start:6.2f} s")
    if stages.notes:
        print("\n" + "\n".join(stages.notes))
    print_counts(stages)
    for rel in plan.kept:
        print(f"kept {out / rel}: no longer generated, but changed since it was written (no longer recorded)")
    print(f"wrote {len(plan.writes)} of {len(run.files) + 1} files to {out}, removed {len(plan.removals)} stale")
    return 0


def check(plan: Plan, stages: Stages) -> int:
    """--check: 0 if writing the plan would change nothing in its folder, else 1 with the diff."""
    diff = diff_tree(plan.out, plan.tree)
    if diff:
        sys.stdout.write(diff)
        print(f"\n{plan.out} is stale or not reproducible: run `make derive` and commit the result.")
        return 1
    print_counts(stages)
    print(f"{plan.out} is up to date ({len(plan.tree)} files).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
