"""Demonstration generation speed: samples per second, and the time 3e5 samples would take.

Run from the repository root::

    python benchmarks/generate_speed.py                      # 40000 samples, 1 and 2 workers
    python benchmarks/generate_speed.py --samples 300000 --workers 2   # the real thing, once

For each worker count a fresh dataset of ``--samples`` samples (default config: A*_Global, all
ten families, sides 11..40, 5% validation, shards of ``--shard-size``) is generated into a
temporary folder, timed from the call to the written manifest (process start-up included), and
the rate extrapolated linearly to ``--target`` samples. A stage profile on one process (map and
query generation, A*, Dijkstra field + masks, encoding, packing) shows where the time goes.
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import shutil  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from imipath.data.dataset import open_dataset
from imipath.data.demonstrations import (  # noqa: E402
    cost_to_go,
    optimal_move_masks,
    trajectory_moves,
)
from imipath.data.experts import make_expert  # noqa: E402
from imipath.data.generate import GenerateConfig, draw_instance, generate_dataset  # noqa: E402
from imipath.data.shards import pack_observations  # noqa: E402
from imipath.observe.window import WindowView  # noqa: E402


def profile(config: GenerateConfig, maps: int) -> dict[str, float]:
    """Seconds per sample spent in each stage, over ``maps`` demonstrations on one process."""
    expert = make_expert(config.expert)
    encoder = config.encoder()
    spent = dict.fromkeys(("instance", "expert", "field+masks", "encode", "pack"), 0.0)
    samples = 0
    for j in range(maps):
        t0 = time.perf_counter()
        inst, rng = draw_instance(config, "train", 0, j)
        t1 = time.perf_counter()
        path = expert.trajectory(inst.grid, inst.start, inst.goal, rng=rng)
        assert path is not None
        t2 = time.perf_counter()
        field = cost_to_go(inst.grid, inst.goal)
        traj = np.asarray(path, dtype=np.int64)
        optimal_move_masks(inst.grid, field, traj[:-1])
        trajectory_moves(traj)
        t3 = time.perf_counter()
        view = WindowView(inst.grid, encoder.fov)
        obs = np.empty((len(path) - 1, 4, encoder.fov, encoder.fov), dtype=np.float32)
        for k in range(len(path) - 1):
            cell = path[k]
            encoder.encode(view.crop(cell), cell, inst.start, inst.goal, traj[: k + 1], out=obs[k])
        t4 = time.perf_counter()
        pack_observations(obs)
        t5 = time.perf_counter()
        for key, dt in zip(spent, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4), strict=True):
            spent[key] += dt
        samples += len(path) - 1
    return {key: value / samples for key, value in spent.items()}


def timed_run(config: GenerateConfig, workers: int, folder: Path) -> float:
    """Wall seconds to generate ``config`` into a fresh ``folder`` with ``workers`` processes."""
    shutil.rmtree(folder, ignore_errors=True)
    t0 = time.perf_counter()
    generate_dataset(folder, config, workers=workers)
    wall = time.perf_counter() - t0
    ds = open_dataset(folder, verify=False)
    assert len(ds) == config.split_samples()["train"]
    return wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--samples", type=int, default=40000, help="samples per timed run")
    parser.add_argument("--target", type=int, default=300000, help="extrapolate to this many")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="worker counts")
    parser.add_argument("--shard-size", type=int, default=20000, help="samples per shard")
    parser.add_argument("--profile-maps", type=int, default=300, help="maps in the stage profile")
    parser.add_argument("--keep", metavar="DIR", help="generate into DIR and keep it")
    args = parser.parse_args()

    config = GenerateConfig(samples=args.samples, shard_size=args.shard_size)
    # Warm the numba caches before timing anything.
    generate_dataset(tempfile.mkdtemp(), GenerateConfig(samples=200, shard_size=200))
    per_sample = profile(config, args.profile_maps)
    total = sum(per_sample.values())
    print(f"stage profile, one process, {args.profile_maps} maps (us per sample):")
    for key, value in per_sample.items():
        print(f"  {key:<12} {value * 1e6:8.1f}  ({100 * value / total:4.1f}%)")
    print(f"  {'total':<12} {total * 1e6:8.1f}  -> {1 / total:,.0f} samples/s")
    print()
    print("| workers | samples | wall (s) | samples/s | extrapolated to", f"{args.target:,} (s) |")
    print("|---|---|---|---|---|")
    base = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="imipath-gen-"))
    for workers in args.workers:
        folder = base / f"w{workers}" if not args.keep else base
        wall = timed_run(config, workers, folder)
        rate = args.samples / wall
        eta = args.target / rate
        print(f"| {workers} | {args.samples:,} | {wall:.1f} | {rate:,.0f} | {eta:.0f} |")
    if not args.keep:
        shutil.rmtree(base, ignore_errors=True)


if __name__ == "__main__":
    main()
