"""The ant-colony family: AS, EAS, MMAS, MMAS2020, IHMACO, PFACO and their ImiPath fusions.

- :mod:`~imipath.planners.aco.fusion`: the decision prior in the colony (Hybrid v2 / v1).
- :mod:`~imipath.planners.aco.planners`: the registered planners.

The colony itself is a search engine: :mod:`~imipath.search.colony` (the compiled colony, one per
replan or on a full map) and :mod:`~imipath.search.colony_rules` (each variant's rules and
parameters, the budgets), re-exported here. The colony experts (``--expert pfaco``, ``as``) are
:class:`imipath.data.experts.ColonyExpert`.
"""

from __future__ import annotations

from imipath.planners.aco.fusion import FUSIONS, agent_phi, window_phi
from imipath.planners.aco.planners import (
    ACOGlobal,
    ACOLocalPlanner,
    ACOOnline,
    planner_name,
)
from imipath.search.colony import ColonyResult, run_colony
from imipath.search.colony_rules import BUDGETS, RULES, VARIANTS, VariantRules, variant_rules

__all__ = [
    "BUDGETS",
    "FUSIONS",
    "RULES",
    "VARIANTS",
    "ACOGlobal",
    "ACOLocalPlanner",
    "ACOOnline",
    "ColonyResult",
    "VariantRules",
    "agent_phi",
    "planner_name",
    "run_colony",
    "variant_rules",
    "window_phi",
]
