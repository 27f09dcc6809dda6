"""What the prior costs ImiPath_A*_Local: network calls, cache hits, time per episode.

Runs ImiPath_A*_Local on a stored suite (default ``large``) in a few configurations (cache on or
off, look-ahead batching 1 or 4) and prints, per configuration, the means over the episodes of:
states looked up, network calls, states evaluated, cache hit rate, time spent inside the prior,
and total ms per episode; plus the cost of one cache key (``obs.tobytes()`` + dict lookup).

Usage (from the repository root, one thread)::

    OMP_NUM_THREADS=1 python benchmarks/imipath_astar_overhead.py [--suite large] [--model M]

``--model`` is ``default`` (the shipped network, when present), ``uniform`` or a checkpoint path;
without it the shipped model is used when it exists, else the uniform prior.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from typing import Any

import numpy as np

from imipath.evaluation.builders import load_suite
from imipath.planners.engine.online import run_episode
from imipath.planners.imipath_astar import ImiPathAStarLocalPlanner
from imipath.prior import Prior, resolve

CONFIGS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("cache, lookahead 1", {"cache": True, "lookahead": 1}),
    ("no cache, lookahead 1", {"cache": False, "lookahead": 1}),
    ("cache, lookahead 4", {"cache": True, "lookahead": 4}),
)


class _TimedPrior:
    """Wraps a prior and accumulates the seconds spent in ``probs``."""

    def __init__(self, prior: Prior) -> None:
        self.inner = prior
        self.encoder = prior.encoder
        self.seconds = 0.0

    def probs(self, obs: np.ndarray) -> np.ndarray:
        t0 = time.perf_counter()
        out = self.inner.probs(obs)
        self.seconds += time.perf_counter() - t0
        return out


def _default_model() -> str:
    try:
        from imipath.model.registry import pretrained_names
    except ImportError:
        return "uniform"
    return "default" if "default" in pretrained_names() else "uniform"


def _key_cost_us(obs: np.ndarray, n: int = 20000) -> float:
    table = {obs.tobytes(): (0.0,) * 8}
    t0 = time.perf_counter()
    for _ in range(n):
        table.get(obs.tobytes())
    return (time.perf_counter() - t0) / n * 1e6


def main(argv: list[str] | None = None) -> int:
    """Run the measurement and print a Markdown table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", default="large")
    ap.add_argument("--model", default=None)
    ap.add_argument("--escape", default="prior")
    ap.add_argument("--limit", type=int, default=None)
    args = ap.parse_args(argv)
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:
        pass
    model = args.model or _default_model()
    suite = load_suite(args.suite)
    instances = suite.instances[: args.limit] if args.limit else suite.instances
    prior = _TimedPrior(resolve(None if model == "default" else model, 11))
    first = instances[0]  # warm-up (compilation, first network call)
    run_episode(first.grid, first.start, first.goal, ImiPathAStarLocalPlanner(prior), name="w")
    print(f"suite {args.suite} ({len(instances)} episodes), model {model}, escape {args.escape}\n")
    print(
        "| configuration | lookups | network calls | states evaluated | hit rate | "
        "prior ms | ms / episode |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|")
    for label, opts in CONFIGS:
        rows = []
        for inst in instances:
            prior.seconds = 0.0
            local = ImiPathAStarLocalPlanner(prior, escape=args.escape, **opts)
            t0 = time.perf_counter()
            run_episode(inst.grid, inst.start, inst.goal, local, name="imipath_astar_local")
            elapsed = time.perf_counter() - t0
            s = local.cache.stats()
            rows.append(
                (s.lookups, s.network_calls, s.evaluated, s.hit_rate, prior.seconds, elapsed)
            )
        m = [statistics.fmean(col) for col in zip(*rows, strict=True)]
        print(
            f"| {label} | {m[0]:.1f} | {m[1]:.1f} | {m[2]:.1f} | {m[3]:.3f} | "
            f"{1e3 * m[4]:.2f} | {1e3 * m[5]:.2f} |"
        )
    obs = np.zeros((4, 11, 11), dtype=np.float32)
    print(f"\ncache key (obs.tobytes() + dict lookup): {_key_cost_us(obs):.2f} us")
    return 0


if __name__ == "__main__":
    sys.exit(main())
