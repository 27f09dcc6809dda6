"""Train the ImiPath+ field prior (FieldNet), shipped as ``imipath/model/pretrained/field/plus.*``.

1. Field samples (:mod:`imipath.data.fields`): ``--episodes`` episodes of ``astar_local`` on
   training maps of side ``--side`` (generated training families and, with ``--data-dir``, crops
   of the dataset groups' train splits; content split ``train``), one sample every ``--stride``
   moves; ``--val-episodes`` more from another seed for validation. Cached in ``WORK/*.npz``
   (chunks of 1,500 episodes, so a larger ``--episodes`` reuses the smaller run's files).
2. :func:`imipath.training.fieldnet.train_fieldnet` into ``WORK/run`` (resumes).
3. ``--ship`` copies a model to the package with its ONNX export (``plus.onnx``, what the
   light install reads) and its record (``plus.json``): the best validation loss, or with
   ``--ship-epoch E`` the model after epoch ``E`` (chosen on the validation maps by planning,
   ``benchmarks/prior_levers.py``: the loss does not rank the models' paths).

Usage (from the repository root)::

    OMP_NUM_THREADS=2 python scripts/train_plus.py --work runs/plus --data-dir ../shared/data \\
        [--episodes 1500] [--val-episodes 150] [--epochs 8] [--ship]
"""

from __future__ import annotations

import argparse
import json
import shlex
import shutil
import sys
import time
from pathlib import Path

import numpy as np

from imipath.data.fields import FieldSamples, episode_samples, training_instance
from imipath.files import file_sha256
from imipath.model.dense.fieldnet import export_fieldnet, load_fieldnet
from imipath.planners.engine.registry import make_planner
from imipath.training.fieldnet import FieldTrainConfig, train_fieldnet
from imipath.training.record import inputs_record

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "src" / "imipath" / "model" / "pretrained" / "field" / "plus.safetensors"


CHUNK = 1500
"""Episodes per cached sample file (``WORK/train-K.npz``: episodes ``K*CHUNK`` onward)."""


def samples(
    path: Path,
    episodes: range,
    side: int,
    seed: int,
    stride: int,
    data_dir: str | None,
    families: tuple[str, ...] | None = None,
) -> FieldSamples:
    """The cached samples of ``path``, or those of ``episodes`` of stream ``seed``, written
    there."""
    if path.is_file():
        with np.load(path) as z:
            return FieldSamples(features=z["features"], masks=z["masks"])
    planner = make_planner("astar_local")

    def behaviour(inst):  # type: ignore[no-untyped-def]
        return planner.plan(inst.grid, inst.start, inst.goal).path

    feats, masks = [], []
    t0 = time.perf_counter()
    for i in episodes:
        inst = training_instance(i, side, seed=seed, data_dir=data_dir, families=families)
        if inst is None:
            continue
        f, m = episode_samples(inst, behaviour, stride=stride)
        feats += f
        masks += m
    print(f"{path.name}: {len(episodes)} episodes, {len(feats)} samples, "
          f"{time.perf_counter() - t0:.0f} s", flush=True)  # fmt: skip
    out = FieldSamples(features=np.stack(feats), masks=np.stack(masks))
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, features=out.features, masks=out.masks)
    return out


def training_samples(work: Path, episodes: int, **kw: object) -> FieldSamples:
    """Episodes ``0 .. episodes - 1`` of the training stream (seed 0), in cached chunks."""
    parts = [
        samples(work / f"train-{k}.npz", range(a, min(a + CHUNK, episodes)), seed=0, **kw)  # type: ignore[arg-type]
        for k, a in enumerate(range(0, episodes, CHUNK))
    ]
    return FieldSamples(
        features=np.concatenate([p.features for p in parts]),
        masks=np.concatenate([p.masks for p in parts]),
    )


def main() -> None:
    """Parse the arguments; build the samples, train, ship."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path, default=ROOT / "runs" / "plus")
    parser.add_argument("--data-dir", default=None)
    parser.add_argument("--side", type=int, default=32)
    parser.add_argument("--episodes", type=int, default=1500)
    parser.add_argument("--val-episodes", type=int, default=150)
    parser.add_argument("--stride", type=int, default=2)
    parser.add_argument("--epochs", type=int, default=8)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--ship", action="store_true")
    parser.add_argument("--ship-epoch", type=int, default=None)
    args = parser.parse_args()
    work: Path = args.work
    kw = {"side": args.side, "stride": args.stride, "data_dir": args.data_dir}
    train = training_samples(work, args.episodes, **kw)
    val = samples(work / "val.npz", range(args.val_episodes), seed=1, **kw)  # type: ignore[arg-type]
    print(f"{len(train.features)} training samples, {len(val.features)} validation", flush=True)
    record = {
        "command": "python scripts/train_plus.py " + shlex.join(sys.argv[1:]),
        "behaviour": "astar_local",
        "samples": {"train": len(train.features), "val": len(val.features)},
        **inputs_record(
            {
                "train": {"features": train.features, "masks": train.masks},
                "val": {"features": val.features, "masks": val.masks},
            }
        ),
    }
    config = FieldTrainConfig(epochs=args.epochs, num_threads=args.threads)
    model = train_fieldnet(train, val, work / "run", config, record=record)
    if args.ship:
        if args.ship_epoch is not None:
            model = work / "run" / "epochs" / f"epoch-{args.ship_epoch:03d}.safetensors"
        shutil.copyfile(model, SHIPPED)
        export_fieldnet(SHIPPED)
        _, meta = load_fieldnet(SHIPPED)
        record = {
            "sha256": file_sha256(SHIPPED),
            "shipped": model.name,
            "config": meta.config,
            **meta.training,
        }
        SHIPPED.with_suffix(".json").write_text(json.dumps(record, indent=1) + "\n")
        print(f"shipped {SHIPPED} and its .onnx, .json")


if __name__ == "__main__":
    main()
