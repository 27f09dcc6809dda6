"""The occupancy rule's bound: APL against the prior's calibration quality (docs/occupancy.md).

On VALIDATION instances only (``--per-size`` generated maps of ``--side``, seed tag 7_000_000 as
``benchmarks/recovery_validation.py``; never a benchmark suite), the occupancy rule of
``imipath_astar_local_plus@prior=occupancy`` runs (or, with ``--mpd N``, on ``N`` maps of the
MP dataset's validation split, queries as ``recovery_validation.py --mpd``) with

- the calibrated noisy oracle (:class:`~imipath.prior.occupancy.NoisyOracleOccupancy`) at
  channel accuracies ``--q`` (1 = the true map, 0.5 = only the map's density, a constant
  prior), the reports drawn per instance from ``SeedSequence([7_000_002, i])``;
- ``p = 0`` (the prior-free twin) and, with ``--model``, an occupancy network (its point on the
  curve).

Per prior it prints the APL ratio against ``astar_local`` and against the twin (paired over
instances all solve: ratio of summed lengths), SR, and the Brier score and AUC of ``p`` at the
unknown cells the search touches (every unknown cell of every searched plan, at the time of the
search). ``--lam`` and ``--risk`` set the rule (several values: every combination).

Usage (from the repository root, one thread)::

    OMP_NUM_THREADS=1 python benchmarks/occupancy_curve.py [--side 30] [--per-size 50]
        [--q 1 0.95 0.9 0.8 0.7 0.6 0.5] [--lam 1] [--risk odds] [--model FILE]
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from recovery_validation import Instance, generated, mpd_validation

from imipath.planners.engine.online import LocalContext, LocalDecision
from imipath.planners.engine.registry import make_planner
from imipath.planners.engine.result import Status
from imipath.planners.imipath_plus import ImiPathAStarLocalPlus
from imipath.planners.occupancy import OccupancyLocalPlanner
from imipath.prior import resolve
from imipath.prior.occupancy import FreespaceOccupancy, NoisyOracleOccupancy, OccupancyPrior

NOISE_TAG = 7_000_002
"""Seed tag of the noisy oracle's reports."""


class Touched(OccupancyLocalPlanner):
    """The occupancy rule, recording ``(p, truth)`` at the unknown cells of every plan it
    searches (the grid is the benchmark's, read only for the record)."""

    def __init__(self, grid: np.ndarray, prior: OccupancyPrior, **kw: Any) -> None:
        super().__init__(prior, **kw)
        self.grid = grid
        self.touched: list[tuple[np.ndarray, np.ndarray]] = []

    def decide(self, ctx: LocalContext) -> LocalDecision:
        searches = self.searches
        out = super().decide(ctx)
        if self.searches > searches and out.plan:
            cells = np.asarray(out.plan)
            r, c = cells[:, 0], cells[:, 1]
            unknown = ~self.known[r, c]
            if unknown.any():
                self.touched.append((self.p[r, c][unknown], self.grid[r, c][unknown]))
        return out


def auc(p: np.ndarray, y: np.ndarray) -> float:
    """Area under the ROC curve (Mann-Whitney, ties half)."""
    from scipy.stats import rankdata

    pos = y.sum()
    neg = len(y) - pos
    if pos == 0 or neg == 0:
        return float("nan")
    ranks = rankdata(p)
    return float((ranks[y].sum() - pos * (pos + 1) / 2) / (pos * neg))


def run(
    instances: list[Instance],
    prior_of: Callable[[int, np.ndarray], OccupancyPrior],
    *,
    lam: float,
    risk: str,
) -> dict[str, Any]:
    """Lengths, SR and the touched cells' ``(p, truth)`` of one prior over the instances."""
    lengths, ps, ys = [], [], []
    planner = ImiPathAStarLocalPlus(prior="occupancy", model="uniform", lam=lam, risk=risk)
    t0 = time.perf_counter()
    for i, (grid, start, goal) in enumerate(instances):
        local = Touched(grid, prior_of(i, grid), lam=lam, risk=risk)
        result = planner.run_local(local, grid, start, goal)
        lengths.append(result.length if result.status == Status.SOLVED else np.nan)
        for p, y in local.touched:
            ps.append(p)
            ys.append(y)
    p = np.concatenate(ps) if ps else np.zeros(0)
    y = np.concatenate(ys) if ys else np.zeros(0, dtype=bool)
    return {
        "lengths": np.array(lengths),
        "brier": float(np.mean((p - y) ** 2)) if len(p) else float("nan"),
        "auc": auc(p, y),
        "cells": len(p),
        "ms": 1000 * (time.perf_counter() - t0) / len(instances),
    }


def main() -> None:
    """Parse the arguments, run every prior, print the table (and JSON with ``--json``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--side", type=int, default=30)
    parser.add_argument("--per-size", type=int, default=50)
    parser.add_argument("--q", type=float, nargs="+", default=[1, 0.95, 0.9, 0.8, 0.7, 0.6, 0.5])
    parser.add_argument("--lam", type=float, nargs="+", default=[1.0])
    parser.add_argument("--risk", nargs="+", default=["odds"])
    parser.add_argument("--model", default=None, help="an occupancy prior (name or file)")
    parser.add_argument("--json", default=None, help="write the rows here")
    parser.add_argument(
        "--mpd", type=int, default=0, help="instead: N maps of the MP dataset's validation split"
    )
    parser.add_argument("--data-dir", default="../shared/data")
    args = parser.parse_args()
    if args.mpd:
        from pathlib import Path

        instances = list(mpd_validation(args.mpd, Path(args.data_dir)))
        args.side = 32
    else:
        instances = list(generated(args.side, args.per_size))
    al = make_planner("astar_local")
    base = np.array([al.plan(g, s, t).length for g, s, t in instances])

    def noisy(q: float) -> Callable[[int, np.ndarray], OccupancyPrior]:
        def make(i: int, grid: np.ndarray) -> OccupancyPrior:
            rng = np.random.default_rng(np.random.SeedSequence([NOISE_TAG, i]))
            rho = float(np.clip(grid.mean(), 0.01, 0.99))
            return NoisyOracleOccupancy(grid, q, rho, rng=rng)

        return make

    priors: list[tuple[str, Callable[[int, np.ndarray], OccupancyPrior]]] = [
        ("p = 0 (twin)", lambda i, g: FreespaceOccupancy())
    ]
    priors += [(f"noisy oracle q={q:g}", noisy(q)) for q in args.q]
    if args.model is not None:
        net = resolve(args.model, kind="occupancy")
        priors.append((f"network {args.model}", lambda i, g: net))
    rows = []
    for risk in args.risk:
        for lam in args.lam:
            twin = run(instances, priors[0][1], lam=lam, risk=risk)["lengths"]
            print(f"\nrisk {risk}, lam {lam:g}: {len(instances)} validation instances "
                  f"{args.side}x{args.side}; ratios paired over instances all solve")  # fmt: skip
            print(f"{'prior':28s} {'vs astar_local':>14s} {'vs twin':>8s} {'SR':>5s} "
                  f"{'Brier':>6s} {'AUC':>6s} {'cells':>6s} {'ms':>6s}")  # fmt: skip
            for label, make in priors:
                out = run(instances, make, lam=lam, risk=risk)
                ok = ~np.isnan(out["lengths"]) & ~np.isnan(twin)
                r_al = out["lengths"][ok].sum() / base[ok].sum()
                r_tw = out["lengths"][ok].sum() / twin[ok].sum()
                sr = 100 * np.mean(~np.isnan(out["lengths"]))
                print(f"{label:28s} {r_al:14.3f} {r_tw:8.3f} {sr:5.0f} {out['brier']:6.3f} "
                      f"{out['auc']:6.3f} {out['cells']:6d} {out['ms']:6.1f}")  # fmt: skip
                rows.append({"prior": label, "risk": risk, "lam": lam, "vs_astar_local": r_al,
                             "vs_twin": r_tw, "sr": sr, "brier": out["brier"], "auc": out["auc"],
                             "cells": out["cells"]})  # fmt: skip
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
