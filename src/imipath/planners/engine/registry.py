"""The planner registry: names and option specs -> planners (see :mod:`imipath.registry`).

Entries are ``"module:Class"`` strings, imported on first use, so ``import imipath.planners``
stays light (no torch) and a learned planner pulls in its dependencies only when asked for. A
planner is made from a spec, ``NAME`` or ``NAME@key=value@...`` (``astar_local@escape=none``), and
its ``name`` (and so ``PlanResult.planner``) is that spec. The paper's variant names are aliases
that fix options (``imipath_astar_local_f1`` = ``imipath_astar_local@fusion=f1``); the colony
planners are the named presets of :mod:`imipath.planners.presets`. Other packages
add planners with :func:`register` or through the ``imipath.planners`` entry-point group.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

from imipath.options import describe
from imipath.planners.engine.base import Planner
from imipath.planners.presets import COLONY_PRESETS
from imipath.registry import Registry, Spec, format_value

PLANNERS: Registry[Planner] = Registry(
    "planner", group="imipath.planners", listing="imipath plan --list-planners"
)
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


GROUPS: dict[str, str] = {}
"""Planner name -> the heading ``imipath plan --list-planners`` lists it under."""

GLOBAL, ONLINE, LEARNED, COLONY, DYNAMIC = (
    "Global: the whole map is known",
    "Online: the agent sees a fov x fov window (the paper's setting)",
    "ImiPath: the online search with the learned decision prior",
    "Ant colonies under the window (imipath_*: with the prior; *_light: the small budget)",
    "Dynamic scenes: moving obstacles (plan --scene)",
)


def _add(group: str, name: str, entry_point: str, description: str, **options: Any) -> None:
    register(name, entry_point, description=description, **options)
    GROUPS[name] = group


def planner_listing() -> list[tuple[str, list[tuple[str, str]]]]:
    """Every registered planner as ``(heading, [(name, description), ...])``, the headings in
    a fixed order; planners added by other packages come last, under ``"Other"``."""
    groups: dict[str, list[tuple[str, str]]] = {
        g: [] for g in (GLOBAL, ONLINE, LEARNED, COLONY, DYNAMIC)
    }
    for name in available_planners():
        groups.setdefault(GROUPS.get(name, "Other"), []).append(
            (name, PLANNERS.entry(name).description)
        )
    return [(g, rows) for g, rows in groups.items() if rows]


_IMIPATH_ASTAR = "imipath.planners.imipath_astar"
_add(
    GLOBAL, "astar_global", "imipath.planners.astar:AStarGlobal", "A* on the whole map: the optimum"
)
_add(
    GLOBAL,
    "imipath_astar_global",
    f"{_IMIPATH_ASTAR}:ImiPathAStarGlobal",
    "A* on the whole map with the prior term in its cost (f3)",
)
_add(ONLINE, "astar_local", "imipath.planners.astar_local:AStarLocal", "A* inside the window")
_add(ONLINE, "dstar_lite", "imipath.planners.dstar_lite:DStarLite", "D* Lite on the seen map")
_add(
    ONLINE,
    "astar_replan",
    "imipath.planners.astar_replan:AStarReplan",
    "A* on the seen map, replanned when the view changes it",
)
_add(
    ONLINE,
    "stapnet",
    "imipath.planners.stapnet:STAPNetPlanner",
    "STAPNet alone: its most likely legal move, no search",
)
_add(
    LEARNED,
    "imipath_astar_local",
    f"{_IMIPATH_ASTAR}:ImiPathAStarLocal",
    "ImiPath_A*_Local (f3) with the recovery of astar_local",
)
_add(
    LEARNED,
    "imipath_astar_local_paper",
    f"{_IMIPATH_ASTAR}:ImiPathAStarLocal",
    "ImiPath_A*_Local as the paper writes it: no recovery (may stall)",
    escape="none",
)
_add(
    LEARNED,
    "imipath_astar_local_plus",
    "imipath.planners.imipath_plus:ImiPathAStarLocalPlus",
    "ImiPath+ (beyond the paper): an occupancy prior over the seen map, expected-cost search",
)
_add(
    LEARNED,
    "imipath_pfaco_plus",
    "imipath.planners.imipath_plus:ImiPathPFACOPlus",
    "ImiPath+ PFACO (beyond the paper): the field prior in the colony and the recovery",
)
for _fusion in ("f1", "f2"):
    _add(
        GLOBAL,
        f"imipath_astar_global_{_fusion}",
        f"{_IMIPATH_ASTAR}:ImiPathAStarGlobal",
        f"imipath_astar_global with the fusion {_fusion}",
        fusion=_fusion,
    )
    _add(
        LEARNED,
        f"imipath_astar_local_{_fusion}",
        f"{_IMIPATH_ASTAR}:ImiPathAStarLocal",
        f"imipath_astar_local with the fusion {_fusion}",
        fusion=_fusion,
    )

# The ant-colony family (imipath.planners.aco): named presets, one per registered name, with
# the paper's defaults for where phi is evaluated (:mod:`imipath.planners.presets`).
for _preset in COLONY_PRESETS.values():
    _add(
        GLOBAL if _preset.planner == "ACOGlobal" else COLONY,
        _preset.name,
        _preset.entry_point,
        _preset.description,
        **_preset.options,
    )
# Dynamic scenes (imipath.planners.dynamic): the same view, moving obstacles, STOP.
_DYNAMIC = "imipath.planners.dynamic"
_add(
    DYNAMIC,
    "dynamic_oracle",
    f"{_DYNAMIC}.episode:SpaceTimeOracle",
    "space-time A* knowing every trajectory: the optimum",
)
for _name, _cls in (
    ("astar_local", "DynamicAStarLocal"),
    ("dstar_lite", "DynamicDStarLite"),
    ("imipath_astar_local", "DynamicImiPathAStarLocal"),
    ("stapnet", "DynamicSTAPNet"),
):
    _add(
        DYNAMIC,
        f"dynamic_{_name}",
        f"{_DYNAMIC}.planners:{_cls}",
        f"{_name} among moving obstacles",
    )
# The TransPath baselines (spec §9): global planners guided by a CF or PPM map, one call per query.
_add(
    GLOBAL,
    "wastar_cf",
    "imipath.planners.transpath:WAStarCF",
    "TransPath: weighted A* on a predicted correction factor",
)
_add(
    GLOBAL,
    "fs_ppm",
    "imipath.planners.transpath:FocalPPM",
    "TransPath: focal search on a predicted path-probability map",
)
