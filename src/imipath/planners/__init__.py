"""Planners: A*, the online loop under a partial view, D* Lite, the ant-colony family.

Importing this package never imports torch.
"""

from imipath.planners.base import Planner
from imipath.planners.registry import (
    available_planners,
    make_planner,
    options_help,
    planner_class,
    planner_options,
    register,
)
from imipath.planners.result import PlanResult, Status

__all__ = [
    "PlanResult",
    "Planner",
    "Status",
    "available_planners",
    "make_planner",
    "options_help",
    "planner_class",
    "planner_options",
    "register",
]
