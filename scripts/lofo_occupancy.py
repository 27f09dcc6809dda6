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
   (``@check=50``), the prior-free twin, and the shipped model (trained with F) both ways.

Usage (from the repository root)::

    OMP_NUM_THREADS=1 python scripts/lofo_occupancy.py --families mazes,rooms,mp \\
        [--episodes 700] [--epochs 3] [--instances 30] [--data-dir ../shared/data]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import torch

from imipath.data.fields import training_instance
from imipath.data.generate import training_families
from imipath.evaluation.builders import load_suite
from imipath.evaluation.suites import GENERATED_FAMILIES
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


def train(family: str, work: Path, episodes: int, epochs: int) -> Path:
    """A calibrated OccNet trained without ``family``; its file."""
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
    cfg = OccTrainConfig(epochs=epochs, width=24)
    record = {"left_out": family, "families": list(keep), "episodes": episodes}
    net = train_occnet(train_set, cal, work / "run", cfg, record=record)
    final, _ = calibrate(net, cal, cfg, work, work / "run", record)
    return final


def main() -> None:
    """Parse the arguments; train and evaluate per left-out family."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--families", default="mazes,rooms,mp")
    parser.add_argument("--work", type=Path, default=ROOT / "runs" / "lofo_occupancy")
    parser.add_argument("--episodes", type=int, default=700)
    parser.add_argument("--epochs", type=int, default=3)
    parser.add_argument("--instances", type=int, default=30)
    parser.add_argument("--data-dir", default=None)
    args = parser.parse_args()
    torch.set_num_threads(1)
    for family in args.families.split(","):
        t0 = time.perf_counter()
        model = train(family, args.work / family, args.episodes, args.epochs)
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
        table(specs, instances, labels=labels)


if __name__ == "__main__":
    main()
