"""The paper's tables as experiments: which planners run on which suite, marked against whom.

Each :class:`TableSpec` is one table of the paper (Tables 1, 2, 3, 5 and 6) on one benchmark, or
one of our own (the classical planners under partial observability). A table has one block per
map scale; a block names the suite, the planners (specs, in the paper's row order) and the
reference planner of the Wilcoxon marks. The paper's protocol runs on the ``paper_*`` suites (maps
cut from the public datasets' test splits), with the paper-size models: STAPNet trained on A*_Global
demonstrations for the deterministic tables, on PFACO demonstrations for the stochastic ones (each
learned row names its model in its spec). :data:`PAPER_METHODS` maps our specs to the method names
of the paper's published numbers (``paper_results.csv`` beside this module); rows beyond the paper
are in :data:`BEYOND_PAPER`. The like-for-like pairs of ``fair.csv`` are each block's ``fair``.

Rows the paper reports but this package cannot run are listed in :data:`NOT_REPRODUCED` with the
reason. The TransPath baselines WA*+CF and FS+PPM (``wastar_cf``, ``fs_ppm``: global planners, the
networks trained on our data, docs/transpath.md) sit in Table 3's FoV block.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable
from dataclasses import dataclass
from importlib import resources

from imipath.evaluation.stats import paper_mark

SCALE_LABELS: dict[str, str] = {
    "fov": "FoV Scale",
    "small": "Small",
    "medium": "Medium",
    "medium_large": "Medium-Large",
    "large": "Large",
    "x64": "64x64",
}
"""Scale key -> label of the paper's tables (``x64`` is beyond the paper)."""

BENCHMARKS: dict[str, dict[str, str]] = {
    "paper": {k: f"paper_{k}" for k in ("fov", "small", "medium", "medium_large", "large")},
    "generated": {k: k for k in SCALE_LABELS},
}
"""Benchmark -> scale key -> suite. ``paper``: the paper's protocol, maps cut from the public
datasets' test splits; ``generated``: our procedural families (a second benchmark, with 64x64)."""

SCENARIO_LABELS: dict[str, str] = {
    "congestion_low": "Scenario1",
    "congestion_high": "Scenario2",
    "crossing": "Scenario3",
    "dynamic": "dynamic suite",
}
"""Scene suite -> its label in Table 4 (the paper's three scenarios, and our suite)."""

SCALES: dict[str, str] = {
    suite: SCALE_LABELS[scale] for scales in BENCHMARKS.values() for scale, suite in scales.items()
} | SCENARIO_LABELS
"""Suite name -> scale label of the paper's tables."""

DETERMINISTIC_MODEL = "paper_astar"
"""The model of the deterministic tables (3 and 5): the paper config trained on A*_Global."""

STOCHASTIC_MODEL = "paper_pfaco"
"""The model of the stochastic tables (1, 2 and 6): the paper config trained on PFACO."""


def with_model(name: str, model: str) -> str:
    """The spec of a learned planner with ``model`` (``stapnet@model=paper_pfaco``)."""
    return f"{name}@model={model}"


_A, _P = DETERMINISTIC_MODEL, STOCHASTIC_MODEL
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
    with_model("stapnet", _P): "STAPNet",
    with_model("imipath_pfaco_light", _P): "ImiPathlight_PFACO",
    with_model("imipath_pfaco", _P): "ImiPath_PFACO",
    "astar_global": "A*_Global",
    "astar_local": "A*_Local",
    with_model("stapnet", _A): "STAPNet",
    with_model("imipath_astar_global", _A): "ImiPath_A*_Global",
    with_model("imipath_astar_local", _A): "ImiPath_A*_Local",
    "wastar_cf": "WA*+CF",
    "fs_ppm": "FS+PPM",
}
"""Our planner spec -> the paper's method name (tables 1-3)."""

ABLATION_METHODS: dict[str, dict[str, str]] = {
    "tab:hybrid_type2": {
        with_model("stapnet", _A): "STAPNet",
        with_model("imipath_astar_global_f1", _A): "ImiPath_(f1)",
        with_model("imipath_astar_global_f2", _A): "ImiPath_(f2)",
        with_model("imipath_astar_global", _A): "ImiPath_(f3)",
    },
    "tab:hybrid_type1": {
        with_model("stapnet", _P): "STAPNet",
        with_model("imipath_pfaco_v1", _P): "ImiPath_PFACO_HybridV1",
        with_model("imipath_pfaco", _P): "ImiPath_PFACO_HybridV2",
    },
    "tab:dynamic": {"dynamic_imipath_astar_local": "ImiPath"},
}
"""Per table with its own row names: our planner spec -> the paper's row name (tables 5 and 6,
and Table 4, where only ImiPath has published numbers)."""

NOT_REPRODUCED: dict[str, str] = {}
"""Paper rows without a counterpart here, with the reason."""

BEYOND_PAPER: frozenset[str] = frozenset(
    {
        with_model("imipath_astar_local@escape=prior", _A),
        with_model("imipath_pfaco@prior_radius=0", _P),
        with_model("imipath_pfaco_v1@prior_radius=0", _P),
    }
)
"""Rows of our tables that the paper does not have: STAPNet steering the agent when the goal cue
is stale (``escape=prior``) and phi at the agent's cell only (``prior_radius=0``)."""

ACO_ALL = (
    "as_light", "as", "eas_light", "eas", "mmas_light", "mmas", "mmas2020_light", "mmas2020",
    "ihmaco_light", "ihmaco", "pfaco_light", "pfaco", with_model("stapnet", _P),
    with_model("imipath_pfaco_light", _P), with_model("imipath_pfaco", _P),
)  # fmt: skip
ACO_SUBSET = (
    "as_light", "as", "eas_light", "eas", "pfaco_light", "pfaco", with_model("stapnet", _P),
    with_model("imipath_pfaco_light", _P), with_model("imipath_pfaco", _P),
)  # fmt: skip
ASTAR_LOCAL_ROWS = (
    "astar_local",
    with_model("imipath_astar_local", _A),
    with_model("imipath_astar_local@escape=prior", _A),
)
"""Table 3 beyond the FoV scale: the baseline, ImiPath under the same recovery, and the labelled
row where STAPNet steers the agent when the goal cue is stale."""


@dataclass(frozen=True, kw_only=True)
class Block:
    """One scale of a table: a suite, its planner specs in row order, and the reference."""

    suite: str
    planners: tuple[str, ...]
    reference: str | None
    explored: bool = False
    """Whether the table shows explored nodes (deterministic planners)."""
    fair: tuple[tuple[str, str], ...] = ()
    """(baseline, ImiPath variant) pairs compared like for like in ``fair.csv`` on this suite:
    both share the view, the memory, the replan cadence and the recovery rule."""


@dataclass(frozen=True, kw_only=True)
class TableSpec:
    """A table: a key (the paper's label where it has one), a caption and its blocks."""

    key: str
    caption: str
    blocks: tuple[Block, ...]
    ratios: tuple[tuple[str, str], ...] = ()
    """(ImiPath planner, baseline) pairs whose ratios the side-by-side table reports."""
    benchmark: str = "paper"
    """The suites it runs on (a key of :data:`BENCHMARKS`, ``"classical"`` or ``"dynamic"``)."""

    @property
    def slug(self) -> str:
        """File-name stem of its outputs: ``tab_astar``, ``tab_astar__generated``."""
        stem = self.key.replace(":", "_")
        own = ("paper", "classical", "dynamic")
        return stem if self.benchmark in own else f"{stem}__{self.benchmark}"


def _blocks(
    suites: Iterable[str],
    planners: tuple[str, ...],
    ref: str | None,
    explored: bool,
    fair: tuple[tuple[str, str], ...] = (),
) -> tuple[Block, ...]:
    return tuple(
        Block(suite=s, planners=planners, reference=ref, explored=explored, fair=fair)
        for s in suites
    )


def paper_tables(benchmark: str = "paper") -> tuple[TableSpec, ...]:
    """The paper's Tables 1, 2, 3, 5 and 6 on a benchmark's suites (see :data:`BENCHMARKS`).

    Table 4 (dynamic scenes) comes with the STOP action.
    """
    s = BENCHMARKS[benchmark]
    suffix = "" if benchmark == "paper" else f" [{benchmark} suites]"
    imi_pfaco, imi_pfaco_light = (
        with_model("imipath_pfaco", _P),
        with_model("imipath_pfaco_light", _P),
    )
    imi_local, imi_global = (
        with_model("imipath_astar_local", _A),
        with_model("imipath_astar_global", _A),
    )
    aco_ratios = ((imi_pfaco, "pfaco"), (imi_pfaco_light, "pfaco_light"))
    aco_fair = (("pfaco", imi_pfaco), ("pfaco_light", imi_pfaco_light))
    local_fair = (
        ("astar_local", imi_local),
        ("astar_local@escape=none", with_model("imipath_astar_local@escape=none", _A)),
    )
    large = [s[k] for k in ("medium_large", "large", "x64") if k in s]
    local = [s[k] for k in ("small", "medium", "medium_large", "large", "x64") if k in s]
    fusion_a = tuple(ABLATION_METHODS["tab:hybrid_type2"])
    agent_cell = (
        with_model("imipath_pfaco_v1@prior_radius=0", _P),
        with_model("imipath_pfaco@prior_radius=0", _P),
    )
    fusion_p = (*ABLATION_METHODS["tab:hybrid_type1"], *agent_cell)

    def fusion_table(
        key: str,
        n: int,
        kind: str,
        planners: tuple[str, ...],
        reference: str,
        ratios: tuple[tuple[str, str], ...] = (),
    ) -> TableSpec:
        """Table ``n``: the prior-fusion strategies of the ``kind`` ImiPath (FoV scale)."""
        return TableSpec(
            key=key,
            caption=f"Table {n}: prior-fusion strategies of the {kind} ImiPath (FoV scale)"
            + suffix,
            blocks=(Block(suite=s["fov"], planners=planners, reference=reference),),
            ratios=ratios,
            benchmark=benchmark,
        )

    return (
        TableSpec(
            key="tab:aco_small_medium",
            caption="Table 1: stochastic planners, FoV, Small and Medium scales" + suffix,
            blocks=(
                Block(suite=s["fov"], planners=ACO_ALL, reference=imi_pfaco, fair=aco_fair),
                *_blocks((s["small"], s["medium"]), ACO_SUBSET, imi_pfaco, False, aco_fair),
            ),
            ratios=aco_ratios,
            benchmark=benchmark,
        ),
        TableSpec(
            key="tab:aco_large",
            caption="Table 2: stochastic planners, Medium-Large and Large scales" + suffix,
            blocks=_blocks(large, ACO_SUBSET, imi_pfaco, False, aco_fair),
            ratios=aco_ratios,
            benchmark=benchmark,
        ),
        TableSpec(
            key="tab:astar",
            caption="Table 3: deterministic planners across scales (FoV scale: A*_Global, WA*+CF, "
            "FS+PPM and ImiPath_A*_Global are global planners that see the whole map)" + suffix,
            blocks=(
                Block(
                    suite=s["fov"],
                    planners=(
                        "astar_global",
                        "wastar_cf",
                        "fs_ppm",
                        with_model("stapnet", _A),
                        imi_global,
                    ),  # fmt: skip
                    reference=imi_global,
                    explored=True,
                    fair=(("astar_global", imi_global),),
                ),
                *_blocks(local, ASTAR_LOCAL_ROWS, imi_local, True, local_fair),
            ),
            ratios=((imi_local, "astar_local"), (imi_global, "astar_global")),
            benchmark=benchmark,
        ),
        fusion_table("tab:hybrid_type2", 5, "deterministic", fusion_a, imi_global),
        fusion_table(
            "tab:hybrid_type1",
            6,
            "stochastic",
            fusion_p,
            imi_pfaco,
            ratios=(
                (imi_pfaco, with_model("imipath_pfaco_v1", _P)),
                (
                    with_model("imipath_pfaco@prior_radius=0", _P),
                    with_model("imipath_pfaco_v1@prior_radius=0", _P),
                ),
            ),  # fmt: skip
        ),
    )


PAPER_TABLES: tuple[TableSpec, ...] = paper_tables("paper")
"""The paper's tables under its protocol: on the suites cut from the public datasets' test maps."""

GENERATED_TABLES: tuple[TableSpec, ...] = paper_tables("generated")
"""The same tables on our generated suites (a second benchmark)."""

CLASSICAL_TABLE = TableSpec(
    key="classical",
    caption="Classical planners under the 11x11 view (A*_Global sees the whole map)",
    blocks=_blocks(
        (
            "fov",
            "small",
            "medium",
            "medium_large",
            "large",
            "x64",
            "x128",
            "movingai32",
            "movingai64",
            "movingai256",
        ),
        ("astar_global", "astar_local", "dstar_lite", "astar_replan"),
        None,
        True,
    ),  # fmt: skip
    benchmark="classical",
)
"""Our table of the classical planners on every generated suite and the MovingAI suites."""


DYNAMIC_ORACLE = "dynamic_oracle"
DYNAMIC_PLANNERS: tuple[str, ...] = (
    "dynamic_imipath_astar_local",
    "dynamic_imipath_astar_local@model=uniform",
    "dynamic_astar_local",
    "dynamic_dstar_lite",
    "dynamic_stapnet",
    DYNAMIC_ORACLE,
)
"""The planners of Table 4, ImiPath first, the oracle (full knowledge) last. The second row is
ImiPath's search, escape rule and prediction with a uniform prior (the prior term is then 0):
the like-for-like baseline of the prior, beyond the paper."""

DYNAMIC_TABLE = TableSpec(
    key="tab:dynamic",
    caption="Table 4: dynamic scenes, the paper's three scenarios (one episode each) and the "
    "dynamic suite; marks against the oracle (full knowledge)",
    blocks=_blocks(tuple(SCENARIO_LABELS), DYNAMIC_PLANNERS, DYNAMIC_ORACLE, True),
    benchmark="dynamic",
)
"""Table 4 on the scene suites, run by the same runner as every other table."""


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
    ``imipath/evaluation/paper_results.csv``; its marks ``-``, ``+``, ``approx``, ``x`` are
    read into ours, :func:`~imipath.evaluation.stats.paper_mark`).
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
            apl_p=paper_mark(r["apl_p"]).value,
        )
        rows[(row.table, row.scale, row.method)] = row
    return rows


def suite_planners(tables: tuple[TableSpec, ...]) -> dict[str, tuple[str, ...]]:
    """Per suite, the union of the planners all ``tables`` need there (their rows and their fair
    pairs), in first-seen order."""
    needed: dict[str, dict[str, None]] = {}
    for table in tables:
        for block in table.blocks:
            needed.setdefault(block.suite, {}).update(dict.fromkeys(block.planners))
            needed[block.suite].update(dict.fromkeys(p for pair in block.fair for p in pair))
    return {suite: tuple(names) for suite, names in needed.items()}
