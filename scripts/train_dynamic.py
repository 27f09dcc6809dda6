"""Train the shipped 9-action model ``dynamic`` (moves + STOP) on space-time expert demonstrations.

Usage::

    nice -n 5 python scripts/train_dynamic.py [--work runs/dynamic] [--scenes 2500] [--epochs 6]

Steps (each resumes when rerun on the same ``--work`` folder): collect the demonstrations of
``--scenes`` solvable training scenes (24x24 maps of four families, 3 to 12 moving obstacles plus up
to 3 walkers crossing the static shortest path; seed 1000, disjoint from the ``dynamic`` suite's
seed), train STAPNet (``default`` config, 9 outputs) on one CPU thread, then ship
``src/imipath/model/pretrained/dynamic.safetensors`` with its record ``dynamic.json`` and the ONNX
export ``dynamic.onnx``. See docs/dynamic.md.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import shutil
import time
from dataclasses import asdict
from pathlib import Path

import torch

from imipath.data.dynamic import SceneConfig, collect
from imipath.model.stapnet.checkpoint import load_model
from imipath.model.stapnet.export import export_checkpoint
from imipath.training.dynamic import DynamicTrainConfig, train_dynamic

ROOT = Path(__file__).resolve().parents[1]
DEST = ROOT / "src" / "imipath" / "model" / "pretrained"
SCENES = SceneConfig(
    size=24, families=("random_obstacles", "forest", "rooms", "mazes"), obstacles=(3, 12)
)
SEED = 1000
CROSSINGS = 3


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", type=Path, default=ROOT / "runs" / "dynamic")
    parser.add_argument("--scenes", type=int, default=2500)
    parser.add_argument("--epochs", type=int, default=DynamicTrainConfig.epochs)
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    data = args.work / "demos.npz"
    t0 = time.perf_counter()
    if not data.is_file():
        collect(data, scenes=args.scenes, seed=SEED, config=SCENES, crossings=CROSSINGS)
    t1 = time.perf_counter()
    config = DynamicTrainConfig(epochs=args.epochs)
    model = train_dynamic(data, args.work / "run", config)
    t2 = time.perf_counter()
    ckpt = DEST / "dynamic.safetensors"
    shutil.copy(model, ckpt)
    _, meta = load_model(ckpt)
    record = {
        "file": ckpt.name,
        "sha256": hashlib.sha256(ckpt.read_bytes()).hexdigest(),
        "bytes": ckpt.stat().st_size,
        "weights_sha256": meta.weights_sha256,
        "command": f"python scripts/train_dynamic.py --scenes {args.scenes} --epochs {args.epochs}",
        "data": {"scenes": args.scenes, "seed": SEED, "crossings": CROSSINGS, **asdict(SCENES)},
        "train_config": asdict(config),
        "arch": meta.arch,
        "model_config": meta.config.to_dict() if meta.config else None,
        "actions": list(meta.actions),
        "encoding": dict(meta.encoding),
        "metrics": {k: v for k, v in meta.metrics.items() if k != "history"},
        "wall_s": {"collect": round(t1 - t0), "train_this_call": round(t2 - t1)},
        "threads": 1,
        "package_version": meta.package_version,
    }
    (DEST / "dynamic.json").write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    export_checkpoint(ckpt)
    print(f"shipped {ckpt} ({record['bytes']} bytes)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
