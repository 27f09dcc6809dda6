"""Print how much of every benchmark suite the training data holds, by content.

For each suite and family: the instances, those whose map equals a map training can draw, and
those whose map occurs as a window of a training map of the public datasets
(:mod:`imipath.evaluation.leakage`). Held-out families are marked ``*``.

Usage::

    python benchmarks/leakage.py                       # every suite
    python benchmarks/leakage.py paper_large mp_test   # these
    python benchmarks/leakage.py --data-dir DIR --by-suite
"""

from __future__ import annotations

import argparse
import sys
import time

from imipath.data.sources import default_data_dir
from imipath.evaluation.leakage import suite_leakage
from imipath.evaluation.suites import list_suites, suite_spec


def main(argv: list[str] | None = None) -> int:
    static = [n for n in list_suites() if suite_spec(n).kind not in ("custom", "dynamic")]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("suites", nargs="*", help=f"suites (default: {', '.join(static)})")
    parser.add_argument("--data-dir", default=str(default_data_dir()))
    parser.add_argument("--by-suite", action="store_true", help="one line per suite only")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    print("| suite | family | instances | equal map | window of a training map |")
    print("|---|---|---|---|---|")
    for name in args.suites or static:
        rows = suite_leakage(name, args.data_dir)
        total = sum(r.instances for r in rows)
        equal = sum(r.equal_map for r in rows)
        checked = [r for r in rows if r.seen_window is not None]
        seen = f"{sum(r.seen_window or 0 for r in checked)}" if checked else "-"
        print(f"| **{name}** | all | {total} | {equal} | {seen} |")
        if args.by_suite:
            continue
        for r in rows:
            mark = "*" if r.heldout else ""
            window = "-" if r.seen_window is None else str(r.seen_window)
            print(f"| {name} | {r.family}{mark} | {r.instances} | {r.equal_map} | {window} |")
    print(f"\n* held out of training. {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
