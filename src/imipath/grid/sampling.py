"""Connected components, start/goal sampling and solvable benchmark instances.

Connectivity under the 8-connected move rules of :mod:`imipath.grid.core` equals 4-connectivity,
whichever the corner rule: an orthogonal move is legal under both rules, and a legal diagonal move
needs at least one of its two orthogonal side cells free (both without corner cutting), so the
two cells it joins are also joined by two orthogonal moves through that side cell. Components are
therefore the 4-connected components of the free cells; the ``corner_cutting`` argument is kept so
callers can pass their planner's rule, and the tests check both rules against a breadth-first
search that uses :func:`~imipath.grid.core.move_allowed` directly.

Per-instance randomness comes from :func:`instance_rngs` (``SeedSequence.spawn``), so instance
``i`` of a suite is the same whatever the number of instances.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from imipath.errors import ConfigError, QueryError
from imipath.grid.core import Cell, validate_grid, validate_query
from imipath.grid.generators import Shape, as_shape, generate_map
from imipath.grid.moves import SQRT2

logger = logging.getLogger(__name__)

_FOUR = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=bool)


def connected_components(grid: np.ndarray, *, corner_cutting: bool = False) -> np.ndarray:
    """Label the connected components of the free cells.

    Args:
        grid: bool map ``(H, W)``, True = blocked.
        corner_cutting: the diagonal-move rule; it does not change the components (see the
            module docstring), and is accepted so callers can pass their planner's rule.

    Returns:
        int32 labels ``(H, W)``: ``0..K-1`` on free cells, numbered in row-major order of each
        component's first cell; ``-1`` on blocked cells.
    """
    del corner_cutting  # same components under both rules
    grid = validate_grid(grid)
    labels, _ = ndimage.label(~grid, structure=_FOUR)
    out = labels.astype(np.int32, copy=False)
    out -= 1
    return out


def _octile_to(cells: np.ndarray, cell: Cell) -> np.ndarray:
    """Octile distances from ``cell`` to each row of ``cells`` ``(N, 2)``."""
    d = np.abs(cells - np.asarray(cell))
    return d.max(axis=1) + (SQRT2 - 1.0) * d.min(axis=1)


def sample_query(
    grid: np.ndarray,
    *,
    rng: np.random.Generator,
    min_distance: float = 0.0,
    corner_cutting: bool = False,
    max_tries: int = 1000,
) -> tuple[Cell, Cell]:
    """Draw a start and a goal: distinct free cells in the same component, far enough apart.

    The start is uniform over free cells whose component has at least two cells; the goal is
    uniform over the cells of the start's component at octile distance ``>= min_distance``. When a
    start has no such goal, another start is drawn, up to ``max_tries`` starts.

    Args:
        grid: bool map ``(H, W)``, True = blocked.
        rng: the random source.
        min_distance: smallest octile distance between start and goal, in cells (>= 0).
        corner_cutting: the diagonal-move rule of the planner that will solve the query.
        max_tries: number of starts to try before giving up (>= 1).

    Returns:
        ``(start, goal)`` as ``(row, col)`` tuples.

    Raises:
        ConfigError: ``min_distance`` negative or not finite, ``max_tries`` below 1.
        QueryError: no two free cells are connected, or no connected pair was found at
            ``min_distance`` within ``max_tries`` starts.
    """
    grid = validate_grid(grid)
    if not isinstance(min_distance, (int, float)) or not (
        math.isfinite(min_distance) and min_distance >= 0
    ):
        raise ConfigError(f"min_distance must be a finite number >= 0, got {min_distance!r}")
    if not isinstance(max_tries, int) or max_tries < 1:
        raise ConfigError(f"max_tries must be an integer >= 1, got {max_tries!r}")
    h, w = grid.shape
    longest = (SQRT2 - 1.0) * (min(h, w) - 1) + (max(h, w) - 1)
    if min_distance > longest + 1e-9:
        raise QueryError(
            f"min_distance {min_distance} exceeds the longest octile distance {longest:.3f} "
            f"of a {h}x{w} map"
        )
    flat = connected_components(grid, corner_cutting=corner_cutting).ravel()
    free = flat >= 0
    sizes = np.bincount(flat[free])
    in_pair = np.zeros(flat.size, dtype=bool)
    in_pair[free] = sizes[flat[free]] >= 2
    eligible = np.flatnonzero(in_pair)
    if eligible.size == 0:
        raise QueryError(f"the {h}x{w} map has no two connected free cells")
    order = np.argsort(flat, kind="stable")  # blocked cells first, then label by label
    bounds = np.concatenate(([0], np.cumsum(sizes)))
    n_blocked = int(grid.sum())
    for _ in range(max_tries):
        s = int(eligible[rng.integers(eligible.size)])
        start = (s // w, s % w)
        lab = int(flat[s])
        members = order[n_blocked + bounds[lab] : n_blocked + bounds[lab + 1]]
        cells = np.stack((members // w, members % w), axis=1)
        ok = _octile_to(cells, start) >= min_distance - 1e-9
        ok &= members != s
        if ok.any():
            g = int(members[np.flatnonzero(ok)[rng.integers(int(ok.sum()))]])
            return start, (g // w, g % w)
    raise QueryError(
        f"no connected start/goal pair at octile distance >= {min_distance} found in "
        f"{max_tries} tries on the {h}x{w} map; lower min_distance or use another map"
    )


@dataclass(frozen=True, kw_only=True, eq=False)
class Instance:
    """One planning problem: a map and a query whose goal is reachable from its start.

    Attributes:
        grid: bool map ``(H, W)``, True = blocked.
        start: start cell ``(row, col)``.
        goal: goal cell ``(row, col)``, in the start's connected component.
        family: the map family the grid came from (a key of ``generators.FAMILIES``).
        params: the family parameters the map was drawn with (defaults left out).
        corner_cutting: the diagonal-move rule the query was checked under.
        map_tries: how many maps were drawn before one admitted a query (>= 1).
    """

    grid: np.ndarray
    start: Cell
    goal: Cell
    family: str
    params: dict[str, object] = field(default_factory=dict)
    corner_cutting: bool = False
    map_tries: int = 1

    def __post_init__(self) -> None:
        grid = validate_grid(self.grid)
        start, goal = validate_query(grid, self.start, self.goal)
        object.__setattr__(self, "grid", grid)
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "goal", goal)

    @property
    def shape(self) -> tuple[int, int]:
        """Map shape ``(H, W)``."""
        return int(self.grid.shape[0]), int(self.grid.shape[1])


def generate_instance(
    family: str,
    size: Shape,
    *,
    rng: np.random.Generator,
    min_distance: float = 0.0,
    corner_cutting: bool = False,
    max_map_tries: int = 50,
    **params: object,
) -> Instance:
    """Draw a map of ``family`` and a solvable query on it, redrawing the map when needed.

    Args:
        family: a key of :data:`imipath.grid.generators.FAMILIES`.
        size: map size, ``int`` or ``(H, W)``, sides >= 11.
        rng: the random source for both the map and the query.
        min_distance: smallest octile start-goal distance, in cells.
        corner_cutting: the diagonal-move rule of the planner that will solve it.
        max_map_tries: maps to draw before giving up (>= 1).
        **params: family parameters, passed to :func:`~imipath.grid.generators.generate_map`.

    Returns:
        An :class:`Instance` whose goal is reachable from its start.

    Raises:
        ConfigError: bad family, size, parameters, ``min_distance`` or ``max_map_tries``.
        QueryError: no map in ``max_map_tries`` draws admitted a query.
    """
    if not isinstance(max_map_tries, int) or max_map_tries < 1:
        raise ConfigError(f"max_map_tries must be an integer >= 1, got {max_map_tries!r}")
    hw = as_shape(size)
    last: QueryError | None = None
    for attempt in range(1, max_map_tries + 1):
        grid = generate_map(family, hw, rng=rng, **params)
        try:
            start, goal = sample_query(
                grid, rng=rng, min_distance=min_distance, corner_cutting=corner_cutting
            )
        except QueryError as err:
            last = err
            logger.debug("map %d of %s %s admits no query: %s", attempt, family, hw, err)
            continue
        return Instance(
            grid=grid,
            start=start,
            goal=goal,
            family=family,
            params=dict(params),
            corner_cutting=corner_cutting,
            map_tries=attempt,
        )
    raise QueryError(
        f"none of {max_map_tries} {family} maps of size {hw} admitted a query with "
        f"min_distance {min_distance} (last: {last}); lower min_distance or raise max_map_tries"
    )


def instance_rngs(seed: int, n: int) -> list[np.random.Generator]:
    """One independent generator per instance, from ``SeedSequence(seed).spawn(n)``.

    Instance ``i`` gets the same stream whatever ``n`` is, so a suite of 100 instances starts
    with the suite of 10.

    Args:
        seed: the suite seed, an integer >= 0.
        n: number of instances, >= 0.

    Raises:
        ConfigError: a negative or non-integer ``seed`` or ``n``.
    """
    for name, value in (("seed", seed), ("n", n)):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 0:
            raise ConfigError(f"{name} must be an integer >= 0, got {value!r}")
    children = np.random.SeedSequence(int(seed)).spawn(int(n))
    return [np.random.default_rng(child) for child in children]
