"""Grid world: maps, moves, file formats, generators."""

from imipath.grid.core import (
    Cell,
    as_cell,
    in_bounds,
    is_free,
    legal_moves,
    move_allowed,
    neighbors,
    validate_grid,
    validate_query,
)
from imipath.grid.moves import (
    MOVE_COST,
    MOVE_NAMES,
    MOVES,
    MOVES_VERSION,
    NUM_MOVES,
    STOP,
    move_index,
    octile,
)
from imipath.grid.paths import check_path, path_length

__all__ = [
    "MOVES",
    "MOVES_VERSION",
    "MOVE_COST",
    "MOVE_NAMES",
    "NUM_MOVES",
    "STOP",
    "Cell",
    "as_cell",
    "check_path",
    "in_bounds",
    "is_free",
    "legal_moves",
    "move_allowed",
    "move_index",
    "neighbors",
    "octile",
    "path_length",
    "validate_grid",
    "validate_query",
]
