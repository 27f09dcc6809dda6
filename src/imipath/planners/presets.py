"""The ant-colony planners as named presets: one frozen config per registered name.

A :class:`ColonyPreset` is a name and the options it fixes on the colony planner (as POGEMA names
its grid configs): the variant (:data:`~imipath.planners.aco.rules.VARIANTS`), the budget
(``full`` or ``light``), the fusion with the prior (``none``: the classical colony; ``v2``:
ImiPath Hybrid v2; ``v1``: Hybrid v1, for the ablation) and where phi is evaluated
(``prior_radius``: ``None`` every window cell an ant can reach, as the paper; ``0`` the agent's
cell only, beyond the paper). :data:`COLONY_PRESETS` holds every name the registry offers; each
name is spelt out here, and a spec may still override any option (``pfaco@ants=20``).

The name rule the presets follow: ``[imipath_]VARIANT[_v1][_window|_agent][_light]``, and
``pfaco_global[_light]`` for the one colony on the whole map. This module imports nothing of the
colony code: the registry reads it at import time.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

COLONY_MODULE = "imipath.planners.aco.planners"
"""Where the colony planners live (their entry points name it)."""

TITLES: dict[str, str] = {
    "as": "Ant System",
    "eas": "Elitist Ant System",
    "mmas": "MAX-MIN Ant System",
    "mmas2020": "MAX-MIN Ant System as in Skinderowicz (2020)",
    "ihmaco": "IHMACO",
    "pfaco": "PFACO",
}
"""Colony variant -> its name in descriptions."""


@dataclass(frozen=True)
class ColonyPreset:
    """One registered colony planner: its name and the options it fixes.

    Attributes:
        name: the registry name.
        variant: the colony's update rule (a key of :data:`TITLES`).
        budget: ``"full"`` or ``"light"`` (fewer ants and iterations).
        fusion: ``"none"``, ``"v2"`` or ``"v1"`` (how the prior enters the transition rule).
        prior_radius: where phi is evaluated (``None``: the paper's window cells; ``0``: the
            agent's cell); fixed only when ``where`` is given.
        where: how the description names ``prior_radius`` (``""``: left at its default).
        planner: ``"ACOOnline"`` (under the view) or ``"ACOGlobal"`` (the whole map).
    """

    name: str
    variant: str
    budget: str = "full"
    fusion: str = "none"
    prior_radius: int | None = None
    where: str = ""
    planner: str = "ACOOnline"

    @property
    def entry_point(self) -> str:
        """``module:Class`` of the planner the preset configures."""
        return f"{COLONY_MODULE}:{self.planner}"

    @property
    def options(self) -> dict[str, Any]:
        """The options the preset fixes."""
        out: dict[str, Any] = {"variant": self.variant, "budget": self.budget}
        if self.planner == "ACOOnline":
            out["fusion"] = self.fusion
        if self.where:
            out["prior_radius"] = self.prior_radius
        return out

    @property
    def description(self) -> str:
        """One line for ``imipath plan --list-planners``."""
        if self.planner == "ACOGlobal":
            return f"one {TITLES[self.variant]} colony on the whole map, {self.budget} budget"
        if self.where:
            return (
                f"{TITLES[self.variant]} with the prior ({self.fusion}) at {self.where}, "
                f"{self.budget} budget"
            )
        hybrid = {
            "none": "",
            "v2": " with the prior (Hybrid v2)",
            "v1": " with the prior (Hybrid v1)",
        }
        return f"{TITLES[self.variant]}{hybrid[self.fusion]}, {self.budget} budget"


def _light(preset: ColonyPreset) -> ColonyPreset:
    """The same preset on the light budget (its name with ``_light``)."""
    return ColonyPreset(
        name=f"{preset.name}_light",
        variant=preset.variant,
        budget="light",
        fusion=preset.fusion,
        prior_radius=preset.prior_radius,
        where=preset.where,
        planner=preset.planner,
    )


_WINDOW, _AGENT = "every reachable window cell", "the agent's cell only"
_FULL: tuple[ColonyPreset, ...] = (
    ColonyPreset("as", "as"),
    ColonyPreset("imipath_as", "as", fusion="v2"),
    ColonyPreset("imipath_as_v1", "as", fusion="v1"),
    ColonyPreset("eas", "eas"),
    ColonyPreset("imipath_eas", "eas", fusion="v2"),
    ColonyPreset("imipath_eas_v1", "eas", fusion="v1"),
    ColonyPreset("mmas", "mmas"),
    ColonyPreset("imipath_mmas", "mmas", fusion="v2"),
    ColonyPreset("imipath_mmas_v1", "mmas", fusion="v1"),
    ColonyPreset("mmas2020", "mmas2020"),
    ColonyPreset("imipath_mmas2020", "mmas2020", fusion="v2"),
    ColonyPreset("imipath_mmas2020_v1", "mmas2020", fusion="v1"),
    ColonyPreset("ihmaco", "ihmaco"),
    ColonyPreset("imipath_ihmaco", "ihmaco", fusion="v2"),
    ColonyPreset("imipath_ihmaco_v1", "ihmaco", fusion="v1"),
    ColonyPreset("pfaco", "pfaco"),
    ColonyPreset("imipath_pfaco", "pfaco", fusion="v2"),
    ColonyPreset("imipath_pfaco_v1", "pfaco", fusion="v1"),
    ColonyPreset("pfaco_global", "pfaco", planner="ACOGlobal"),
    ColonyPreset("imipath_pfaco_window", "pfaco", fusion="v2", where=_WINDOW),
    ColonyPreset("imipath_pfaco_agent", "pfaco", fusion="v2", prior_radius=0, where=_AGENT),
    ColonyPreset("imipath_pfaco_v1_window", "pfaco", fusion="v1", where=_WINDOW),
    ColonyPreset("imipath_pfaco_v1_agent", "pfaco", fusion="v1", prior_radius=0, where=_AGENT),
)
"""The full-budget presets; each has a ``_light`` twin."""

COLONY_PRESETS: dict[str, ColonyPreset] = {
    p.name: p for full in _FULL for p in (full, _light(full))
}
"""Every colony planner the registry offers, by name."""
