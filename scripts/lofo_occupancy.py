"""Leave one family out for the occupancy rule: train OccNet without family F, test on F.

For each left-out family F (``--families``; ``mp`` = the MP dataset's maps):

1. occupancy samples of ``astar_local`` episodes on generated training maps of side 32 of every
   training family but F, no dataset maps (``mp``: every generated training family: trained on
   generated maps only), ``--episodes`` episodes, one sample every 3 moves; calibration samples
   from the generated validation instances 50.. of 30x30 that are not of family F
   (``scripts/train_occupancy.py``'s stream);
2. an OccNet trained for ``--epochs`` into ``WORK/F/run`` (resumes), calibrated as the shipped
   one (``WORK/F/occupancy.safetensors``);
3. the like-for-like table of ``benchmarks/prior_levers.py`` on ``--instances`` maps of F
   (generated: 30x30, seed tag 7_000_002 as ``scripts/lofo.py``; ``mp``: the first
   ``--instances`` of ``mp_test``): ``astar_local``, the occupancy rule (the default of
   ``imipath_astar_local_plus``) with the left-out model, without and with its self-check
   (``@check=50``), the prior-free twin, and the shipped model (trained with F) both ways;
   each row's path length per map into ``WORK/F/lengths.json``.

``--seed N``: the training seed, the network's initial weights and the order of its samples
(default 0, the published table's); the training maps, their samples, the calibration maps and
the maps of F stay the same for every seed, so the rows of two seeds pair map by map. Give each
seed its own ``--work``.

``--summary OUT ...``: instead of a run, one table per family over the printed outputs ``OUT``
of the seeds (one file each; the path lengths are read from the ``lengths.json`` beside each
model they name): the APL ratio per seed, its mean and range, the Wilcoxon p per seed, and one
test pooled over the seeds (:func:`summary`).

Usage (from the repository root)::

    OMP_NUM_THREADS=1 python scripts/lofo_occupancy.py --families mazes,rooms,mp \\
        [--episodes 700] [--epochs 3] [--instances 30] [--data-dir ../shared/data] \\
        [--seed 1 --work runs/lofo_occupancy_seed1]
    python scripts/lofo_occupancy.py --summary seed0.md seed1.md seed2.md
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from scipy import stats

from imipath.data.fields import training_instance
from imipath.data.generate import training_families
from imipath.evaluation.builders import load_suite
from imipath.evaluation.suites import GENERATED_FAMILIES
from imipath.files import atomic_write
from imipath.training.occupancy import OccTrainConfig, train_occnet

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "scripts"))
from lofo import family_instances  # noqa: E402
from prior_levers import table  # noqa: E402
from train_occupancy import calibrate, samples, validation_instance  # noqa: E402

MP = "mp"
RULE = "imipath_astar_local_plus"
CHECKED = "@check=50"
LENGTHS = "lengths.json"
"""Per left-out family, beside its model: each row's path length per map (``null``: unsolved)."""


def train(family: str, work: Path, episodes: int, epochs: int, seed: int = 0) -> Path:
    """A calibrated OccNet trained without ``family`` with training seed ``seed`` (the network's
    initial weights and the order of the samples; the maps and their samples do not change with
    it); its file."""
    final = work / "occupancy.safetensors"
    if final.is_file():
        return final
    keep = tuple(f for f in training_families() if f != family)
    insts = [
        inst
        for i in range(episodes)
        if (inst := training_instance(i, 32, seed=0, data_dir=None, families=keep)) is not None
    ]
    train_set = samples(work / "train.npz", insts, 3)
    fams = GENERATED_FAMILIES
    cal_ids = [i for i in range(50, 150) if fams[i % len(fams)] != family]
    cal = samples(work / "cal.npz", [validation_instance(i) for i in cal_ids], 3)
    cfg = OccTrainConfig(epochs=epochs, width=24, seed=seed)
    record = {"left_out": family, "families": list(keep), "episodes": episodes}
    net = train_occnet(train_set, cal, work / "run", cfg, record=record)
    final, _ = calibrate(net, cal, cfg, work, work / "run", record)
    return final


BASELINE = "astar_local"
SEEDED = ("occupancy, model without F", f"occupancy, model without F, {CHECKED[1:]}")
"""The rows whose model changes with the training seed."""
FIXED = ("prior-free twin", "occupancy, shipped model (saw F)")
"""Rows shown for reference: neither depends on the training seed."""
CAPTION = (
    "APL ratio: the mean of per-map ratios to `astar_local` on the same maps of F for every "
    "training seed (the APL ratio column of each seed's table); p: the Wilcoxon signed-rank "
    "test of each seed's paired length differences, with the sign of their mean. Pooled: one "
    "Wilcoxon signed-rank test on all (seed, map) pairs against `astar_local` (pooled pairs: "
    "90 with three seeds of 30 maps); the maps recur in every seed, so the pairs are not "
    "independent and this p is optimistic. "
    "Per-map mean: the Wilcoxon signed-rank test of each map's length difference averaged over "
    "the seeds (one pair per map). The twin and the shipped model do not change with the "
    "training seed: no pooled test for them."
)


@dataclass(frozen=True)
class Left:
    """One left-out family in a printed output: its model's file and its table's rows."""

    family: str
    model: str
    rows: dict[str, dict[str, str]]


def parse_output(text: str) -> dict[str, Left]:
    """The families of one printed output (lines other than the tables and their headings, a
    training log, are skipped)."""
    out: dict[str, Left] = {}
    current: Left | None = None
    header: list[str] = []
    for line in text.splitlines():
        if line.startswith("left out: "):
            family = line.removeprefix("left out: ").split(" ")[0]
            current = Left(family, line.rsplit(", model ", 1)[1].strip(), {})
            out[family] = current
            header = []
        elif line.startswith("|") and current is not None:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if not header:
                header = cells
            elif not set("".join(cells)) <= set("-:"):
                current.rows[cells[0]] = dict(zip(header, cells, strict=True))
    return out


def _differences(lengths: dict[str, list[float | None]], label: str) -> list[float | None]:
    """``label``'s length minus the baseline's per map (``None`` where either failed)."""
    return [
        None if b is None or o is None else o - b
        for b, o in zip(lengths[BASELINE], lengths[label], strict=True)
    ]


def _wilcoxon(d: list[float]) -> str:
    """``p (sign)`` of the Wilcoxon signed-rank test of the differences ``d``."""
    arr = np.array(d)
    p = float(stats.wilcoxon(arr).pvalue) if np.any(np.abs(arr) > 1e-9) else 1.0
    return f"{p:.2g} ({'-' if arr.mean() < 0 else '+'})"


def _ratio(lengths: dict[str, list[float | None]], label: str) -> float:
    """The mean of per-map ratios ``label / baseline`` (the table's APL ratio)."""
    pairs = zip(lengths[BASELINE], lengths[label], strict=True)
    return statistics.fmean(o / b for b, o in pairs if b is not None and o is not None)


def _lengths(left: Left, root: Path) -> dict[str, list[float | None]] | None:
    """The path lengths beside ``left``'s model (``None`` when they are not there), checked
    against its table's APL ratios."""
    path = Path(left.model).parent / LENGTHS
    path = path if path.is_absolute() else root / path
    if not path.is_file():
        return None
    lengths: dict[str, list[float | None]] = json.loads(path.read_text())["lengths"]
    for label, row in left.rows.items():
        if label in lengths and f"{_ratio(lengths, label):.3f}" != row["APL ratio"]:
            raise SystemExit(f"{path}: {label!r} is not the printed table's run")
    return lengths


def summary(outputs: list[str], seeds: list[int], root: Path = ROOT) -> str:
    """One Markdown table per family over the printed outputs ``outputs`` of the training
    ``seeds`` (the same families, the same maps): per row the APL ratio of each seed, their
    mean and min-max, each seed's Wilcoxon p, and for the rows of :data:`SEEDED` the tests
    pooled over the seeds (:data:`CAPTION`) whose path lengths are there (:func:`_lengths`;
    ``pooled pairs`` counts the pairs)."""
    parsed = [parse_output(text) for text in outputs]
    families = list(parsed[0])
    if any(list(p) != families for p in parsed):
        raise SystemExit("the outputs do not leave out the same families")
    names = ", ".join(map(str, seeds))
    lines = [CAPTION]
    head = [f"seed {s}" for s in seeds]
    for family in families:
        lefts = [p[family] for p in parsed]
        found = [_lengths(left, root) for left in lefts]
        lengths = [ln for ln in found if ln is not None]
        if any(ln[BASELINE] != lengths[0][BASELINE] for ln in lengths):
            raise SystemExit(f"{family}: the seeds' {BASELINE} runs differ: not the same maps")
        maps = lefts[0].rows[BASELINE]["paired"]
        lines += [
            "",
            f"left out: {family} ({maps} maps; training seeds {names})",
            "",
            "| planner | " + " | ".join(head) + " | mean | min-max | p, "
            + " / ".join(head) + " | pooled pairs | pooled p | per-map mean p |",
            "|---|" + "---:|" * (len(seeds) + 6),
        ]  # fmt: skip
        for label in (*SEEDED, *FIXED):
            ratios = [
                float(left.rows[label]["APL ratio"]) if ln is None else _ratio(ln, label)
                for left, ln in zip(lefts, found, strict=True)
            ]
            ps = " / ".join(left.rows[label]["Wilcoxon p"] for left in lefts)
            cells = [f"{r:.3f}" for r in ratios]
            cells += [f"{statistics.fmean(ratios):.3f}", span3(ratios), ps]
            if label in SEEDED and lengths:
                per_seed = [_differences(ln, label) for ln in lengths]
                pooled = [d for ds in per_seed for d in ds if d is not None]
                kept = [ds for ds in zip(*per_seed, strict=True) if None not in ds]
                mean = [statistics.fmean(ds) for ds in kept]
                cells += [str(len(pooled)), _wilcoxon(pooled), _wilcoxon(mean)]
            else:
                cells += ["", "", ""]
            lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def span3(values: list[float]) -> str:
    """``LOW-HIGH`` at 3 decimals."""
    return f"{min(values):.3f}-{max(values):.3f}"


def main() -> None:
    """Parse the arguments; train and evaluate per left-out family."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--families", default="mazes,rooms,mp")
    parser.add_argument("--work", type=Path, default=ROOT / "runs" / "lofo_occupancy")
    parser.add_argument("--episodes", type=int, default=700)
    parser.add_argument("--epochs", type=int, default=3)
    parser.add_argument("--instances", type=int, default=30)
    parser.add_argument("--data-dir", default=None)
    parser.add_argument(
        "--seed",
        type=int,
        default=0,
        help="training seed: initial weights and sample order (the maps stay); use its own --work",
    )
    parser.add_argument(
        "--summary",
        nargs="+",
        type=Path,
        metavar="OUT",
        help="print the table over the seeds of these printed outputs (no run)",
    )
    parser.add_argument(
        "--summary-seeds",
        default=None,
        help="the training seed of each --summary output, comma-separated (default 0, 1, ...)",
    )
    args = parser.parse_args()
    if args.summary:
        seeds = (
            [int(s) for s in args.summary_seeds.split(",")]
            if args.summary_seeds
            else list(range(len(args.summary)))
        )
        if len(seeds) != len(args.summary):
            raise SystemExit("--summary-seeds: one seed per output")
        print(summary([p.read_text() for p in args.summary], seeds))
        return
    torch.set_num_threads(1)
    for family in args.families.split(","):
        t0 = time.perf_counter()
        model = train(family, args.work / family, args.episodes, args.epochs, args.seed)
        print(f"{family}: model ready in {time.perf_counter() - t0:.0f} s", flush=True)
        specs = [
            "astar_local",
            f"{RULE}@model={model}",
            f"{RULE}@model={model}{CHECKED}",
            f"{RULE}@model=uniform",
            RULE,
            f"{RULE}{CHECKED}",
        ]
        labels = [
            "astar_local",
            "occupancy, model without F",
            f"occupancy, model without F, {CHECKED[1:]}",
            "prior-free twin",
            "occupancy, shipped model (saw F)",
            f"occupancy, shipped model (saw F), {CHECKED[1:]}",
        ]
        if family == MP:
            suite = load_suite("mp_test", data_dir=args.data_dir).head(args.instances)
            instances = [(i.grid, i.start, i.goal) for i in suite.instances]
        else:
            instances = family_instances(family, args.instances, 30)
        shown = model.relative_to(ROOT) if model.is_relative_to(ROOT) else model
        print(f"\nleft out: {family} ({len(instances)} maps), model {shown}\n")
        results = table(specs, instances, labels=labels)
        lengths = {
            label: [r.length if r.solved else None for r in results[spec]]
            for spec, label in zip(specs, labels, strict=True)
        }
        record = {"family": family, "seed": args.seed, "lengths": lengths}
        with atomic_write(args.work / family / LENGTHS, "w") as fh:
            fh.write(json.dumps(record, indent=1) + "\n")


if __name__ == "__main__":
    main()
