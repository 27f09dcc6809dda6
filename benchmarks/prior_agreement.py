"""How often the network's best move is an optimal one, on the states a search asks about.

Runs ImiPath_A*_Local (``--planner``, a spec) on validation maps (``recovery_validation``'s
generated set) and, for every state the searches send to the network, checks whether the
network's top move keeps a shortest path to the goal on the TRUE map (what the oracle prior of
``oracle_prior.py`` puts all its mass on). The same check on the TRUE window at that cell, with
the same history (the kind of observation the network was trained on), separates what the
network cannot know (unknown cells drawn free) from what it gets wrong anyway.

Usage (from the repository root, one thread)::

    OMP_NUM_THREADS=1 nice -n 10 python benchmarks/prior_agreement.py --per-size 20 \\
        --planner imipath_astar_local@accumulate=true@local_goal=exit@recovery_prior=true
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

import numpy as np
from recovery_validation import generated

from imipath.grid.core import Cell
from imipath.observe.window import WindowView
from imipath.planners import make_planner
from imipath.planners.engine.online import LocalContext
from imipath.planners.imipath_astar import ImiPathAStarLocal, ImiPathAStarLocalPlanner
from imipath.prior import Prior
from imipath.search.dijkstra import distance_field, optimal_moves
from imipath.search.prior_astar import StateFn


class Probe(ImiPathAStarLocalPlanner):
    """Records, per state sent to the prior, the map cell and the history it was built from."""

    def __init__(self, prior: Prior, **opts: object) -> None:
        super().__init__(prior, **opts)  # type: ignore[arg-type]
        self.cells: dict[bytes, tuple[Cell, np.ndarray]] = {}

    def _state_fn(
        self,
        ctx: LocalContext,
        origin: Cell | None = None,
        cells: int | None = None,
        window_at: Callable[[Cell], np.ndarray] | None = None,
    ) -> StateFn:
        inner = super()._state_fn(ctx, origin, cells, window_at)
        oi, oj = ctx.origin if origin is None else origin
        trajectory = np.asarray(ctx.trajectory, dtype=np.int64)

        def state(cell: Cell, path: list[Cell]) -> np.ndarray:
            obs = inner(cell, path)
            tree = np.asarray([(i + oi, j + oj) for i, j in path[1:]], dtype=np.int64)
            hist = np.concatenate([trajectory, tree.reshape(-1, 2)])
            self.cells[obs.tobytes()] = ((cell[0] + oi, cell[1] + oj), hist)
            return obs

        return state


def main() -> None:
    """Parse the arguments; print the agreement rates."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--planner", default="imipath_astar_local")
    parser.add_argument("--size", type=int, default=30)
    parser.add_argument("--per-size", type=int, default=20)
    args = parser.parse_args()
    planner = make_planner(args.planner)
    assert isinstance(planner, ImiPathAStarLocal)
    prior = planner.prior()
    names = ("rho", "mu", "eps", "fusion", "escape", "recovery_prior", "local_goal")
    opts = {k: getattr(planner, k) for k in (*names, "accumulate")}
    asked = agree_belief = agree_true = 0
    for grid, start, goal in generated(args.size, args.per_size):
        probe = Probe(prior, **opts)
        planner.run_local(probe, grid, start, goal)
        field = distance_field(grid, goal)
        view = WindowView(grid, planner.fov)
        keys = list(probe.cells)
        obs = np.stack([np.frombuffer(k, dtype=np.float32) for k in keys]).reshape(
            len(keys), 4, planner.fov, planner.fov
        )
        true_obs = np.stack(
            [
                prior.encoder.encode(view.crop(cell), cell, start, goal, hist)
                for cell, hist in probe.cells.values()
            ]
        )
        best_b = prior.probs(obs).argmax(axis=1)
        best_t = prior.probs(true_obs).argmax(axis=1)
        for (cell, _), kb, kt in zip(probe.cells.values(), best_b, best_t, strict=True):
            if field[cell] == 0 or not np.isfinite(field[cell]):
                continue
            ok = optimal_moves(grid, field, cell)
            asked += 1
            agree_belief += bool(ok[kb])
            agree_true += bool(ok[kt])
    print(f"{args.planner}: {asked} states asked on {args.per_size} maps {args.size}x{args.size}")
    print(f"top move optimal (true map), state as the search built it: {agree_belief / asked:.3f}")
    print(f"top move optimal (true map), true window at the same cell: {agree_true / asked:.3f}")


if __name__ == "__main__":
    main()
