"""The ant-colony planners as named presets: one frozen config per registered name.

A :class:`ColonyPreset` is a name and the options it fixes on the colony planner (as POGEMA names
its grid configs): the variant (:data:`~imipath.search.colony_rules.VARIANTS`), the budget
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


_WHERE = {"window": (None, "every reachable window cell"), "agent": (0, "the agent's cell only")}

TABLE = """
name                      variant   fusion  where   planner
as                        as        none    -       ACOOnline
imipath_as                as        v2      -       ACOOnline
imipath_as_v1             as        v1      -       ACOOnline
eas                       eas       none    -       ACOOnline
imipath_eas               eas       v2      -       ACOOnline
imipath_eas_v1            eas       v1      -       ACOOnline
mmas                      mmas      none    -       ACOOnline
imipath_mmas              mmas      v2      -       ACOOnline
imipath_mmas_v1           mmas      v1      -       ACOOnline
mmas2020                  mmas2020  none    -       ACOOnline
imipath_mmas2020          mmas2020  v2      -       ACOOnline
imipath_mmas2020_v1       mmas2020  v1      -       ACOOnline
ihmaco                    ihmaco    none    -       ACOOnline
imipath_ihmaco            ihmaco    v2      -       ACOOnline
imipath_ihmaco_v1         ihmaco    v1      -       ACOOnline
pfaco                     pfaco     none    -       ACOOnline
imipath_pfaco             pfaco     v2      -       ACOOnline
imipath_pfaco_v1          pfaco     v1      -       ACOOnline
pfaco_global              pfaco     none    -       ACOGlobal
imipath_pfaco_window      pfaco     v2      window  ACOOnline
imipath_pfaco_agent       pfaco     v2      agent   ACOOnline
imipath_pfaco_v1_window   pfaco     v1      window  ACOOnline
imipath_pfaco_v1_agent    pfaco     v1      agent   ACOOnline
"""
"""The full-budget presets, one a line (``where``: ``-`` leaves ``prior_radius`` at its
default); each has a ``_light`` twin on the light budget."""


def _row(line: str) -> ColonyPreset:
    name, variant, fusion, where, planner = line.split()
    radius, at = _WHERE.get(where, (None, ""))
    return ColonyPreset(name, variant, "full", fusion, radius, at, planner)


_FULL = tuple(_row(line) for line in TABLE.strip().splitlines()[1:])

COLONY_PRESETS: dict[str, ColonyPreset] = {
    p.name: p for full in _FULL for p in (full, _light(full))
}
"""Every colony planner the registry offers, by name."""
