#!/usr/bin/env bash
# Train one of the two paper models shipped as src/imipath/model/pretrained/paper_EXPERT.safetensors:
# 250k demonstrations of EXPERT (astar = A*_Global, pfaco = PFACO) on crops of the public datasets'
# train splits (validation from their validation splits), then STAPNet in the paper's size
# ("paper" config, 317k parameters) on one-hot targets of the expert's own moves, with D4
# augmentation and no DAgger, for 3 epochs on one thread (deterministic: no time budget),
# (options in scripts/train_paper_EXPERT.json). See docs/training.md.
#
# Usage: scripts/train_paper_models.sh EXPERT [WORK_DIR]    (default WORK_DIR: runs/paper_EXPERT)
#   DATA_DIR=...  the external data folder (default ../shared/data next to the repository)
# The dataset and the run folder stay in WORK_DIR (never committed); rerunning resumes both and
# ships the model again. Run the two experts in parallel, one thread each (the configs say so).
set -euo pipefail
EXPERT="${1:?usage: scripts/train_paper_models.sh astar|pfaco [WORK_DIR]}"
case "$EXPERT" in astar|pfaco) ;; *) echo "expert must be astar or pfaco" >&2; exit 2 ;; esac
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WORK="${2:-$ROOT/runs/paper_$EXPERT}"
DATA_DIR="${DATA_DIR:-$ROOT/../shared/data}"
DEST="$ROOT/src/imipath/model/pretrained"
NAME="paper_$EXPERT"
CONFIG="$ROOT/scripts/train_paper_$EXPERT.json"
mkdir -p "$WORK" "$DEST"
export OMP_NUM_THREADS=1

t0=$(date +%s)
imipath generate --out "$WORK/data" --samples 250000 --expert "$EXPERT" --workers 2 --seed 0 \
  --source datasets --data-dir "$DATA_DIR" --sizes 11:40 --no-progress
t1=$(date +%s)
imipath train --data "$WORK/data" --out "$WORK/run" --config "$CONFIG" --no-progress
t2=$(date +%s)

cp "$WORK/run/model.safetensors" "$DEST/$NAME.safetensors"
GEN_S=$((t1 - t0)) TRAIN_S=$((t2 - t1)) LOAD="$(cut -d' ' -f1-3 /proc/loadavg)" \
python - "$WORK" "$DEST" "$NAME" "$EXPERT" <<'PY'
import hashlib, json, os, sys
from pathlib import Path

from imipath.model import load_model

work, dest, name, expert = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3], sys.argv[4]
ckpt = dest / f"{name}.safetensors"
model, meta = load_model(ckpt)
manifest = json.loads((work / "data" / "manifest.json").read_text())
history = json.loads((work / "run" / "metrics.json").read_text())["history"]
data_config = dict(manifest["config"])
data_config.pop("data_dir", None)  # a path of the machine that made it
record = {
    "file": ckpt.name,
    "sha256": hashlib.sha256(ckpt.read_bytes()).hexdigest(),
    "bytes": ckpt.stat().st_size,
    "weights_sha256": meta.weights_sha256,
    "parameters": sum(p.numel() for p in model.parameters()),
    "command": f"scripts/train_paper_models.sh {expert}",
    "steps": [
        f"imipath generate --out WORK/data --samples 250000 --expert {expert} --workers 2 "
        "--seed 0 --source datasets --data-dir DATA_DIR --sizes 11:40",
        f"imipath train --data WORK/data --out WORK/run --config scripts/train_paper_{expert}.json",
    ],
    "train_config": {k: v for k, v in meta.training.items() if k != "data_fingerprint"},
    "data": {
        "config": data_config,
        "fingerprint": manifest["fingerprint"],
        "samples": {s: v["samples"] for s, v in manifest["splits"].items()},
        "maps": {s: v["maps"] for s, v in manifest["splits"].items()},
    },
    "arch": meta.arch,
    "model_config": meta.config.to_dict() if meta.config else None,
    "encoding": dict(meta.encoding),
    "metrics": dict(meta.metrics),
    "validation_curve": [
        {
            k: h[k]
            for k in ("epoch", "samples", "seconds", "train_loss", "val_loss", "val_accuracy")
            + ("val_top1", "lr")
        }
        for h in history
    ],
    "wall_s": {
        "train_epochs_total": round(sum(h["seconds"] for h in history)),
        "this_call": {"generate": int(os.environ["GEN_S"]), "train": int(os.environ["TRAIN_S"])},
    },
    "load_average_at_end": os.environ["LOAD"],
    "package_version": meta.package_version,
}
(dest / f"{name}.json").write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
print(f"shipped {ckpt} ({record['bytes']} bytes, sha256 {record['sha256']})")
PY
