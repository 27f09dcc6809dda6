#!/usr/bin/env bash
# Train the model shipped as src/imipath/model/pretrained/default.safetensors, from scratch:
# 3e5 procedurally generated A* demonstrations, then STAPNet ("default" config) with soft targets,
# D4 augmentation and DAgger (options in scripts/train_pretrained.json). See docs/training.md.
#
# Usage: scripts/train_pretrained.sh [WORK_DIR]     (default WORK_DIR: runs/pretrained)
# The dataset and the run folder stay in WORK_DIR (never committed); rerunning resumes both.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WORK="${1:-$ROOT/runs/pretrained}"
DEST="$ROOT/src/imipath/model/pretrained"
mkdir -p "$WORK" "$DEST"

t0=$(date +%s)
imipath generate --out "$WORK/data" --samples 300000 --workers 2 --seed 0 --no-progress
t1=$(date +%s)
imipath train --data "$WORK/data" --out "$WORK/run" --config "$ROOT/scripts/train_pretrained.json" \
  --no-progress
t2=$(date +%s)

cp "$WORK/run/model.safetensors" "$DEST/default.safetensors"
GEN_S=$((t1 - t0)) TRAIN_S=$((t2 - t1)) LOAD="$(cut -d' ' -f1-3 /proc/loadavg)" \
python - "$WORK" "$DEST" <<'PY'
import hashlib, json, os, sys
from pathlib import Path

from imipath.model import load_model

work, dest = Path(sys.argv[1]), Path(sys.argv[2])
ckpt = dest / "default.safetensors"
_, meta = load_model(ckpt)
manifest = json.loads((work / "data" / "manifest.json").read_text())
record = {
    "file": ckpt.name,
    "sha256": hashlib.sha256(ckpt.read_bytes()).hexdigest(),
    "bytes": ckpt.stat().st_size,
    "weights_sha256": meta.weights_sha256,
    "command": "scripts/train_pretrained.sh",
    "steps": [
        "imipath generate --out WORK/data --samples 300000 --workers 2 --seed 0",
        "imipath train --data WORK/data --out WORK/run --config scripts/train_pretrained.json",
    ],
    "train_config": {k: v for k, v in meta.training.items() if k != "data_fingerprint"},
    "data": {"config": manifest["config"], "fingerprint": manifest["fingerprint"]},
    "arch": meta.arch,
    "model_config": meta.config.to_dict() if meta.config else None,
    "encoding": dict(meta.encoding),
    "metrics": dict(meta.metrics),
    "wall_s": {"generate": int(os.environ["GEN_S"]), "train": int(os.environ["TRAIN_S"])},
    "load_average_at_end": os.environ["LOAD"],
    "package_version": meta.package_version,
}
(dest / "default.json").write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
print(f"shipped {ckpt} ({record['bytes']} bytes, sha256 {record['sha256']})")
PY
python "$ROOT/scripts/export_onnx.py"
