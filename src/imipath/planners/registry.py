"""The planner registry: names and option specs -> planners (see :mod:`imipath.registry`).

Entries are ``"module:Class"`` strings, imported on first use, so ``import imipath.planners``
stays light (no torch) and a learned planner pulls in its dependencies only when asked for. A
planner is made from a spec, ``NAME`` or ``NAME@key=value@...`` (``astar_local@escape=none``), and
its ``name`` (and so ``PlanResult.planner``) is that spec. The paper's variant names are aliases
that fix options (``imipath_astar_local_f1`` = ``imipath_astar_local@fusion=f1``). Other packages
add planners with :func:`register` or through the ``imipath.planners`` entry-point group.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

from imipath.options import describe
from imipath.planners.base import Planner
from imipath.registry import Registry, Spec, format_value

PLANNERS: Registry[Planner] = Registry("planner", group="imipath.planners")
"""Every planner by name."""


def register(
    name: str,
    entry_point: Callable[..., Planner] | str,
    /,
    *,
    description: str = "",
    **options: Any,
) -> None:
    """Add a planner under ``name``: a class or factory, or ``"package.module:Name"``.

    ``options`` are fixed on every construction (``name`` is then an alias of that variant).
    """
    PLANNERS.register(name, entry_point, description=description, **options)


def available_planners() -> list[str]:
    """The registered planner names, sorted."""
    return PLANNERS.names()


def planner_spec(spec: str | Spec) -> Spec:
    """Parse a planner spec once, against its entry; the other functions here take the result.

    Raises:
        ConfigError: a malformed spec or an unknown name.
    """
    return PLANNERS.spec(spec)


def planner_class(spec: str | Spec) -> Callable[..., Planner]:
    """The class (or factory) behind a spec's name.

    Raises:
        ConfigError: for an unknown name (the message lists the known ones).
    """
    return PLANNERS.factory(spec)


def planner_options(spec: str | Spec) -> dict[str, Any] | None:
    """The options of the planner a spec names, with their values under that spec (the class
    defaults, then the alias's fixed options, then the spec's); ``None`` for a factory that takes
    any keyword."""
    return PLANNERS.options(spec)


def options_help(spec: str | Spec) -> str:
    """The options of the planner a spec names, one per line: name, type, value under the spec,
    declared range or choices, and help (from the class docstring); the alias's fixed options
    are marked ``fixed``.

    Raises:
        ConfigError: an unknown name or option.
    """
    parsed = PLANNERS.spec(spec)
    factory = parsed.entry.load()
    values = parsed.values()
    if values is None or not (dataclasses.is_dataclass(factory) and isinstance(factory, type)):
        return f"{spec}: options are not declared (a factory that takes any keyword)"
    fixed = parsed.entry.options
    rows = [
        (
            doc.name,
            doc.type,
            format_value(values[doc.name]) + (" (fixed)" if doc.name in fixed else ""),
            doc.constraint,
            doc.help,
        )
        for doc in describe(factory)
    ]
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = [f"{spec} options (set them as {parsed.name}@key=value):"]
    for row in rows:
        head = "  ".join(cell.ljust(w) for cell, w in zip(row[:4], widths, strict=True))
        lines.append(f"  {head}  {row[4]}".rstrip())
    return "\n".join(lines)


def make_planner(spec: str | Spec, **options: Any) -> Planner:
    """Build the planner a spec names: ``NAME`` or ``NAME@key=value@...``, or its :class:`Spec`.

    Keyword options add to the spec's; ``None`` values are dropped (the planner's default
    stays). The planner's ``name`` is the spec, with the keyword options that differ from the
    defaults appended.

    Raises:
        ConfigError: unknown name, unknown option (the message lists the valid ones), an option
            fixed by an alias, or a value out of range.
    """
    return PLANNERS.make(spec, **options)


register("astar_global", "imipath.planners.astar:AStarGlobal")
register("astar_local", "imipath.planners.astar_local:AStarLocal")
register("dstar_lite", "imipath.planners.dstar_lite:DStarLite")
_IMIPATH_ASTAR = "imipath.planners.imipath_astar"
register("imipath_astar_global", f"{_IMIPATH_ASTAR}:ImiPathAStarGlobal")
register("imipath_astar_local", f"{_IMIPATH_ASTAR}:ImiPathAStarLocal")
for _fusion in ("f1", "f2"):
    register(
        f"imipath_astar_global_{_fusion}", f"{_IMIPATH_ASTAR}:ImiPathAStarGlobal", fusion=_fusion
    )
    register(
        f"imipath_astar_local_{_fusion}", f"{_IMIPATH_ASTAR}:ImiPathAStarLocal", fusion=_fusion
    )
register("imipath_astar_local_paper", f"{_IMIPATH_ASTAR}:ImiPathAStarLocal", escape="none")
register("stapnet", "imipath.planners.stapnet:STAPNetPlanner")

# The ant-colony family (imipath.planners.aco): six variants x two budgets, classical (``pfaco``),
# ImiPath Hybrid v2 (``imipath_pfaco``) and Hybrid v1 for the ablation (``imipath_pfaco_v1``).
_ACO = "imipath.planners.aco.planners"
for _variant in ("as", "eas", "mmas", "mmas2020", "ihmaco", "pfaco"):
    for _budget, _light in (("full", ""), ("light", "_light")):
        for _prefix, _fusion, _tag in (
            ("", "none", ""),
            ("imipath_", "v2", ""),
            ("imipath_", "v1", "_v1"),
        ):
            register(
                f"{_prefix}{_variant}{_tag}{_light}",
                f"{_ACO}:ACOOnline",
                variant=_variant,
                budget=_budget,
                fusion=_fusion,
            )
register("pfaco_global", f"{_ACO}:ACOGlobal", variant="pfaco", budget="full")
register("pfaco_global_light", f"{_ACO}:ACOGlobal", variant="pfaco", budget="light")
# phi where it is evaluated: the defaults above follow the paper (every window cell an ant can
# reach); ``_window`` names the same thing explicitly (kept for earlier runs); ``_agent`` evaluates
# the network at the agent's cell only (``prior_radius=0``, beyond the paper: faster, and Hybrid v2
# then weights only an ant's first step).
for _fusion, _tag in (("v2", ""), ("v1", "_v1")):
    for _budget, _light in (("full", ""), ("light", "_light")):
        for _where, _radius in (("_window", None), ("_agent", 0)):
            register(
                f"imipath_pfaco{_tag}{_where}{_light}",
                f"{_ACO}:ACOOnline",
                variant="pfaco",
                budget=_budget,
                fusion=_fusion,
                prior_radius=_radius,
            )
# Dynamic scenes (imipath.planners.dynamic): the same view, moving obstacles, STOP.
_DYNAMIC = "imipath.planners.dynamic"
register("dynamic_oracle", f"{_DYNAMIC}.episode:SpaceTimeOracle")
for _name, _cls in (
    ("astar_local", "DynamicAStarLocal"),
    ("dstar_lite", "DynamicDStarLite"),
    ("imipath_astar_local", "DynamicImiPathAStarLocal"),
    ("stapnet", "DynamicSTAPNet"),
):
    register(f"dynamic_{_name}", f"{_DYNAMIC}.planners:{_cls}")
# The TransPath baselines (spec §9): global planners guided by a CF or PPM map, one call per query.
register("wastar_cf", "imipath.planners.transpath:WAStarCF")
register("fs_ppm", "imipath.planners.transpath:FocalPPM")
