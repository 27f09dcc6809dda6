"""Time of the prior planners against A*_Local, side by side, and what the network takes of it.

Runs every planner of ``--planners`` on each instance of a stored suite (default ``large``, 100
instances) in turn, the order rotated per instance so that a changing machine load falls on all
of them alike, one thread. Every ONNX Runtime call of the process is counted and timed (the
network, whatever planner makes it), so each row splits the planner's time into the network and
the rest (search, observation, Python).

Printed per planner (a Markdown table), over the episodes all planners finished:

- time ratio: the planner's summed wall time over the reference's; the median per-instance ratio;
- ms per executed move, network calls per executed move, network ms per move;
- the ratio without the network: ``(ms/move - network ms/move) / reference ms/move``, what the
  ratio would be with a free network (the floor left to the engine).

Then, for each move prior of ``--models``, the network's cost per state at batch sizes 1 to 32
(what batching the states a search will ask about could save at best).

Usage (from the repository root)::

    OMP_NUM_THREADS=1 python benchmarks/engine_time.py [--suite large] [--limit N]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from typing import Any

DEFAULT_PLANNERS = (
    "astar_local",
    "imipath_astar_local@model=paper_astar",
    "imipath_astar_local",
    "imipath_astar_local_plus",
    "imipath_astar_local_plus@prior=moves",
)


class OnnxClock:
    """Counts and times every ``InferenceSession.run`` of the process (seconds, calls)."""

    def __init__(self) -> None:
        import onnxruntime as ort

        self.calls, self.seconds = 0, 0.0
        inner = ort.InferenceSession.run

        def run(session: Any, *args: Any, **kwargs: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return inner(session, *args, **kwargs)
            finally:
                self.seconds += time.perf_counter() - t0
                self.calls += 1

        ort.InferenceSession.run = run

    def read(self) -> tuple[int, float]:
        """(calls, seconds) so far."""
        return self.calls, self.seconds


def main(argv: list[str] | None = None) -> int:
    """Run the measurement and print a Markdown table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", default="large")
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--planners", default=",".join(DEFAULT_PLANNERS))
    ap.add_argument("--models", default="paper_astar,default")
    args = ap.parse_args(argv)
    from imipath.evaluation.builders import load_suite
    from imipath.planners import make_planner
    from imipath.planners.engine.result import Status

    clock = OnnxClock()
    specs = args.planners.split(",")
    planners = [make_planner(s) for s in specs]
    suite = load_suite(args.suite)
    instances = suite.instances[: args.limit] if args.limit else suite.instances
    first = instances[0]
    for p in planners:  # warm-up: compilation, sessions, first calls
        p.plan(first.grid, first.start, first.goal)
    rows: list[list[tuple[float, int, int, float]]] = [[] for _ in specs]
    for i, inst in enumerate(instances):
        done: dict[int, tuple[float, int, int, float]] = {}
        for k in range(len(specs)):
            j = (i + k) % len(specs)
            calls0, net0 = clock.read()
            t0 = time.perf_counter()
            res = planners[j].plan(inst.grid, inst.start, inst.goal)
            spent = time.perf_counter() - t0
            calls1, net1 = clock.read()
            if res.status is Status.SOLVED:
                done[j] = (spent, res.steps, calls1 - calls0, net1 - net0)
        if len(done) == len(specs):
            for j, row in done.items():
                rows[j].append(row)
    n = len(rows[0])
    ref_time = sum(r[0] for r in rows[0])
    ref_move = ref_time / max(sum(r[1] for r in rows[0]), 1)
    print(f"suite {args.suite}: {n} of {len(instances)} instances solved by every planner\n")
    print(
        "| planner | time ratio | median per instance | ms / move | network calls / move | "
        "network ms / move | ratio without the network |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|")
    for spec, got in zip(specs, rows, strict=True):
        t = sum(r[0] for r in got)
        moves = max(sum(r[1] for r in got), 1)
        calls = sum(r[2] for r in got)
        net = sum(r[3] for r in got)
        median = statistics.median(a[0] / b[0] for a, b in zip(got, rows[0], strict=True))
        print(
            f"| `{spec}` | {t / ref_time:.2f} | {median:.2f} | {1e3 * t / moves:.3f} | "
            f"{calls / moves:.2f} | {1e3 * net / moves:.3f} | "
            f"{(t - net) / moves / ref_move:.2f} |"
        )
    print("\n| move prior | " + " | ".join(f"ms / state at B={b}" for b in BATCHES) + " |")
    print("|---|" + "---:|" * len(BATCHES))
    for model in args.models.split(","):
        print(f"| `{model}` | " + " | ".join(f"{ms:.3f}" for ms in state_cost(model)) + " |")
    return 0


BATCHES = (1, 4, 8, 32)


def state_cost(model: str, repeats: int = 50) -> list[float]:
    """The move prior ``model``'s ms per state at each batch size of :data:`BATCHES` (random
    observations, the network's input shape)."""
    import numpy as np

    from imipath.prior import resolve

    prior = resolve(model)
    fov = prior.encoder.fov
    rng = np.random.default_rng(0)
    out = []
    for b in BATCHES:
        obs = rng.random((b, 4, fov, fov), dtype=np.float32)
        prior.probs(obs)
        t0 = time.perf_counter()
        for _ in range(repeats):
            prior.probs(obs)
        out.append(1e3 * (time.perf_counter() - t0) / repeats / b)
    return out


if __name__ == "__main__":
    sys.exit(main())
