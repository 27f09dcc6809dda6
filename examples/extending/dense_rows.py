"""A dense prior read by the compiled search: per-move rows by map cell, filled a tile at a time.

``cell_astar`` adds, to the child ``n`` of an expanded cell ``m`` by move ``k``, the row
``rows[m][k]`` of a :class:`~imipath.search.prior_astar.CellTerms`. The compiled loop reads the
rows itself and calls ``fill`` only when it expands a cell whose tile is not filled yet, so a
prior computed tile by tile costs one Python call per tile, never one per node.
"""

import numpy as np

from imipath.grid.moves import MOVES, NUM_MOVES
from imipath.search.prior_astar import cell_astar

UNIT_MOVES = MOVES / np.linalg.norm(MOVES, axis=1, keepdims=True)  # (8, 2) unit (drow, dcol)


class TowardGoalRows:
    """Rows ``(H, W, 8)`` >= 0: ``kappa * (1 - cos(angle(move, goal - cell)))``, a tile of
    ``tile x tile`` cells computed when the search first needs one of its cells."""

    def __init__(self, shape: tuple[int, int], goal: tuple[int, int], kappa: float = 0.5,
                 tile: int = 16) -> None:  # fmt: skip
        self.goal, self.kappa, self.tile, self.fills = np.asarray(goal), kappa, tile, 0
        self.rows = np.empty((*shape, NUM_MOVES))  # float64, as the search reads them
        self.ready = np.zeros(shape, dtype=np.bool_)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """The rows and the mask of those filled (the search reads both, C-contiguous)."""
        return self.rows, self.ready

    def fill(self, cell: tuple[int, int]) -> None:
        """Compute the rows of the tile holding ``cell``."""
        t, (h, w) = self.tile, self.rows.shape[:2]
        r0, c0 = cell[0] // t * t, cell[1] // t * t
        r1, c1 = min(r0 + t, h), min(c0 + t, w)
        rr, cc = np.mgrid[r0:r1, c0:c1]
        to_goal = np.stack([self.goal[0] - rr, self.goal[1] - cc], axis=-1).astype(float)
        to_goal /= np.maximum(np.linalg.norm(to_goal, axis=-1, keepdims=True), 1.0)
        self.rows[r0:r1, c0:c1] = self.kappa * (1.0 - to_goal @ UNIT_MOVES.T)  # (h, w, 8)
        self.ready[r0:r1, c0:c1] = True
        self.fills += 1


def main() -> None:
    rng = np.random.default_rng(0)
    grid = rng.random((64, 64)) < 0.2
    grid[0, 0] = grid[63, 63] = False
    rows = TowardGoalRows(grid.shape, (63, 63))
    found = cell_astar(
        grid, (0, 0), (63, 63), terms=rows, origin=(0, 0), heuristic="octile", weight=1.0,
        accumulate=0.0,
    )  # fmt: skip
    print(f"found {found.found}: {len(found.path)} cells, {found.explored} expanded, "
          f"{rows.fills} tiles filled")  # fmt: skip


if __name__ == "__main__":
    main()
