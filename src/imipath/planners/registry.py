"""Planner registry: names -> planner classes, imported lazily.

Entries name a module and a class, so ``import imipath.planners`` stays light (no torch) and a
learned planner only pulls in its dependencies when asked for. Every planner class is a frozen
keyword-only dataclass whose fields are its options, with a ``plan`` method (see
:class:`imipath.planners.base.Planner`).
"""

from __future__ import annotations

import dataclasses
import importlib
from typing import Any

from imipath.errors import ConfigError
from imipath.planners.base import Planner

_REGISTRY: dict[str, tuple[str, str, dict[str, Any]]] = {
    "astar_global": ("imipath.planners.astar", "AStarGlobal", {}),
    "astar_local": ("imipath.planners.astar_local", "AStarLocal", {}),
    "dstar_lite": ("imipath.planners.dstar_lite", "DStarLite", {}),
    "imipath_astar_global": ("imipath.planners.imipath_astar", "ImiPathAStarGlobal", {}),
    "imipath_astar_global_f1": (
        "imipath.planners.imipath_astar",
        "ImiPathAStarGlobal",
        {"fusion": "f1"},
    ),
    "imipath_astar_global_f2": (
        "imipath.planners.imipath_astar",
        "ImiPathAStarGlobal",
        {"fusion": "f2"},
    ),
    "imipath_astar_local": ("imipath.planners.imipath_astar", "ImiPathAStarLocal", {}),
    "imipath_astar_local_f1": (
        "imipath.planners.imipath_astar",
        "ImiPathAStarLocal",
        {"fusion": "f1"},
    ),
    "imipath_astar_local_paper": (
        "imipath.planners.imipath_astar",
        "ImiPathAStarLocal",
        {"escape": "none"},
    ),
    "imipath_astar_local_f2": (
        "imipath.planners.imipath_astar",
        "ImiPathAStarLocal",
        {"fusion": "f2"},
    ),
    "stapnet": ("imipath.model.stapnet_planner", "STAPNetPlanner", {}),
}
"""name -> (module, class, fixed options)."""


def register(name: str, module: str, cls: str, **fixed: Any) -> None:
    """Add a planner under ``name``; ``fixed`` options are passed on every construction."""
    _REGISTRY[name] = (module, cls, dict(fixed))


def available_planners() -> list[str]:
    """The registered planner names, sorted."""
    return sorted(_REGISTRY)


def planner_class(name: str) -> type:
    """The class behind a registered name.

    Raises:
        ConfigError: for an unknown name (the message lists the known ones).
    """
    try:
        module, cls, _ = _REGISTRY[name]
    except KeyError:
        raise ConfigError(
            f"unknown planner {name!r}; choose one of: {', '.join(available_planners())}"
        ) from None
    found: type = getattr(importlib.import_module(module), cls)
    return found


def make_planner(name: str, **options: Any) -> Planner:
    """Build the planner registered as ``name`` with the given options.

    Options a planner does not have are dropped only when they are ``None`` (so callers such as
    the CLI may pass optional flags through); any other unknown option is an error.

    Raises:
        ConfigError: unknown name, unknown option, or an option out of range.
    """
    cls = planner_class(name)
    fixed = _REGISTRY[name][2]
    known = {f.name for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(k for k, v in options.items() if k not in known and v is not None)
    if unknown:
        raise ConfigError(
            f"planner {name!r} has no option {', '.join(unknown)}; "
            f"its options are: {', '.join(sorted(known - set(fixed))) or '(none)'}"
        )
    kwargs = {k: v for k, v in options.items() if k in known and v is not None}
    kwargs.update(fixed)
    planner: Planner = cls(**kwargs)
    return planner


# The ant-colony family (imipath.planners.aco): six variants x two budgets, classical (``pfaco``),
# ImiPath Hybrid v2 (``imipath_pfaco``) and Hybrid v1 for the ablation (``imipath_pfaco_v1``).
_ACO_MODULE = "imipath.planners.aco.planners"
for _variant in ("as", "eas", "mmas", "mmas2020", "ihmaco", "pfaco"):
    for _budget, _light in (("full", ""), ("light", "_light")):
        for _prefix, _fusion, _tag in (
            ("", "none", ""),
            ("imipath_", "v2", ""),
            ("imipath_", "v1", "_v1"),
        ):
            register(
                f"{_prefix}{_variant}{_tag}{_light}",
                _ACO_MODULE,
                "ACOOnline",
                variant=_variant,
                budget=_budget,
                fusion=_fusion,
            )
register("pfaco_global", _ACO_MODULE, "ACOGlobal", variant="pfaco", budget="full")
register("pfaco_global_light", _ACO_MODULE, "ACOGlobal", variant="pfaco", budget="light")
# phi where it is evaluated: the defaults above follow the paper (every window cell an ant can
# reach); ``_window`` names the same thing explicitly (kept for earlier runs); ``_agent`` evaluates
# the network at the agent's cell only (``prior_radius=0``, beyond the paper: faster, and Hybrid v2
# then weights only an ant's first step).
for _fusion, _tag in (("v2", ""), ("v1", "_v1")):
    for _budget, _light in (("full", ""), ("light", "_light")):
        for _where, _radius in (("_window", None), ("_agent", 0)):
            register(
                f"imipath_pfaco{_tag}{_where}{_light}",
                _ACO_MODULE,
                "ACOOnline",
                variant="pfaco",
                budget=_budget,
                fusion=_fusion,
                prior_radius=_radius,
            )
