"""Search engines, apart from the planners that run them.

- :mod:`~imipath.search.astar`: the compiled best-first core (A*, weighted A*, the
  window searches of A*_Local);
- :mod:`~imipath.search.dijkstra`: exact cost-to-go fields and the optimal moves they
  imply (the expert's labels, the oracles of the tests);
- :mod:`~imipath.search.prior_astar`: A* with a decision-prior term per move
  (ImiPath_A*).

The ant-colony engine lives with its planners in :mod:`imipath.planners.aco.engine`.
"""
