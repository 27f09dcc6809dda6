"""imipath: path planning under partial observability with learned decision priors.

The package follows the ImiPath paper (Liu et al., "Learning Spatiotemporal Decision Priors for
Efficient Path Planning under Partial Observability"). Subpackages import in one direction:
``grid`` -> ``observe`` -> ``search`` -> ``prior`` -> ``planners`` -> ``model`` -> ``data`` ->
``training`` -> ``evaluation`` -> ``integrations`` -> ``viz`` -> ``envs`` -> ``cli``
(``tests/test_layers.py`` holds the order and checks every import against it).
"""

from imipath.errors import (
    CheckpointError,
    ConfigError,
    ImipathError,
    MapError,
    MapFormatError,
    MissingExtraError,
    PathError,
    QueryError,
)

__version__ = "0.1.0"


def __getattr__(name: str) -> object:
    """``imipath.Navigator``, imported on first use (so ``import imipath`` stays light)."""
    if name == "Navigator":
        from imipath.planners.engine.navigator import Navigator

        return Navigator
    raise AttributeError(f"module 'imipath' has no attribute {name!r}")


__all__ = [
    "CheckpointError",
    "ConfigError",
    "ImipathError",
    "MapError",
    "MapFormatError",
    "MissingExtraError",
    "Navigator",
    "PathError",
    "QueryError",
    "__version__",
]
