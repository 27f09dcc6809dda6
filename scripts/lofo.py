"""Leave one family out: train the small STAPNet without family F, test the A* pair on F.

For each left-out family F (``--families``):

1. ``imipath generate --families <all but F> --samples N --seed S`` into ``WORK/F/data``;
2. ``imipath train --config scripts/train_pretrained.json`` with ``--epochs E`` (and no
   DAgger, no closed-loop rollouts: a reduced budget) into ``WORK/F/run``;
3. on ``--instances`` maps of family F (size ``--size``, validation seed tag 7_000_002, never a
   benchmark suite's instance) run every planner spec of ``--planners`` with
   ``@model=WORK/F/run/model.safetensors`` appended to each ``imipath_`` spec (``shipped:SPEC``
   keeps the shipped model, trained with F; ``oracle:SPEC`` the oracle prior of
   ``benchmarks/oracle_prior.py``), and print the like-for-like table of
   ``benchmarks/prior_levers.py`` against the first spec (the baseline).

Steps 1-2 are skipped when ``WORK/F/run/model.safetensors`` exists (rerunning resumes).
Checkpoints stay under ``WORK`` (default ``runs/lofo``, not committed).

Usage (from the repository root; ~5-10 min of CPU per family on a loaded 2-core machine)::

    OMP_NUM_THREADS=1 nice -n 10 python scripts/lofo.py \\
        --families mazes,single_bugtrap,rooms [--samples 60000] [--epochs 3] \\
        [--planners astar_local,imipath_astar_local] [--instances 40] [--size 30] [--train-only]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from imipath.data.generate import training_families
from imipath.grid.core import Cell
from imipath.grid.generators import FAMILIES
from imipath.grid.sampling import generate_instance

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from prior_levers import ORACLE, table  # noqa: E402

SHIPPED = "shipped:"
LOFO_TAG = 7_000_002
"""Seed tag of the left-out family's test maps (the evaluation suites use 0xE7A1)."""


def train(family: str, work: Path, samples: int, epochs: int, seed: int) -> Path:
    """Dataset without ``family`` and a STAPNet trained on it; the checkpoint path."""
    ckpt = work / "run" / "model.safetensors"
    if ckpt.is_file():
        return ckpt
    keep = ",".join(f for f in training_families() if f != family)
    base = [sys.executable, "-m", "imipath"]
    subprocess.run(
        [*base, "generate", "--out", str(work / "data"), "--samples", str(samples),
         "--families", keep, "--seed", str(seed), "--workers", "1", "--no-progress"],
        check=True,
    )  # fmt: skip
    subprocess.run(
        [*base, "train", "--data", str(work / "data"), "--out", str(work / "run"),
         "--config", str(ROOT / "scripts" / "train_pretrained.json"), "--epochs", str(epochs),
         "--val-rollouts", "0", "--dagger-rounds", "0", "--no-progress"],
        check=True,
    )  # fmt: skip
    return ckpt


def with_model(spec: str, ckpt: Path) -> str:
    """``spec`` with the left-out model for ImiPath planners that name none; ``shipped:SPEC``
    keeps the shipped model (trained with F, a reference); other specs unchanged."""
    if spec.startswith(SHIPPED):
        return spec.removeprefix(SHIPPED)
    if spec.startswith(ORACLE) or not spec.startswith("imipath_") or "@model=" in spec:
        return spec
    return f"{spec}@model={ckpt}"


def family_instances(family: str, n: int, size: int) -> list[tuple[np.ndarray, Cell, Cell]]:
    """The ``n`` test maps of a left-out ``family`` (seed tag :data:`LOFO_TAG`)."""
    instances = []
    for i in range(n):
        rng = np.random.default_rng(np.random.SeedSequence([LOFO_TAG, size], spawn_key=(i,)))
        x = generate_instance(family, size, rng=rng, min_distance=size / 3)
        instances.append((x.grid, x.start, x.goal))
    return instances


def evaluate_instances(
    family: str,
    ckpt: Path,
    specs: list[str],
    labels: list[str],
    instances: list[tuple[np.ndarray, Cell, Cell]],
) -> None:
    """Print the paired table of ``specs`` (shown as ``labels``) on a left-out family's maps."""
    print(f"\nleft out: {family} ({len(instances)} maps), model {ckpt}\n")
    table(specs, instances, labels=labels)


def evaluate(family: str, ckpt: Path, specs: list[str], n: int, size: int) -> None:
    """Print the paired table of ``specs`` on ``n`` maps of ``family``."""
    instances = family_instances(family, n, size)
    evaluate_instances(family, ckpt, [with_model(s, ckpt) for s in specs], specs, instances)


def main() -> None:
    """Parse the arguments; train and evaluate per left-out family."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--families", default="mazes,single_bugtrap,rooms")
    parser.add_argument("--work", type=Path, default=ROOT / "runs" / "lofo")
    parser.add_argument("--samples", type=int, default=60_000)
    parser.add_argument("--epochs", type=int, default=3)
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--planners", default="astar_local,imipath_astar_local")
    parser.add_argument("--instances", type=int, default=40)
    parser.add_argument("--size", type=int, default=30)
    parser.add_argument("--train-only", action="store_true")
    args = parser.parse_args()
    for family in args.families.split(","):
        if family not in FAMILIES:
            parser.error(f"unknown family {family!r}; known: {', '.join(FAMILIES)}")
        t0 = time.perf_counter()
        ckpt = train(family, args.work / family, args.samples, args.epochs, args.seed)
        print(f"{family}: model ready in {time.perf_counter() - t0:.0f} s", flush=True)
        if not args.train_only:
            evaluate(family, ckpt, args.planners.split(","), args.instances, args.size)


if __name__ == "__main__":
    main()
