"""Search engines, apart from the planners that run them.

- :mod:`~imipath.search.astar`: the compiled best-first core (A*, weighted A*, the window
  searches of A*_Local), with a hook for a per-move prior term;
- :mod:`~imipath.search.prior_astar`: that core run with the hook (ImiPath_A*'s ``f'``);
- :mod:`~imipath.search.dijkstra`: exact cost-to-go fields and the optimal moves they imply
  (the expert's labels, the oracles of the tests);
- :mod:`~imipath.search.spacetime`: space-time A* over ``(cell, time)`` with waiting, against
  moving obstacles;
- :mod:`~imipath.search.colony`: the compiled ant colony (one per replan, or on a full map), with
  each variant's rules and the budgets in :mod:`~imipath.search.colony_rules` (the planners of
  :mod:`imipath.planners.aco` and the colony experts of :mod:`imipath.data.experts` run it).

TransPath's focal search lives with its planners in :mod:`imipath.planners.transpath`.
"""
