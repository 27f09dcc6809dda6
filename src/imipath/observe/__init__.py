"""Partial observability: the ``W x W`` view, the agent's knowledge, the observation encoder.

:mod:`imipath.observe.window` holds the view and the knowledge modes, :mod:`imipath.observe.encode`
the 4-channel observation.
"""

from imipath.observe.window import (
    MEMORY_MODES,
    Knowledge,
    SeenPart,
    WindowView,
    check_fov,
    check_memory,
    crop_window,
    in_map,
    in_window,
    to_map,
    to_window,
    view_radius,
    window_origin,
)

__all__ = [
    "MEMORY_MODES",
    "Knowledge",
    "SeenPart",
    "WindowView",
    "check_fov",
    "check_memory",
    "crop_window",
    "in_map",
    "in_window",
    "to_map",
    "to_window",
    "view_radius",
    "window_origin",
]
