"""Generate the TransPath dataset (if needed) and train one network, resumably, on one thread.

Usage (the shipped models; ``docs/transpath.md``)::

    nice -n 5 python scripts/train_transpath.py --kind ppm --dataset runs/transpath/data \\
        --run runs/transpath/ppm --data-dir ../shared/data --steps 4000 \\
        --out src/imipath/model/pretrained/transpath/transpath_ppm.safetensors

Rerunning the same command resumes both the generation and the training.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from imipath.data.sources import default_data_dir
from imipath.data.transpath import TransPathDataConfig, generate
from imipath.model.transpath.network import TransPathConfig
from imipath.training.transpath import TransPathTrainConfig, train


def main(argv: list[str] | None = None) -> int:
    """Parse the options, generate, train; prints the checkpoint path."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--kind", choices=("cf", "ppm"), required=True)
    p.add_argument("--dataset", required=True, help="dataset folder (generated when incomplete)")
    p.add_argument("--run", required=True, help="run folder (resumable state)")
    p.add_argument("--out", required=True, help="checkpoint path (.safetensors)")
    p.add_argument("--train-samples", type=int, default=TransPathDataConfig.train)
    p.add_argument("--val-samples", type=int, default=TransPathDataConfig.val)
    p.add_argument("--data-dir", default=None, help="public datasets (default ../shared/data)")
    p.add_argument("--steps", type=int, default=TransPathTrainConfig.steps)
    p.add_argument("--val-every", type=int, default=TransPathTrainConfig.val_every)
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    data_dir = Path(args.data_dir) if args.data_dir else default_data_dir()
    data = TransPathDataConfig(
        train=args.train_samples,
        val=args.val_samples,
        data_dir=str(data_dir.resolve()) if data_dir.is_dir() else None,
    )
    manifest = generate(data, args.dataset, progress=not args.no_progress)
    config = TransPathTrainConfig(steps=args.steps, val_every=args.val_every)
    record = {
        "command": "python scripts/train_transpath.py " + " ".join(argv or sys.argv[1:]),
        "dataset_manifest": json.loads(manifest.read_text()),
    }
    out = train(
        args.dataset,
        args.run,
        TransPathConfig(kind=args.kind),
        config,
        out=args.out,
        progress=not args.no_progress,
        record=record,
    )
    print(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
