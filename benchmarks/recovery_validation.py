"""Choose the stale-cue recovery of A*_Local on validation instances (never the benchmark suites).

Instances: ``--per-size`` generated maps per size, instance ``i`` of size ``s`` drawn by
``generate_instance(GENERATED_FAMILIES[i % 10], s, rng=default_rng(SeedSequence([7_000_000, s],
spawn_key=(i,))), min_distance=s / 3)`` (the suites' family mix and distance rule under another
seed tag than the evaluation's ``0xE7A1``), and ``--mpd`` maps of the MP dataset's validation
split (32x32, one per family in turn, query drawn with ``SeedSequence([7_000_001, i])``).

For each recovery rule it prints SR, APL / A*_Global (paired per instance over the solved ones,
mean and median), mean explored nodes and ms per episode, per size.

Usage (from the repository root, one thread)::

    OMP_NUM_THREADS=1 python benchmarks/recovery_validation.py [--sizes 15 20 30 64]
        [--per-size 100] [--mpd 100] [--rules none unvisited seen seen_never]
        [--data-dir ../shared/data]
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

from imipath.data.sources import default_data_dir
from imipath.evaluation.builders import MP_FAMILIES
from imipath.evaluation.suites import GENERATED_FAMILIES
from imipath.grid.core import Cell
from imipath.grid.sampling import generate_instance, sample_query
from imipath.planners.astar_local import AStarLocalPlanner
from imipath.planners.engine.online import LocalPlanner, run_episode
from imipath.planners.engine.recovery import SeenRecovery
from imipath.planners.engine.result import Status
from imipath.search.astar import astar

VALIDATION_TAG = 7_000_000
"""Seed tag of the generated validation instances (the evaluation suites use 0xE7A1)."""


def _seen(**kw: object) -> Callable[[], LocalPlanner]:
    def make() -> LocalPlanner:
        local = AStarLocalPlanner("seen")
        local.recovery = SeenRecovery(**kw)  # type: ignore[arg-type]
        return local

    return make


RULES: dict[str, Callable[[], LocalPlanner]] = {
    "none": lambda: AStarLocalPlanner("none"),
    "unvisited": lambda: AStarLocalPlanner("unvisited"),
    "seen": _seen(),
    "seen_never": _seen(leave="never"),
}
"""Recovery rules under test: name -> fresh A*_Local decision maker."""

Instance = tuple[np.ndarray, Cell, Cell]


def generated(size: int, n: int) -> Iterator[Instance]:
    """The ``n`` generated validation instances of ``size``."""
    for i in range(n):
        rng = np.random.default_rng(np.random.SeedSequence([VALIDATION_TAG, size], spawn_key=(i,)))
        inst = generate_instance(
            GENERATED_FAMILIES[i % len(GENERATED_FAMILIES)], size, rng=rng, min_distance=size / 3
        )
        yield inst.grid, inst.start, inst.goal


def generated_val(size: int, n: int) -> Iterator[Instance]:
    """``n`` generated validation instances of ``size`` held out by content: as
    :func:`generated` (another seed tag), but every map of a training family redrawn until its
    content is a ``val`` map (:func:`~imipath.data.holdout.generate_in_split`), as the test
    suites' maps are ``test`` maps; the held-out families, never trained on, drawn as they come."""
    from imipath.data.holdout import HELDOUT_FAMILIES, generate_in_split

    for i in range(n):
        rng = np.random.default_rng(
            np.random.SeedSequence([VALIDATION_TAG + 10, size], spawn_key=(i,))
        )
        family = GENERATED_FAMILIES[i % len(GENERATED_FAMILIES)]
        if family in HELDOUT_FAMILIES:
            inst = generate_instance(family, size, rng=rng, min_distance=size / 3)
        else:
            inst = generate_in_split(family, size, "val", rng=rng, min_distance=size / 3)
        yield inst.grid, inst.start, inst.goal


def mpd_validation(n: int, data_dir: Path, *, held_out: bool = False) -> Iterator[Instance]:
    """``n`` instances from the MP dataset's validation split, families in turn; ``held_out``
    drops every map equal to a map of the train split (rotations and reflections included: the
    dataset repeats maps across its splits; every validation map of ``alternating_gaps`` and
    ``shifting_gaps``, 74 of 100 of ``single_bugtrap`` and 15 of ``mazes`` are train maps), and
    the families left without maps."""
    from imipath.data.holdout import dihedral_key
    from imipath.grid.formats import read_mpd_split

    def split(name: str) -> dict[str, np.ndarray]:
        return {
            f: read_mpd_split(data_dir / "mpd32" / f"{f}_032_moore_c8.npz", name)
            for f in MP_FAMILIES
        }

    splits = split("validation")
    if held_out:
        trained = {dihedral_key(g) for maps in split("train").values() for g in maps}
        kept = {
            f: [g for g in maps if dihedral_key(g) not in trained] for f, maps in splits.items()
        }
        splits = {f: np.asarray(maps) for f, maps in kept.items() if maps}
    families = list(splits)
    cursor = dict.fromkeys(families, 0)
    made = 0
    while made < n:
        fam = families[made % len(families)]
        if cursor[fam] >= len(splits[fam]):
            raise ValueError(f"the MP {fam} validation maps are used up at {made} instances")
        grid = splits[fam][cursor[fam]]
        cursor[fam] += 1
        rng = np.random.default_rng(np.random.SeedSequence([VALIDATION_TAG + 1, made]))
        try:
            start, goal = sample_query(grid, rng=rng, min_distance=32 / 3)
        except Exception:  # noqa: BLE001 - a map without a valid query is skipped
            continue
        made += 1
        yield grid, start, goal


def add_set_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of :func:`validation_sets`: ``--n``, ``--first``, ``--held-out``,
    ``--data-dir``."""
    parser.add_argument("--n", type=int, default=50)
    parser.add_argument("--first", type=int, default=0, help="the first instance of each set")
    parser.add_argument(
        "--held-out", action="store_true",
        help="validation maps held out by content (generated_val, mpd_validation(held_out=True)) "
        "instead of the first validation stream",
    )  # fmt: skip
    parser.add_argument("--data-dir", type=Path, default=Path("../shared/data"))


def validation_sets(args: argparse.Namespace) -> dict[str, list[Instance]]:
    """Instances ``first .. first + n`` of the generated 30x30 and the MP 32x32 validation sets
    (held out by content with ``--held-out``), by set name."""
    k, n = args.first, args.first + args.n
    gen = generated_val if args.held_out else generated
    return {
        "generated 30x30": list(gen(30, n))[k:],
        "MP validation 32x32": list(mpd_validation(n, args.data_dir, held_out=args.held_out))[k:],
    }


def evaluate(name: str, instances: list[Instance], optimum: list[float]) -> str:
    """One row: SR, APL ratio to the optimum (mean, median), explored, ms per episode."""
    solved, ratios, explored, ms = 0, [], [], []
    for (grid, start, goal), best in zip(instances, optimum, strict=True):
        t0 = time.perf_counter()
        res = run_episode(grid, start, goal, RULES[name](), name=name)
        ms.append(1000 * (time.perf_counter() - t0))
        explored.append(res.explored)
        if res.status == Status.SOLVED:
            solved += 1
            ratios.append(res.length / best)
    sr = 100 * solved / len(instances)
    mean = statistics.fmean(ratios) if ratios else float("nan")
    med = statistics.median(ratios) if ratios else float("nan")
    return (
        f"| {name} | {sr:.0f}% | {mean:.3f} | {med:.3f} | "
        f"{statistics.fmean(explored):.0f} | {statistics.fmean(ms):.1f} |"
    )


def main() -> None:
    """Parse the arguments, print one table per instance set."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[15, 20, 30, 64])
    parser.add_argument("--per-size", type=int, default=100)
    parser.add_argument("--mpd", type=int, default=100)
    parser.add_argument("--data-dir", type=Path, default=None, help="default: ../shared/data")
    parser.add_argument("--rules", nargs="*", default=list(RULES), choices=list(RULES))
    args = parser.parse_args()
    sets: list[tuple[str, list[Instance]]] = [
        (f"{s}x{s}", list(generated(s, args.per_size))) for s in args.sizes
    ]
    if args.mpd:
        data_dir = args.data_dir or default_data_dir()
        sets.append(("mpd32 validation", list(mpd_validation(args.mpd, data_dir))))
    for label, instances in sets:
        optimum = [astar(g, s, t).length for g, s, t in instances]
        print(f"\n{label} ({len(instances)} instances)\n")
        print("| rule | SR | APL / optimum | median | explored | ms |")
        print("|---|---:|---:|---:|---:|---:|")
        for name in args.rules:
            print(evaluate(name, instances, optimum), flush=True)


if __name__ == "__main__":
    main()
