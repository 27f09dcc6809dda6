"""The occupancy rule's self-check, tuned on VALIDATION instances only (docs/occupancy.md).

The rule ``imipath_astar_local_plus@prior=occupancy`` with and without its self-check (``check``
pseudo-cells; :mod:`imipath.planners.occupancy`), on the 50 generated 30x30 validation instances
and 50 maps of the MP dataset's validation split (as ``benchmarks/recovery_validation.py``), with
three priors:

- ``network``: the shipped occupancy network (``--model``);
- ``wrong``: a confident prior about ANOTHER map, the noisy oracle (``q = 0.9``) of the next
  instance's map (another family on the generated set): what a network that has never seen this
  family looks like from the planner's side, the case the self-check is for;
- ``density``: a constant prior, the map's density (the noisy oracle at ``q = 0.5``).

``--held-out`` takes validation maps held out by content instead (generated maps whose content
is a ``val`` map, MP validation maps equal to no train map up to rotation and reflection:
``recovery_validation.generated_val`` and ``mpd_validation(held_out=True)``): the first stream
holds windows of training maps, and a third of the MP validation split equals train maps.
``--first K`` starts both sets at their instance ``K`` (a fresh part of the validation stream:
generated instances 50..149 calibrated the shipped network, 0..49 chose its rule).
``--start doubt`` scores the other shrinkage of the trust, toward 0 instead of 1
(``skill * n / (n + check)``: no weight before evidence), the variant measured beside the
shipped one.

Per validation set, prior, ``lam`` and ``check``: the ratio of summed lengths against the
prior-free twin (``p = 0``) over the same instances, the mean trust at the end of the episodes
(``lam_eff / lam``) and the Brier score of the predictions the self-check tested. A self-check
pays when ``wrong`` falls back to about 1.000 while ``network`` keeps its gain.

Usage (from the repository root, one thread)::

    OMP_NUM_THREADS=1 python benchmarks/occupancy_selfcheck.py [--n 50] [--first 0]
        [--lam 0.5 1 2] [--check none 10 50] [--start trust|doubt] [--priors network,wrong,density]
        [--data-dir ../shared/data] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from recovery_validation import Instance, add_set_arguments, validation_sets

from imipath.planners.engine.result import Status
from imipath.planners.imipath_plus import ImiPathAStarLocalPlus
from imipath.planners.occupancy import OccupancyLocalPlanner
from imipath.prior import resolve
from imipath.prior.occupancy import FreespaceOccupancy, NoisyOracleOccupancy, OccupancyPrior

NOISE_TAG = 7_000_003
"""Seed tag of the noisy oracles' reports."""

PriorOf = Callable[[int, list[Instance]], OccupancyPrior]


class Doubting(OccupancyLocalPlanner):
    """The rule with the trust shrunk toward 0 instead of 1 (``--start doubt``)."""

    @property
    def trust(self) -> float:
        """``skill * n / (n + check)``: 0 before any cell is checked."""
        if self.check is None:
            return 1.0
        if not self.checked:
            return 0.0
        skill = max(0.0, 1.0 - self.error_prior / self.error_base)
        return skill * self.checked / (self.checked + self.check)


def _noisy(q: float, shift: int) -> PriorOf:
    """The noisy oracle of instance ``i + shift``'s map at accuracy ``q``."""

    def make(i: int, instances: list[Instance]) -> OccupancyPrior:
        grid = instances[(i + shift) % len(instances)][0]
        rng = np.random.default_rng(np.random.SeedSequence([NOISE_TAG, i]))
        rho = float(np.clip(grid.mean(), 0.01, 0.99))
        return NoisyOracleOccupancy(grid, q, rho, rng=rng)

    return make


def run(
    instances: list[Instance],
    prior_of: PriorOf,
    *,
    lam: float,
    check: float | None,
    rule: type[OccupancyLocalPlanner] = OccupancyLocalPlanner,
) -> dict[str, Any]:
    """Lengths (NaN where unsolved), the mean end-of-episode trust and the tested Brier."""
    planner = ImiPathAStarLocalPlus(prior="occupancy", model="uniform", lam=lam)
    lengths, trust, err, cells = [], [], 0.0, 0
    for i, (grid, start, goal) in enumerate(instances):
        local = rule(prior_of(i, instances), lam=lam, risk="odds", check=check)
        result = planner.run_local(local, grid, start, goal)
        lengths.append(result.length if result.status == Status.SOLVED else np.nan)
        trust.append(local.trust)
        err, cells = err + local.error_prior, cells + local.checked
    return {
        "lengths": np.array(lengths),
        "trust": float(np.mean(trust)),
        "brier": err / max(cells, 1),
    }


def main() -> None:
    """Parse the arguments, run every combination, print the table (JSON with ``--json``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_set_arguments(parser)
    parser.add_argument("--lam", type=float, nargs="+", default=[0.5, 1.0, 2.0])
    parser.add_argument("--check", nargs="+", default=["none", "10", "50"])
    parser.add_argument("--start", choices=("trust", "doubt"), default="trust")
    parser.add_argument("--priors", default="network,wrong,density")
    parser.add_argument("--model", default="occupancy", help="an occupancy prior (name or file)")
    parser.add_argument("--json", default=None, help="write the rows here")
    args = parser.parse_args()
    checks = [None if c == "none" else float(c) for c in args.check]
    net = resolve(args.model, kind="occupancy")
    every: dict[str, PriorOf] = {
        "network": lambda i, inst: net,
        "wrong": _noisy(0.9, 1),
        "density": _noisy(0.5, 0),
    }
    priors = {name: every[name] for name in args.priors.split(",")}
    rule = Doubting if args.start == "doubt" else OccupancyLocalPlanner
    sets = validation_sets(args)
    rows = []
    for set_name, instances in sets.items():
        for lam in args.lam:
            twin = run(instances, lambda i, inst: FreespaceOccupancy(), lam=lam, check=None)
            print(f"\n{set_name}, lam {lam:g}: ratio of summed lengths to the twin")
            print(f"{'prior':10s} {'check':>6s} {'vs twin':>8s} {'trust':>6s} {'Brier':>6s}")
            for label, make in priors.items():
                for check in checks:
                    out = run(instances, make, lam=lam, check=check, rule=rule)
                    ok = ~np.isnan(out["lengths"]) & ~np.isnan(twin["lengths"])
                    ratio = out["lengths"][ok].sum() / twin["lengths"][ok].sum()
                    name = "none" if check is None else f"{check:g}"
                    print(f"{label:10s} {name:>6s} {ratio:8.3f} {out['trust']:6.2f} "
                          f"{out['brier']:6.3f}")  # fmt: skip
                    rows.append({"set": set_name, "start": args.start, "lam": lam,
                                 "prior": label, "check": check, "vs_twin": ratio,
                                 "trust": out["trust"],
                                 "brier": out["brier"], "solved": int(ok.sum())})  # fmt: skip
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
