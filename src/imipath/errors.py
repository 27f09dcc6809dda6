"""The exception tree of imipath.

Every error the library raises on bad input derives from :class:`ImipathError`; the CLI turns
each into one line on stderr and exit code 2.
"""

from __future__ import annotations


class ImipathError(Exception):
    """Base class of every error imipath raises on purpose."""


class MapError(ImipathError, ValueError):
    """A map array is not a valid occupancy grid (wrong dtype, shape, empty...)."""


class MapFormatError(MapError):
    """A map or scenario file cannot be read: unknown format, malformed header, ragged rows."""


class QueryError(ImipathError, ValueError):
    """A start or goal is out of bounds, blocked, or otherwise not a valid query."""


class ConfigError(ImipathError, ValueError):
    """A configuration value is out of its allowed range, or a name is unknown."""


class PathError(ImipathError):
    """A path breaks the grid rules (not contiguous, leaves the map, enters a blocked cell...)."""


class CheckpointError(ImipathError):
    """A model checkpoint is missing, corrupt, or does not match this code (channels, moves...)."""


class DatasetError(ImipathError):
    """A demonstration dataset is missing, corrupt, or does not match this code (versions...)."""


class EpisodeError(ImipathError, RuntimeError):
    """An environment step out of turn: before ``reset()``, or after the episode ended."""


class ExecutorError(ImipathError, RuntimeError):
    """The executor that runs work in parallel could not start (a Ray runtime that did not
    come up under the machine's memory limit, an unreachable cluster address)."""


class MissingExtraError(ImipathError, ImportError):
    """An optional dependency is not installed; the message names the extra that provides it.

    Also an :class:`ImportError`, so code that guards an import with ``except ImportError`` keeps
    working.
    """


__all__ = [
    "CheckpointError",
    "ConfigError",
    "DatasetError",
    "EpisodeError",
    "ExecutorError",
    "ImipathError",
    "MapError",
    "MapFormatError",
    "MissingExtraError",
    "PathError",
    "QueryError",
]
