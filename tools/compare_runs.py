"""Compares two output folders of ``simreg-drake walk``: events identical, trajectories within a tolerance.

    python tools/compare_runs.py BEFORE_DIR AFTER_DIR [--tol 1e-9]

``events.csv`` must be byte-identical; ``trajectory.csv`` must have the same
columns and rows, text cells equal and numbers within ``--tol`` (absolute,
in the file's units).  Prints what differs; exit status 0 when the runs
match, 1 when they do not, 2 on a missing file.
"""

import argparse
import csv
import math
import sys
from pathlib import Path


def compare(before: Path, after: Path, tol: float) -> list[str]:
    """The differences between two run folders (empty when they match)."""
    problems = []
    eb, ea = (before / "events.csv").read_bytes(), (after / "events.csv").read_bytes()
    if eb != ea:
        lb, la = eb.decode().splitlines(), ea.decode().splitlines()
        first = next((i for i, (x, y) in enumerate(zip(lb, la)) if x != y), min(len(lb), len(la)))
        problems.append(f"events.csv differs from line {first + 1}: {lb[first:first + 1]} vs {la[first:first + 1]} "
                        f"({len(lb)} vs {len(la)} lines)")
    with open(before / "trajectory.csv", newline="") as fb, open(after / "trajectory.csv", newline="") as fa:
        rb, ra = list(csv.reader(fb)), list(csv.reader(fa))
    if rb[:1] != ra[:1]:
        problems.append(f"trajectory.csv columns differ: {rb[:1]} vs {ra[:1]}")
        return problems
    if len(rb) != len(ra):
        problems.append(f"trajectory.csv has {len(rb) - 1} vs {len(ra) - 1} rows")
    header = rb[0]
    worst, where = 0.0, None
    for i, (x, y) in enumerate(zip(rb[1:], ra[1:]), start=2):
        for name, u, v in zip(header, x, y):
            try:
                fu, fv = float(u), float(v)
            except ValueError:
                if u != v:
                    problems.append(f"trajectory.csv line {i}, {name}: {u!r} vs {v!r}")
                continue
            if math.isnan(fu) and math.isnan(fv):
                continue
            d = abs(fu - fv)
            if not d <= worst:
                worst, where = d, (i, name)
    if worst > tol:
        problems.append(f"trajectory.csv: largest difference {worst:.3g} (line {where[0]}, {where[1]}) > {tol:g}")
    return problems


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("before", type=Path)
    p.add_argument("after", type=Path)
    p.add_argument("--tol", type=float, default=1e-9, help="largest accepted difference of a number (default 1e-9)")
    args = p.parse_args(argv)
    for d in (args.before, args.after):
        for name in ("events.csv", "trajectory.csv"):
            if not (d / name).is_file():
                print(f"compare_runs: {d / name} is missing", file=sys.stderr)
                return 2
    problems = compare(args.before, args.after, args.tol)
    for line in problems:
        print(line)
    print(f"{args.before} vs {args.after}: " + ("match" if not problems else f"{len(problems)} difference(s)"))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
