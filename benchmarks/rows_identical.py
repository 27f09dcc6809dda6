"""Every benchmark row of every registered planner, times aside: dump, then compare two dumps.

Static planners run on the stored suites ``fov`` and ``large``, the dynamic planners
(``dynamic_*``) on the ``dynamic`` suite, through the benchmark runner with one worker and the
first ``--limit`` instances (default 20). A row keeps every field but the wall times, so two
dumps of the same code are equal; a refactor that changes no behaviour leaves them equal.

A dump made before the scene suites ran through the benchmark runner holds the dynamic rows in
their old form (``apl``, ``explored``, ``collisions``, ...) and the static rows without ``waits``;
:func:`compare` reads such rows in the runner's form and compares the fields both forms have.

    python benchmarks/rows_identical.py --out /tmp/rows_before.json
    python benchmarks/rows_identical.py --compare /tmp/rows_before.json /tmp/rows_after.json
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from imipath.planners import available_planners

STATIC_SUITES = ("fov", "large")
DYNAMIC_SUITE = "dynamic"
TIME_FIELDS = frozenset({"time_s", "time_per_step_s"})
"""Row fields left out: wall-clock times differ between any two runs."""


def _rows(suite_name: str, planners: list[str], limit: int, out: Path) -> list[dict]:
    from imipath.evaluation.builders import load_suite
    from imipath.evaluation.runner import read_instances, run_bench

    run_bench(load_suite(suite_name).head(limit), planners, out, workers=1, restart=True)
    return [r.to_row() for r in read_instances(out / "instances.csv")]


def _runner_form(row: dict[str, Any]) -> dict[str, Any]:
    """A row of an older dump in the runner's form (cells as ``instances.csv`` writes them)."""
    if "apl" not in row:
        return row if "waits" in row else {**row, "waits": "0"}
    cells = {
        "suite": row["suite"],
        "instance": str(row["index"]),
        "planner": row["planner"],
        "status": row["status"],
        "length": repr(float(row["apl"])),
        "explored": str(row["explored"]),
        "steps": str(row["steps"]),
        "waits": str(row["waits"]),
    }
    if (row["status"] == "collision") != bool(row["collisions"]):
        cells["status"] += " (collisions disagree)"
    return cells


def _key(row: dict[str, Any]) -> str:
    return "|".join(str(row[k]) for k in ("suite", "planner", "instance"))


def dump(limit: int, planners: list[str] | None) -> dict[str, dict[str, Any]]:
    """``{suite|planner|instance: row without times}`` over every registered planner."""
    names = planners or available_planners()
    static = [n for n in names if not n.startswith("dynamic_")]
    dynamic = [n for n in names if n.startswith("dynamic_")]
    rows: dict[str, dict[str, Any]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        runs = [(suite, static) for suite in STATIC_SUITES if static]
        runs += [(DYNAMIC_SUITE, dynamic)] if dynamic else []
        for suite, names in runs:
            t0 = time.perf_counter()
            for row in _rows(suite, names, limit, Path(tmp) / suite):
                rows[_key(row)] = {k: v for k, v in row.items() if k not in TIME_FIELDS}
            print(f"{suite}: {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    return rows


def compare(a: dict[str, Any], b: dict[str, Any], *, subset: bool = False) -> int:
    """Print the rows that differ or exist on one side only; the exit code (0: all identical).

    Rows are compared on the fields both have (see the module docstring).
    With ``subset``, B may hold fewer instances (a smaller ``--limit``): A's rows missing from B
    are counted, not failed.
    """
    a = {k: _runner_form(v) for k, v in a.items()}
    b = {k: _runner_form(v) for k, v in b.items()}
    differ = [
        k
        for k in sorted(a.keys() & b.keys())
        if any(a[k][f] != b[k][f] for f in a[k].keys() & b[k].keys())
        or not ({"suite", "planner", "status", "length"} <= a[k].keys() & b[k].keys())
    ]
    skipped = len(a.keys() - b.keys()) if subset else 0
    only = sorted(b.keys() - a.keys()) if subset else sorted(a.keys() ^ b.keys())
    for k in differ:
        print(f"differs {k}:\n  A {a[k]}\n  B {b[k]}")
    for k in only:
        print(f"only in {'A' if k in a else 'B'}: {k}")
    same = len(a.keys() & b.keys()) - len(differ)
    print(f"{same} rows identical, {len(differ)} differ, {len(only)} on one side only", end="")
    print(f", {skipped} of A not run in B" if subset else "")
    return 0 if not differ and not only else 1


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="write the dump here (JSON)")
    parser.add_argument("--limit", type=int, default=20, help="instances per suite (default 20)")
    parser.add_argument("--planners", help="comma-separated names (default: every registered)")
    parser.add_argument("--compare", nargs=2, type=Path, metavar=("A", "B"), help="two dumps")
    parser.add_argument("--subset", action="store_true", help="B ran fewer instances than A")
    args = parser.parse_args()
    if args.compare:
        a, b = (json.loads(p.read_text()) for p in args.compare)
        return compare(a, b, subset=args.subset)
    if args.out is None:
        parser.error("give --out FILE or --compare A B")
    planners = args.planners.split(",") if args.planners else None
    args.out.write_text(json.dumps(dump(args.limit, planners), indent=0, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
