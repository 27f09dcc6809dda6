"""Planners, each family in one place, all made by spec from one registry.

- A*_Global (:mod:`~imipath.planners.astar`) and A*_Local (:mod:`~imipath.planners.astar_local`);
- the online loop under the ``fov x fov`` view (:mod:`~imipath.planners.online`) and the recovery
  rules (:mod:`~imipath.planners.recovery`);
- ImiPath_A* (:mod:`~imipath.planners.imipath_astar`) and STAPNet alone
  (:mod:`~imipath.planners.stapnet`), guided by a decision prior (:mod:`imipath.prior`);
- D* Lite (:mod:`~imipath.planners.dstar_lite`);
- the ant-colony family, classical and ImiPath (:mod:`~imipath.planners.aco`);
- the TransPath baselines WA*+CF and FS+PPM (:mod:`~imipath.planners.transpath`);
- the planners of dynamic scenes and the space-time oracle (:mod:`~imipath.planners.dynamic`);
- the navigator that runs one of them in a live loop (:mod:`~imipath.planners.navigator`).

The search engines they run are in :mod:`imipath.search`. Importing this package never imports
torch.
"""

from imipath.planners.base import Planner
from imipath.planners.registry import (
    available_planners,
    make_planner,
    options_help,
    planner_class,
    planner_options,
    planner_spec,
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
    "planner_spec",
    "register",
]
