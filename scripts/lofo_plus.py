"""Leave one family out for ImiPath+: train the field prior without family F, test on F.

For each left-out family F (``--families``; ``mp`` = the MP dataset's maps):

1. field samples of ``astar_local`` episodes on generated maps of the training families other
   than F, no dataset maps (``mp``: every generated training family, no dataset maps: trained
   on generated maps only), side 32, ``--episodes`` episodes, plus 150 validation episodes;
2. a FieldNet trained for ``--epochs`` into ``WORK/F/run`` (resumes);
3. the like-for-like table of ``benchmarks/prior_levers.py`` on ``--instances`` maps of F
   (generated: 30x30, seed tag 7_000_002 as in ``scripts/lofo.py``; ``mp``: the first
   ``--instances`` of the ``mp_test`` suite), ``--planners`` with
   ``@model=WORK/F/run/model.safetensors`` appended to every
   ``imipath_astar_local_plus@prior=moves`` / ``imipath_pfaco_plus`` spec that names no model
   (``shipped:SPEC`` keeps the shipped model, trained with F); ``--refresh R`` appends
   ``@refresh=R`` to every plus spec that names none (the table of docs/imipath_astar.md was
   measured with ``seen``).

Usage (from the repository root)::

    OMP_NUM_THREADS=1 python scripts/lofo_plus.py --families mazes,single_bugtrap,rooms,mp \\
        [--episodes 1500] [--epochs 4] [--instances 30] [--data-dir ../shared/data] \\
        [--refresh seen]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from imipath.data.generate import training_families
from imipath.evaluation.builders import load_suite
from imipath.planners.imipath_plus import REFRESH
from imipath.training.fieldnet import FieldTrainConfig, train_fieldnet

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "scripts"))
from lofo import SHIPPED, evaluate_instances, family_instances  # noqa: E402
from prior_levers import table  # noqa: E402
from train_plus import samples  # noqa: E402

PLUS = ("imipath_astar_local_plus@prior=moves", "imipath_pfaco_plus")
"""The planners that read a field prior (the A* one with its ``prior=moves`` option)."""
MP = "mp"


def reads_field(spec: str) -> bool:
    """Whether ``spec`` (``shipped:`` stripped) names one of :data:`PLUS`."""
    spec = spec.removeprefix(SHIPPED)
    return any(spec == p or spec.startswith(f"{p}@") for p in PLUS)


def train(family: str, work: Path, episodes: int, epochs: int) -> Path:
    """A FieldNet trained without ``family``; its checkpoint."""
    keep = tuple(f for f in training_families() if f != family)
    kw = {"side": 32, "stride": 2, "data_dir": None, "families": keep}
    train_set = samples(work / "train.npz", range(episodes), seed=0, **kw)  # type: ignore[arg-type]
    val_set = samples(work / "val.npz", range(150), seed=1, **kw)  # type: ignore[arg-type]
    config = FieldTrainConfig(epochs=epochs, num_threads=1)
    record = {"left_out": family, "families": list(keep), "episodes": episodes}
    return train_fieldnet(train_set, val_set, work / "run", config, record=record)


def with_model(spec: str, ckpt: Path) -> str:
    """``spec`` with the left-out model for plus planners that name none."""
    if spec.startswith(SHIPPED):
        return spec.removeprefix(SHIPPED)
    if reads_field(spec) and "@model=" not in spec:
        return f"{spec}@model={ckpt}"
    return spec


def with_refresh(spec: str, refresh: str | None) -> str:
    """``spec`` with ``@refresh=REFRESH`` for plus planners that name none (``None``: as is)."""
    if refresh is None or not reads_field(spec) or "@refresh=" in spec:
        return spec
    return f"{spec}@refresh={refresh}"


def main() -> None:
    """Parse the arguments; train and evaluate per left-out family."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--families", default="mazes,single_bugtrap,rooms,mp")
    parser.add_argument("--work", type=Path, default=ROOT / "runs" / "lofo_plus")
    parser.add_argument("--episodes", type=int, default=1500)
    parser.add_argument("--epochs", type=int, default=4)
    parser.add_argument("--instances", type=int, default=30)
    parser.add_argument("--data-dir", default=None)
    parser.add_argument(
        "--refresh",
        choices=REFRESH,
        default=None,
        help="the plus planners' refresh option (default: theirs)",
    )
    parser.add_argument(
        "--planners",
        default="astar_local,imipath_astar_local_plus@prior=moves,"
        "imipath_astar_local_plus@prior=moves@model=uniform,"
        "shipped:imipath_astar_local_plus@prior=moves",
    )
    args = parser.parse_args()
    for family in args.families.split(","):
        t0 = time.perf_counter()
        ckpt = train(family, args.work / family, args.episodes, args.epochs)
        print(f"{family}: model ready in {time.perf_counter() - t0:.0f} s", flush=True)
        specs = [with_refresh(s, args.refresh) for s in args.planners.split(",")]
        if family == MP:
            suite = load_suite("mp_test", data_dir=args.data_dir).head(args.instances)
            instances = [(i.grid, i.start, i.goal) for i in suite.instances]
            print(f"\nleft out: the MP dataset (mp_test, {len(instances)}), model {ckpt}\n")
            table([with_model(s, ckpt) for s in specs], instances, labels=specs)
        else:
            instances = family_instances(family, args.instances, 30)
            evaluate_instances(family, ckpt, [with_model(s, ckpt) for s in specs], specs, instances)


if __name__ == "__main__":
    main()
