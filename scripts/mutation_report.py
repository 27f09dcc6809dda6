"""Per-module counts of a finished mutmut run (scripts/mutation.sh; docs/robustness.md).

Reads the ``*.py.meta`` files mutmut leaves under its ``mutants/`` folder and prints, for every
mutated module, the mutants, how many were killed (a failing test or a timeout), survived or had
no test reaching them, and the kill rate (killed / all mutants: a mutant no test reaches counts as
a survivor). ``--survivors`` also lists the surviving mutants' names (``mutmut show NAME`` prints
the change).

    python scripts/mutation_report.py [MUTANTS_DIR] [--survivors]
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from pathlib import Path

KILLED = {1, 3, 36, 24, -24, 152, 255, 37}
"""mutmut's exit codes of a caught mutant (a test failed, pytest failed, a timeout)."""
NO_TESTS = {5, 33}
SURVIVED = {0}


def _status(code: int | None) -> str:
    if code is None:
        return "not checked"
    if code in KILLED:
        return "killed"
    if code in SURVIVED:
        return "survived"
    if code in NO_TESTS:
        return "no tests"
    return "other"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mutants", nargs="?", default="mutants", type=Path)
    parser.add_argument("--survivors", action="store_true", help="list the surviving mutants")
    args = parser.parse_args()
    total: Counter[str] = Counter()
    survivors: list[str] = []
    print(
        f"{'module':<36} {'mutants':>7} {'killed':>6} {'survived':>8} {'no tests':>8} {'rate':>7}"
    )
    for meta in sorted(args.mutants.rglob("*.py.meta")):
        codes = json.loads(meta.read_text(encoding="utf-8"))["exit_code_by_key"]
        if not codes:
            continue
        counts = Counter(_status(code) for code in codes.values())
        survivors += sorted(k for k, c in codes.items() if _status(c) in ("survived", "no tests"))
        total += counts
        module = meta.relative_to(args.mutants).as_posix().removesuffix(".meta")
        n = len(codes)
        print(
            f"{module:<36} {n:>7} {counts['killed']:>6} {counts['survived']:>8} "
            f"{counts['no tests']:>8} {100.0 * counts['killed'] / n:>6.1f}%"
        )
        for status in ("not checked", "other"):
            if counts[status]:
                print(f"    {counts[status]} {status}")
    n = sum(total.values())
    if n:
        print(
            f"{'all':<36} {n:>7} {total['killed']:>6} {total['survived']:>8} "
            f"{total['no tests']:>8} {100.0 * total['killed'] / n:>6.1f}%"
        )
    if args.survivors:
        print("\n".join(survivors))


if __name__ == "__main__":
    main()
