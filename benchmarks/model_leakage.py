"""Print how many benchmark and validation maps lie inside each shipped model's training data.

For every model of :data:`imipath.evaluation.provenance.MODELS`, its training maps are rebuilt
from its record and indexed (:class:`imipath.data.holdout.ContentIndex`): a map is *inside* when
it, or one of its 8 rotations and reflections, equals a training map or a window of one. Rows:
every benchmark suite (static and scene suites), each model's own validation maps, the 50
validation maps ``scripts/train_plus.py``'s shipped epoch was chosen on (``benchmarks/
prior_levers.py``: ``recovery_validation.generated(30, 50)``), the 100 after them (the
occupancy prior's calibration maps, ``scripts/train_occupancy.py``) and the 300 the occupancy
rule's default was chosen on (``benchmarks/occupancy_default.py --held-out --n 150``). Cells:
instances inside / instances checked (maps of side above 64 that equal no training map are not
checkable). The ``dynamic`` and ``transpath`` data are slow to draw: ``--limit`` takes their
first scenes or samples.

Usage (from the repository root, one thread)::

    OMP_NUM_THREADS=1 python benchmarks/model_leakage.py [--limit 200] [--data-dir DIR]
        [--suites fov large ...] [--models default plus ...]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from recovery_validation import generated, generated_val, mpd_validation  # noqa: E402

from imipath.data.holdout import ContentIndex  # noqa: E402
from imipath.data.sources import default_data_dir  # noqa: E402
from imipath.evaluation.builders import load_suite  # noqa: E402
from imipath.evaluation.provenance import MODELS, model_maps  # noqa: E402
from imipath.evaluation.suites import list_suites, suite_spec  # noqa: E402

SLOW = ("dynamic", "transpath")
"""Models whose training maps ``--limit`` cuts."""

EPOCH_PICK = "plus: epoch choice (50 maps 30x30)"
"""Row label of the maps the shipped field prior's epoch was chosen on."""

TUNING = "occupancy: default choice (150 + 150 maps held out by content)"
"""Row label of the maps the occupancy rule's default was chosen on."""

CALIBRATION = "occupancy: calibration (100 maps 30x30)"
"""Row label of the maps the occupancy prior was calibrated on (validation instances 50..149)."""


def count_inside(index: ContentIndex, grids: Sequence[np.ndarray]) -> tuple[int, int]:
    """``(inside, checked)`` over ``grids``."""
    answers = [index.holds(g) for g in grids]
    return sum(a is True for a in answers), sum(a is not None for a in answers)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data-dir", default=str(default_data_dir()))
    parser.add_argument("--limit", type=int, default=200, help="first scenes / samples (slow)")
    parser.add_argument("--suites", nargs="*", default=None)
    parser.add_argument("--models", nargs="*", default=list(MODELS), choices=MODELS)
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    suites = args.suites or [n for n in list_suites() if suite_spec(n).kind != "custom"]
    rows: dict[str, list[np.ndarray]] = {
        n: [inst.grid for inst in load_suite(n, data_dir=args.data_dir).instances] for n in suites
    }
    indexes: dict[str, ContentIndex] = {}
    for m in args.models:
        limit = args.limit if m in SLOW else None
        indexes[m] = ContentIndex(model_maps(m, "train", args.data_dir, limit=limit))
        print(f"{m}: {len(indexes[m])} training maps", file=sys.stderr, flush=True)
    print("| maps | " + " | ".join(args.models) + " |")
    print("|---|" + "---:|" * len(args.models))
    for name, grids in rows.items():
        cells = ["{}/{}".format(*count_inside(indexes[m], grids)) for m in args.models]
        print(f"| `{name}` ({len(grids)}) | " + " | ".join(cells) + " |", flush=True)
    own: dict[str, list[np.ndarray]] = {
        f"{m}: validation": model_maps(m, "val", args.data_dir, limit=None) for m in args.models
    }
    first = [g for g, _, _ in generated(30, 150)]
    if "plus" in args.models:
        own[EPOCH_PICK] = first[:50]
    if "occupancy" in args.models:
        own[CALIBRATION] = first[50:]
        own[TUNING] = [g for g, _, _ in generated_val(30, 150)] + [
            g for g, _, _ in mpd_validation(150, Path(args.data_dir), held_out=True)
        ]
    for label, grids in own.items():
        if not grids:
            continue
        m = label.partition(":")[0]
        inside, checked = count_inside(indexes[m], grids)
        cells = [f"{inside}/{checked}" if k == m else "" for k in args.models]
        print(f"| {label} ({len(grids)}) | " + " | ".join(cells) + " |", flush=True)
    limits = ", ".join(f"{m} its first {args.limit}" for m in args.models if m in SLOW)
    print(f"\nTraining maps: {limits or 'all'}. {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
