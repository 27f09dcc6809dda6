"""The receding-horizon loop every planner under partial observability runs (spec §7).

One episode: observe the ``fov x fov`` window at the agent's cell, choose the local goal
``g_local``, let a :class:`LocalPlanner` decide a move from what the agent knows, execute it, and
repeat until the goal is reached or ``max_steps`` (default ``H * W``) moves are spent.

The true map is read only through :class:`~imipath.observe.window.WindowView` at the agent's
current cell; the local planner gets a :class:`LocalContext` (the current window and the agent's
:class:`~imipath.observe.window.Knowledge`), never the map. That is the no-peeking rule of
spec §3, and ``tests/test_no_peeking.py`` checks it for every online planner.

``g_local`` (spec §7): the goal when it lies inside the window, else the goal's projection P'_g
on the window (spec §4, polar). When that cell is blocked or cannot be reached from the agent by
moves inside the window, it is replaced by the reachable free window cell with the smallest octile
distance to it; ties go to the cell closer (octile) to the true goal, then to the first cell in
row-major order. The same fallback applies to a visible goal that cannot be reached inside the
window (the agent then heads for the closest reachable cell instead of giving up).

One job per module: :mod:`~.context` (what a local planner sees and answers), :mod:`~.local_goal`
(``g_local`` and its fallbacks), :mod:`~.step` (the one step every episode runs, static maps,
dynamic scenes and the navigator: budget, observation, decision, legality), :mod:`~.loop` (the
static episode) and :mod:`~.planner` (the options of the view, the base of the online planners).
"""

from imipath.planners.engine.online.context import (
    LocalContext,
    LocalDecision,
    LocalPlanner,
    first_move_decision,
    nearest_unvisited,
)
from imipath.planners.engine.online.local_goal import (
    local_goal,
    nearest_reachable,
    window_reachable,
)
from imipath.planners.engine.online.loop import StepObserver, observing_steps, run_episode
from imipath.planners.engine.online.planner import (
    OnlinePlanner,
    SeenMapPlanner,
    ViewOptions,
    require_seen,
)
from imipath.planners.engine.online.step import (
    Decided,
    DecisionObserver,
    Episode,
    WorldHook,
    check_max_steps,
    observe_step,
    take_step,
)

__all__ = [
    "Decided",
    "DecisionObserver",
    "Episode",
    "LocalContext",
    "LocalDecision",
    "LocalPlanner",
    "OnlinePlanner",
    "SeenMapPlanner",
    "StepObserver",
    "ViewOptions",
    "WorldHook",
    "check_max_steps",
    "first_move_decision",
    "local_goal",
    "nearest_reachable",
    "nearest_unvisited",
    "observe_step",
    "observing_steps",
    "require_seen",
    "run_episode",
    "take_step",
    "window_reachable",
]
