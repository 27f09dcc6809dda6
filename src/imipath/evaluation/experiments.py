"""The paper's tables as experiments: which planners run on which suite, marked against whom.

Each :class:`TableSpec` is one table of the paper (Tables 1, 2, 3, 5 and 6) or one of our own
(the classical planners under partial observability). A table has one block per map scale; a
block names the suite, the planners (registry names, in the paper's row order) and the reference
planner of the Wilcoxon marks. :data:`PAPER_METHODS` maps our planner names to the method names of
the paper's published numbers (``paper_results.csv`` beside this module).

Rows the paper reports but this package cannot run (the TransPath baselines WA*+CF and FS+PPM,
planned for a later release) are listed in :data:`NOT_REPRODUCED` with the reason.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from importlib import resources

SCALES: dict[str, str] = {
    "fov": "FoV Scale",
    "small": "Small",
    "medium": "Medium",
    "medium_large": "Medium-Large",
    "large": "Large",
    "x64": "64x64",
}
"""Suite name -> scale label of the paper's tables (``x64`` is beyond the paper)."""

PAPER_METHODS: dict[str, str] = {
    "as_light": "AS_light",
    "as": "AS",
    "eas_light": "EAS_light",
    "eas": "EAS",
    "mmas_light": "MMAS_light",
    "mmas": "MMAS",
    "mmas2020_light": "MMAS2020_light",
    "mmas2020": "MMAS2020",
    "ihmaco_light": "IHMACO_light",
    "ihmaco": "IHMACO",
    "pfaco_light": "PFACO_light",
    "pfaco": "PFACO",
    "stapnet": "STAPNet",
    "imipath_pfaco_light": "ImiPathlight_PFACO",
    "imipath_pfaco": "ImiPath_PFACO",
    "astar_global": "A*_Global",
    "astar_local": "A*_Local",
    "imipath_astar_global": "ImiPath_A*_Global",
    "imipath_astar_local": "ImiPath_A*_Local",
}
"""Our planner name -> the paper's method name (tables 1-3)."""

ABLATION_METHODS: dict[str, dict[str, str]] = {
    "tab:hybrid_type2": {
        "stapnet": "STAPNet",
        "imipath_astar_global_f1": "ImiPath_(f1)",
        "imipath_astar_global_f2": "ImiPath_(f2)",
        "imipath_astar_global": "ImiPath_(f3)",
    },
    "tab:hybrid_type1": {
        "stapnet": "STAPNet",
        "imipath_pfaco_v1": "ImiPath_PFACO_HybridV1",
        "imipath_pfaco": "ImiPath_PFACO_HybridV2",
    },
}
"""Per ablation table: our planner name -> the paper's row name (tables 5 and 6)."""

NOT_REPRODUCED: dict[str, str] = {
    "WA*+CF": "TransPath baseline (globally informed); not part of this release",
    "FS+PPM": "TransPath baseline (globally informed); not part of this release",
}
"""Paper rows without a counterpart here, with the reason."""

BEYOND_PAPER: frozenset[str] = frozenset(
    {"imipath_pfaco_window", "imipath_pfaco_v1_window", "imipath_astar_local_paper"}
)
"""Rows of our tables that the paper does not have (extra ablation variants)."""

ACO_ALL = (
    "as_light", "as", "eas_light", "eas", "mmas_light", "mmas", "mmas2020_light", "mmas2020",
    "ihmaco_light", "ihmaco", "pfaco_light", "pfaco", "stapnet", "imipath_pfaco_light",
    "imipath_pfaco",
)  # fmt: skip
ACO_SUBSET = (
    "as_light", "as", "eas_light", "eas", "pfaco_light", "pfaco", "stapnet",
    "imipath_pfaco_light", "imipath_pfaco",
)  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class Block:
    """One scale of a table: a suite, its planners in row order, and the reference."""

    suite: str
    planners: tuple[str, ...]
    reference: str | None
    explored: bool = False
    """Whether the table shows explored nodes (deterministic planners)."""


@dataclass(frozen=True, kw_only=True)
class TableSpec:
    """A table: a key (the paper's label where it has one), a caption and its blocks."""

    key: str
    caption: str
    blocks: tuple[Block, ...]
    ratios: tuple[tuple[str, str], ...] = ()
    """(ImiPath planner, baseline) pairs whose ratios the side-by-side table reports."""


def _blocks(suites: tuple[str, ...], planners: tuple[str, ...], ref: str | None, explored: bool):
    return tuple(
        Block(suite=s, planners=planners, reference=ref, explored=explored) for s in suites
    )


PAPER_TABLES: tuple[TableSpec, ...] = (
    TableSpec(
        key="tab:aco_small_medium",
        caption="Table 1: stochastic planners, FoV, Small and Medium scales",
        blocks=(
            Block(suite="fov", planners=ACO_ALL, reference="imipath_pfaco"),
            *_blocks(("small", "medium"), ACO_SUBSET, "imipath_pfaco", False),
        ),
        ratios=(("imipath_pfaco", "pfaco"), ("imipath_pfaco_light", "pfaco_light")),
    ),
    TableSpec(
        key="tab:aco_large",
        caption="Table 2: stochastic planners, Medium-Large and Large scales (and 64x64)",
        blocks=_blocks(("medium_large", "large", "x64"), ACO_SUBSET, "imipath_pfaco", False),
        ratios=(("imipath_pfaco", "pfaco"), ("imipath_pfaco_light", "pfaco_light")),
    ),
    TableSpec(
        key="tab:astar",
        caption="Table 3: deterministic planners across scales",
        blocks=(
            Block(
                suite="fov",
                planners=("astar_global", "stapnet", "imipath_astar_global"),
                reference="imipath_astar_global",
                explored=True,
            ),
            *_blocks(
                ("small", "medium", "medium_large", "large", "x64"),
                ("astar_local", "imipath_astar_local_paper", "imipath_astar_local"),
                "imipath_astar_local",
                True,
            ),
        ),
        ratios=(
            ("imipath_astar_local", "astar_local"),
            ("imipath_astar_global", "astar_global"),
        ),
    ),
    TableSpec(
        key="tab:hybrid_type2",
        caption="Table 5: prior-fusion strategies of the deterministic ImiPath (FoV scale)",
        blocks=(
            Block(
                suite="fov",
                planners=tuple(ABLATION_METHODS["tab:hybrid_type2"]),
                reference="imipath_astar_global",
            ),
        ),
    ),
    TableSpec(
        key="tab:hybrid_type1",
        caption="Table 6: prior-fusion strategies of the stochastic ImiPath (FoV scale)",
        blocks=(
            Block(
                suite="fov",
                planners=(
                    *ABLATION_METHODS["tab:hybrid_type1"],
                    "imipath_pfaco_v1_window",
                    "imipath_pfaco_window",
                ),
                reference="imipath_pfaco",
            ),
        ),
        ratios=(
            ("imipath_pfaco", "imipath_pfaco_v1"),
            ("imipath_pfaco_window", "imipath_pfaco_v1_window"),
        ),
    ),
)
"""The paper's Tables 1, 2, 3, 5 and 6 (Table 4, dynamic scenes, comes with the STOP action)."""

CLASSICAL_TABLE = TableSpec(
    key="classical",
    caption="Classical planners under the 11x11 view (A*_Global sees the whole map)",
    blocks=_blocks(
        ("fov", "small", "medium", "medium_large", "large", "x64", "x128"),
        ("astar_global", "astar_local", "dstar_lite"),
        None,
        True,
    )
    + _blocks(
        ("movingai32", "movingai64", "movingai256"),
        ("astar_global", "astar_local", "dstar_lite"),
        None,
        True,
    ),
)
"""Our table of the classical planners on every generated suite and the MovingAI suites."""


def paper_method(table: str, planner: str) -> str | None:
    """The paper's row name of ``planner`` in ``table``, or None when the paper has no such row."""
    if table in ABLATION_METHODS:
        return ABLATION_METHODS[table].get(planner)
    return PAPER_METHODS.get(planner)


@dataclass(frozen=True, kw_only=True)
class PaperRow:
    """One published row: the paper's numbers for a method at a scale of a table."""

    table: str
    scale: str
    method: str
    apl_mean: float
    apl_sd: float
    time_s: float
    sr_pct: float
    explored_mean: float
    explored_sd: float
    apl_p: str


def _float(text: str) -> float:
    return float(text) if text.strip() else float("nan")


def paper_results() -> dict[tuple[str, str, str], PaperRow]:
    """The paper's published numbers, keyed by (table, scale label, paper method name).

    Source: Tables 1, 2, 3, 5 and 6 of Liu et al., "Learning Spatiotemporal Decision Priors for
    Efficient Path Planning under Partial Observability" (transcribed into
    ``imipath/evaluation/paper_results.csv``; marks: ``-``, ``+``, ``approx``, ``x``).
    """
    text = resources.files("imipath.evaluation").joinpath("paper_results.csv").read_text()
    rows = {}
    for r in csv.DictReader(text.splitlines()):
        row = PaperRow(
            table=r["table"],
            scale=r["scale"],
            method=r["method"],
            apl_mean=_float(r["apl_mean"]),
            apl_sd=_float(r["apl_sd"]),
            time_s=_float(r["time_s"]),
            sr_pct=_float(r["sr_pct"]),
            explored_mean=_float(r["explored_mean"]),
            explored_sd=_float(r["explored_sd"]),
            apl_p=r["apl_p"],
        )
        rows[(row.table, row.scale, row.method)] = row
    return rows


def suite_planners(tables: tuple[TableSpec, ...]) -> dict[str, tuple[str, ...]]:
    """Per suite, the union of the planners all ``tables`` need there, in first-seen order."""
    needed: dict[str, dict[str, None]] = {}
    for table in tables:
        for block in table.blocks:
            needed.setdefault(block.suite, {}).update(dict.fromkeys(block.planners))
    return {suite: tuple(names) for suite, names in needed.items()}
