"""Export every shipped checkpoint to ONNX, next to it (``NAME.safetensors`` -> ``NAME.onnx``).

Usage::

    python scripts/export_onnx.py            # every .safetensors in src/imipath/model/pretrained
    python scripts/export_onnx.py --check    # fail if an export is missing or stale, write nothing
    python scripts/export_onnx.py a.safetensors b.safetensors   # these files instead

The ONNX file is what ``pip install imipath`` (no torch) plans with; it records the sha256 of the
checkpoint it came from, and ``tests/test_onnx_export.py`` checks both give the same phi. Needs
``imipath[train]`` (torch and onnx).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from imipath.errors import CheckpointError
from imipath.model.stapnet.export import export_checkpoint
from imipath.model.stapnet.onnx import OnnxPrior

FOLDER = Path(__file__).resolve().parents[1] / "src" / "imipath" / "model" / "pretrained"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="*", type=Path, help=f"checkpoints (default: {FOLDER})")
    parser.add_argument("--check", action="store_true", help="only check the exports are current")
    args = parser.parse_args(argv)
    files = args.files or sorted(FOLDER.glob("*.safetensors"))
    if not files:
        print(f"no .safetensors files in {FOLDER}", file=sys.stderr)
        return 1
    stale = 0
    for ckpt in files:
        out = ckpt.with_suffix(".onnx")
        if args.check:
            try:
                OnnxPrior.load(out)
            except CheckpointError as exc:
                print(f"stale: {exc}", file=sys.stderr)
                stale += 1
            continue
        export_checkpoint(ckpt, out)
        print(f"wrote {out} ({out.stat().st_size} bytes)")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
