"""The engine every planner family runs on; the families only decide.

- the one step of every episode, static maps, dynamic scenes and the navigator
  (:func:`~imipath.planners.engine.online.take_step`), and the online loop under the
  ``fov x fov`` view around it (:mod:`~imipath.planners.engine.online`);
- the recovery rules that take over when a local planner is stuck
  (:mod:`~imipath.planners.engine.recovery`);
- the results and their statuses (:mod:`~imipath.planners.engine.result`) and the planner
  protocol (:mod:`~imipath.planners.engine.base`);
- the registry of planners by name and spec (:mod:`~imipath.planners.engine.registry`);
- the navigator that runs a planner in a live loop (:mod:`~imipath.planners.engine.navigator`).

A family under the view overrides ``decide`` (its local planner's move from a
:class:`~imipath.planners.engine.online.LocalContext`); the engine owns the observation, the
budget, legality and the end of an episode. The registry names the families by string entry
points, imported on first use, and reads the colony presets (:mod:`imipath.planners.presets`,
names only) when it is imported; no other engine module imports a family.
"""
