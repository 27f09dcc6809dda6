"""Train the ImiPath+ occupancy prior (OccNet), shipped as
``imipath/model/pretrained/occupancy/occupancy.*`` (docs/occupancy.md).

1. Samples (:mod:`imipath.data.occupancy`): ``--episodes`` episodes of ``astar_local`` on the
   field prior's training maps of side ``--side`` (generated training families and, with
   ``--data-dir``, crops of the dataset groups' train splits; content split ``train``), one
   sample every ``--stride`` moves. Calibration samples: ``--cal-episodes`` episodes on the
   generated VALIDATION instances 50.. of 30x30 (seed tag 7_000_000, as
   ``benchmarks/recovery_validation.py``; instances 0..49 are the planner's tuning set).
   Cached in ``WORK/*.npz``.
2. :func:`imipath.training.occupancy.train_occnet` into ``WORK/run`` (resumes).
3. Calibration: a temperature and a bias (Platt scaling) fitted on the calibration samples'
   unknown cells near the seen ones (the band of the loss: where the search asks);
   ECE, Brier and a reliability diagram (``WORK/reliability.png``; ``--ship`` copies it to
   ``docs/images``).
   With ``--dagger N``: then ``N`` more episodes, of the occupancy rule itself with that model
   (``imipath_astar_local_plus@prior=occupancy``), on the next training maps of the stream
   (the seen maps its own plans reach), and ``--dagger-epochs`` more epochs on all samples from
   the model's weights into ``WORK/run-dagger``, calibrated the same way.
4. ``--ship``: the model with its temperature, ONNX export and record (``occupancy.json``:
   command, config, losses, calibration, sha256) into the package.

Usage (from the repository root)::

    OMP_NUM_THREADS=1 python scripts/train_occupancy.py --work runs/occupancy \\
        --data-dir ../shared/data [--episodes 600] [--epochs 4] [--ship]
"""

from __future__ import annotations

import argparse
import json
import shlex
import shutil
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
import torch

from imipath.data.fields import training_instance
from imipath.data.occupancy import OccupancySamples, occupancy_episode
from imipath.evaluation.suites import GENERATED_FAMILIES
from imipath.files import atomic_write, file_sha256
from imipath.grid.sampling import Instance, generate_instance
from imipath.model.dense.occnet import export_occnet, save_occnet
from imipath.planners.engine.registry import make_planner
from imipath.training.occupancy import (
    OccTrainConfig,
    calibration,
    fit_affine,
    fit_temperature,
    logits_at_unknown,
    reliability_png,
    train_occnet,
)
from imipath.training.record import inputs_record

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "src" / "imipath" / "model" / "pretrained" / "occupancy"
VALIDATION_TAG = 7_000_000


def validation_instance(i: int, side: int = 30) -> Instance:
    """Generated validation instance ``i`` (benchmarks/recovery_validation.py's stream)."""
    rng = np.random.default_rng(np.random.SeedSequence([VALIDATION_TAG, side], spawn_key=(i,)))
    family = GENERATED_FAMILIES[i % len(GENERATED_FAMILIES)]
    return generate_instance(family, side, rng=rng, min_distance=side / 3)


def samples(
    path: Path, instances: list[Instance], stride: int, behaviour: Any = "astar_local"
) -> OccupancySamples:
    """Cached samples of ``path``, or those of ``instances``' episodes of ``behaviour`` (a
    planner spec or planner), written there."""
    if path.is_file():
        with np.load(path) as z:
            return OccupancySamples(features=z["features"], truth=z["truth"])
    planner = make_planner(behaviour) if isinstance(behaviour, str) else behaviour
    feats, truth = [], []
    t0 = time.perf_counter()
    for inst in instances:
        f, y = occupancy_episode(
            inst, lambda it: planner.plan(it.grid, it.start, it.goal).path, stride=stride
        )
        feats += f
        truth += y
    out = OccupancySamples(features=np.stack(feats), truth=np.stack(truth))
    print(f"{path.name}: {len(instances)} episodes, {len(out)} samples, "
          f"{time.perf_counter() - t0:.0f} s", flush=True)  # fmt: skip
    with atomic_write(path, "wb") as fh:  # a stopped run leaves no half-written cache
        np.savez(fh, features=out.features, truth=out.truth)
    return out


def calibrate(
    net: Any, cal: OccupancySamples, cfg: OccTrainConfig, work: Path, run: Path, record: dict
) -> tuple[Path, dict[str, Any]]:
    """Fit the calibration on ``cal``, write ``WORK/reliability.png`` and the calibrated model
    ``WORK/occupancy.safetensors``; returns its path and its training record."""
    z, y, near = logits_at_unknown(net, cal, cfg.band)
    t_only = fit_temperature(z, y)
    temperature, bias = fit_affine(z[near], y[near])  # where the search asks
    sig = lambda v: 1.0 / (1.0 + np.exp(-v))  # noqa: E731
    cal_z = z / temperature + bias
    tables = {
        "raw, near": calibration(sig(z[near]), y[near]),
        f"T={t_only:.2f}, near": calibration(sig(z[near] / t_only), y[near]),
        f"T={temperature:.2f} b={bias:+.2f}, near": calibration(sig(cal_z[near]), y[near]),
        f"T={temperature:.2f} b={bias:+.2f}, all": calibration(sig(cal_z), y),
    }
    reliability_png(work / "reliability.png", tables)
    cal_record = {
        "temperature": temperature,
        "bias": bias,
        **{k: {m: t[m] for m in ("ece", "brier", "cells")} for k, t in tables.items()},
    }
    print(json.dumps(cal_record, indent=1), flush=True)
    history = json.loads((run / "history.json").read_text())
    training = {**record, "config": asdict(cfg), "history": history, "calibration": cal_record}
    final = work / "occupancy.safetensors"
    save_occnet(final, net, training, temperature=temperature, bias=bias)
    return final, training


def main() -> None:
    """Parse the arguments; samples, training, calibration, shipping."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path, default=ROOT / "runs" / "occupancy")
    parser.add_argument("--data-dir", default=None)
    parser.add_argument("--side", type=int, default=32)
    parser.add_argument("--episodes", type=int, default=600)
    parser.add_argument("--cal-episodes", type=int, default=100)
    parser.add_argument("--stride", type=int, default=3)
    parser.add_argument("--epochs", type=int, default=4)
    parser.add_argument("--width", type=int, default=32)
    parser.add_argument("--dagger", type=int, default=0)
    parser.add_argument("--dagger-epochs", type=int, default=1)
    parser.add_argument("--ship", action="store_true")
    args = parser.parse_args()
    torch.set_num_threads(1)
    work: Path = args.work
    train_insts = [
        inst
        for i in range(args.episodes)
        if (inst := training_instance(i, args.side, seed=0, data_dir=args.data_dir)) is not None
    ]
    train = samples(work / "train.npz", train_insts, args.stride)
    cal_insts = [validation_instance(i) for i in range(50, 50 + args.cal_episodes)]
    cal = samples(work / "cal.npz", cal_insts, args.stride)
    cfg = OccTrainConfig(epochs=args.epochs, width=args.width)
    record = {
        "command": "python scripts/train_occupancy.py " + shlex.join(sys.argv[1:]),
        "behaviour": "astar_local",
        "samples": {"train": len(train), "calibration": len(cal)},
        **inputs_record(
            {
                "train": {"features": train.features, "truth": train.truth},
                "calibration": {"features": cal.features, "truth": cal.truth},
            }
        ),
    }
    net = train_occnet(train, cal, work / "run", cfg, record=record)
    final, training = calibrate(net, cal, cfg, work, work / "run", record)
    if args.dagger:
        from imipath.model.dense.occnet import OccNetPrior
        from imipath.planners.imipath_plus import ImiPathAStarLocalPlus

        learner = ImiPathAStarLocalPlus(prior="occupancy", model=OccNetPrior.load(final))
        more = [
            inst
            for i in range(args.episodes, args.episodes + args.dagger)
            if (inst := training_instance(i, args.side, seed=0, data_dir=args.data_dir))
        ]
        extra = samples(work / "dagger.npz", more, args.stride, learner)
        both = OccupancySamples(
            features=np.concatenate([train.features, extra.features]),
            truth=np.concatenate([train.truth, extra.truth]),
        )
        record = {**record, "dagger": {"episodes": args.dagger, "samples": len(extra)}}
        dcfg = OccTrainConfig(epochs=args.dagger_epochs, width=args.width, lr=5e-4)
        net = train_occnet(both, cal, work / "run-dagger", dcfg, record=record, init=net)
        final, training = calibrate(net, cal, dcfg, work, work / "run-dagger", record)
    if args.ship:
        SHIPPED.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(final, SHIPPED / "occupancy.safetensors")
        export_occnet(SHIPPED / "occupancy.safetensors")
        shutil.copyfile(
            work / "reliability.png", ROOT / "docs" / "images" / "occupancy_reliability.png"
        )
        info = {"sha256": file_sha256(SHIPPED / "occupancy.safetensors"), **training}
        (SHIPPED / "occupancy.json").write_text(json.dumps(info, indent=1) + "\n")
        print(f"shipped {SHIPPED / 'occupancy.safetensors'}", flush=True)


if __name__ == "__main__":
    main()
