"""The ant-colony family: AS, EAS, MMAS, MMAS2020, IHMACO, PFACO and their ImiPath fusions.

- :mod:`~imipath.planners.aco.rules`: each variant's rules and parameters, the budgets.
- :mod:`~imipath.planners.aco.engine`: the compiled colony (one per replan, or on a full map).
- :mod:`~imipath.planners.aco.fusion`: the decision prior in the colony (Hybrid v2 / v1).
- :mod:`~imipath.planners.aco.planners`: the registered planners and the PFACO expert.
"""

from __future__ import annotations

from imipath.planners.aco.engine import ColonyResult, run_colony
from imipath.planners.aco.fusion import FUSIONS, agent_phi, window_phi
from imipath.planners.aco.planners import (
    ACOGlobal,
    ACOLocalPlanner,
    ACOOnline,
    ColonyExpert,
    planner_name,
)
from imipath.planners.aco.rules import BUDGETS, RULES, VARIANTS, VariantRules, variant_rules

__all__ = [
    "BUDGETS",
    "FUSIONS",
    "RULES",
    "VARIANTS",
    "ACOGlobal",
    "ACOLocalPlanner",
    "ACOOnline",
    "ColonyResult",
    "ColonyExpert",
    "VariantRules",
    "agent_phi",
    "planner_name",
    "run_colony",
    "variant_rules",
    "window_phi",
]
