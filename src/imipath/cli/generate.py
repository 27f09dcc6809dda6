"""generate expert demonstrations for training STAPNet

Run the expert on seeded training maps and store (observation, expert move, optimal-move mask)
samples in memory-mappable shards under --out, with a manifest. Rerunning the same command into the
same --out resumes an interrupted run.
"""

from __future__ import annotations

import argparse
import time

from imipath.cli.options import (
    PATH,
    POSITIVE,
    SEED,
    add_executor_options,
    add_progress_option,
    executor_arg,
    require_options,
    show_progress,
    split_names,
)
from imipath.errors import ConfigError


def parse_sizes(text: str) -> tuple[int, int]:
    """Parse ``"LOW:HIGH"`` (or one side ``"N"``) into map sides (argparse ``type=``)."""
    parts = text.replace(" ", "").split(":")
    try:
        if len(parts) not in (1, 2):
            raise ValueError
        low, high = int(parts[0]), int(parts[-1])
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected LOW:HIGH map sides (e.g. 11:40) or one side, got {text!r}"
        ) from None
    return low, high


def parse_families(text: str, source: str = "procedural") -> tuple[str, ...]:
    """``all`` (every family of the source that training may use, as ``()``), ``dataset`` (the
    6 motion planning families that are not held out; procedural only) or a comma-separated
    list."""
    from imipath.data.generate import training_families
    from imipath.data.holdout import HELDOUT_FAMILIES
    from imipath.data.sources import HELDOUT_GROUPS, TRAINING_GROUPS
    from imipath.grid.generators import DATASET_FAMILIES

    if text == "all":
        return ()
    known = tuple(TRAINING_GROUPS) if source == "datasets" else training_families()
    if text == "dataset" and source != "datasets":
        return tuple(f for f in DATASET_FAMILIES if f not in HELDOUT_FAMILIES)
    names = tuple(split_names(text, "--families"))
    held = [n for n in names if n in HELDOUT_GROUPS or n in HELDOUT_FAMILIES]
    if held:
        raise ConfigError(
            f"{', '.join(held)}: held out of training (too few distinct maps to split by "
            f"content, see docs/data.md); use all, or names from: {', '.join(known)}"
        )
    unknown = [n for n in names if n not in known]
    if unknown or not names:
        extra = "" if source == "datasets" else "dataset or "
        raise ConfigError(
            f"unknown map families {unknown or text!r}; use all, {extra}names from: "
            f"{', '.join(known)}"
        )
    return names


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``imipath generate``; its help and description are the module docstring."""
    p.add_argument("--out", type=PATH, metavar="DIR", help="dataset folder")
    p.add_argument("--samples", type=int, help="total samples over all splits")
    p.add_argument("--expert", default="astar", help="expert planner (default astar)")
    p.add_argument("--workers", type=POSITIVE, default=1, help="worker processes (default 1)")
    add_executor_options(p)
    p.add_argument("--seed", type=SEED, default=0, help="dataset seed (default 0)")
    p.add_argument(
        "--sizes",
        type=parse_sizes,
        default=(11, 40),
        metavar="LOW:HIGH",
        help="square map sides, inclusive (default 11:40)",
    )
    p.add_argument(
        "--families",
        default="all",
        metavar="NAMES",
        help="all (default), dataset (the 8 motion planning families) or a comma-separated list; "
        "with --source datasets: all or groups such as motion_planning/forest,mpd32/mazes,city",
    )
    p.add_argument(
        "--source",
        choices=("procedural", "datasets"),
        default="procedural",
        help="maps: the procedural families (default) or crops of the public datasets' train "
        "and validation splits (--data-dir)",
    )
    p.add_argument(
        "--data-dir",
        metavar="DIR",
        default="",
        help="external data folder of --source datasets (default ../shared/data next to the "
        "repository)",
    )
    p.add_argument(
        "--val-fraction", type=float, default=0.05, help="share of validation samples (0.05)"
    )
    p.add_argument(
        "--test-fraction", type=float, default=0.0, help="share of test samples (default 0)"
    )
    p.add_argument("--shard-size", type=int, default=20000, help="samples per shard (20000)")
    p.add_argument(
        "--min-distance",
        type=float,
        default=1.0 / 3.0,
        help="smallest start-goal octile distance as a fraction of the map side (default 1/3)",
    )
    p.add_argument("--gamma", type=float, default=0.9, help="history decay of M_T (0.9)")
    p.add_argument(
        "--projection",
        choices=("polar", "clamp"),
        default="polar",
        help="where cues outside the window are drawn (default polar, the paper)",
    )
    p.add_argument(
        "--corner-cutting", action="store_true", help="allow diagonal moves past one blocked side"
    )
    p.add_argument("--list-experts", action="store_true", help="list the experts and exit")
    add_progress_option(p)


def run(args: argparse.Namespace) -> int:
    """Run ``imipath generate`` on the parsed ``args``; return the exit code."""
    from imipath.cli.exit_codes import EXIT_OK
    from imipath.data.experts import available_experts, check_expert
    from imipath.data.generate import GenerateConfig, generate_dataset
    from imipath.data.shards import ShardRecord

    if args.list_experts:
        print("\n".join(available_experts()))
        return EXIT_OK
    require_options(args, "generate", ("out", "samples"))
    check_expert(args.expert)
    config = GenerateConfig(
        samples=args.samples,
        expert=args.expert,
        seed=args.seed,
        sizes=args.sizes,
        families=parse_families(args.families, args.source),
        val_fraction=args.val_fraction,
        test_fraction=args.test_fraction,
        shard_size=args.shard_size,
        min_distance=args.min_distance,
        gamma=args.gamma,
        projection=args.projection,
        corner_cutting=args.corner_cutting,
        source=args.source,
        data_dir=args.data_dir,
    )
    built: list[ShardRecord] = []
    executor = executor_arg(args)
    t0 = time.perf_counter()
    if not show_progress(args):
        manifest = generate_dataset(
            args.out, config, workers=args.workers, on_shard=built.append, executor=executor
        )
    else:
        from tqdm import tqdm

        with tqdm(total=config.samples, unit="sample", desc="generate", smoothing=0.1) as bar:
            manifest = generate_dataset(
                args.out,
                config,
                workers=args.workers,
                progress=bar.update,
                on_shard=built.append,
                executor=executor,
            )
    wall = time.perf_counter() - t0
    shards = 0
    for split, info in manifest["splits"].items():
        shards += len(info["shards"])
        print(
            f"{split}: {info['samples']} samples from {info['maps']} maps in "
            f"{len(info['shards'])} shards"
        )
    new = sum(r.samples for r in built)
    print(
        f"built {new} samples in {len(built)} shards, reused {shards - len(built)} shards; "
        f"{wall:.1f} s ({new / max(wall, 1e-9):.0f} samples/s); dataset in {args.out}"
    )
    return EXIT_OK
