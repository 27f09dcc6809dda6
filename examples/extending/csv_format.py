"""A map file format added from outside the package: comma-separated 0/1, 1 = blocked.

Usage: ``python examples/extending/csv_format.py MAP.csv`` prints the map in ASCII.
"""

import sys
from pathlib import Path

import numpy as np

from imipath.files import atomic_write
from imipath.grid.formats import MapFormat, load_map, register_format, to_ascii


def read_csv(path: str | Path) -> np.ndarray:
    """``(H, W)`` bool, True = blocked, from rows of comma-separated 0/1."""
    return np.loadtxt(path, delimiter=",", dtype=np.int8, ndmin=2).astype(bool)


def write_csv(path: str | Path, grid: np.ndarray) -> Path:
    """Write ``grid`` ``(H, W)`` as rows of comma-separated 0/1, atomically."""
    with atomic_write(path, "w") as fh:
        np.savetxt(fh, np.asarray(grid, dtype=np.int8), fmt="%d", delimiter=",")
    return Path(path)


register_format(
    MapFormat(name="csv", description="comma-separated 0/1, 1 = blocked", extensions=(".csv",),
              read=read_csv, write=write_csv)
)  # fmt: skip

if __name__ == "__main__":
    print(to_ascii(load_map(sys.argv[1])))
