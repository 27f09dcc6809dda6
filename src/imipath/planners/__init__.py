"""Planners: the engine they share and the planner families, all made by spec from one registry.

The engine (:mod:`~imipath.planners.engine`): the one step and the online loop under the
``fov x fov`` view (:mod:`~imipath.planners.engine.online`), the recovery rules
(:mod:`~imipath.planners.engine.recovery`), the results (:mod:`~imipath.planners.engine.result`),
the registry (:mod:`~imipath.planners.engine.registry`) and the navigator that runs a planner in a
live loop (:mod:`~imipath.planners.engine.navigator`).

The families, each in one place, each deciding the moves the engine runs:

- A*_Global (:mod:`~imipath.planners.astar`), A*_Local (:mod:`~imipath.planners.astar_local`)
  and A* replanned on the seen map (:mod:`~imipath.planners.astar_replan`);
- ImiPath_A* (:mod:`~imipath.planners.imipath_astar`) and STAPNet alone
  (:mod:`~imipath.planners.stapnet`), guided by a decision prior (:mod:`imipath.prior`);
- ImiPath+ (:mod:`~imipath.planners.imipath_plus`) and its occupancy rule
  (:mod:`~imipath.planners.occupancy`);
- D* Lite (:mod:`~imipath.planners.dstar_lite`);
- the ant-colony family, classical and ImiPath (:mod:`~imipath.planners.aco`), and its named
  presets (:mod:`~imipath.planners.presets`);
- the TransPath baselines WA*+CF and FS+PPM (:mod:`~imipath.planners.transpath`);
- the planners of dynamic scenes and the space-time oracle (:mod:`~imipath.planners.dynamic`).

The search engines they run are in :mod:`imipath.search`. Importing this package never imports
torch.
"""

from imipath.planners.engine.base import Planner
from imipath.planners.engine.registry import (
    available_planners,
    make_planner,
    options_help,
    planner_class,
    planner_options,
    planner_spec,
    register,
)
from imipath.planners.engine.result import PlanResult, Status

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
