"""The reproduction's plots (matplotlib, the ``viz`` extra): one per measure, ImiPath / its
baseline per map scale, ours with its 95% band beside the paper's ratio.

A ratio below 1 means ImiPath's paths are shorter (or its search explores fewer nodes, or takes
less time) than its baseline's. Ours is paired over the instances both solved, its band the
percentile bootstrap over those instances (:func:`~imipath.evaluation.stats.ratio_band`); the
paper's is the ratio of its published means.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from imipath.evaluation.experiments import SCALE_LABELS, SCALES, TableSpec
from imipath.evaluation.stats import ratio_band
from imipath.evaluation.tables import Reproduction, ratio_rows
from imipath.extras import needs
from imipath.files import atomic_write
from imipath.registry import parse_spec

MEASURES: dict[str, str] = {
    "apl": "path length",
    "explored": "explored nodes",
    "time": "time per query",
}
"""The measures plotted, each in one figure ``MEASURE_ratio.png``: key -> its name."""

RECORD_FIELD = {"apl": "length", "explored": "explored", "time": "time_s"}
"""The instance record's field behind each measure."""

BAND_SEED = 0xBA2D
"""Seed of the bootstrap bands (the plots of one folder are the same on every call)."""


@dataclass(frozen=True, kw_only=True)
class RatioPoint:
    """One pair's ratio of one measure at one scale.

    Attributes:
        pair: ``"imipath_astar_local / astar_local"`` (planner names, options left out).
        scale: the map scale's label (``"Large"``).
        measure: a key of :data:`MEASURES`.
        ours: our ratio; ``low`` and ``high`` its 95% band (NaN where no instance rows are at
            hand, as on a page redrawn from its table).
        paper: the paper's ratio (NaN where it publishes none).
    """

    pair: str
    scale: str
    measure: str
    ours: float
    low: float
    high: float
    paper: float


def _number(text: str) -> float:
    return math.nan if text == "n/a" else float(text)


def ratio_points(rep: Reproduction, tables: Sequence[TableSpec]) -> list[RatioPoint]:
    """Every (ImiPath, baseline) pair of the tables' key ratios whose baseline is prior-free, at
    every scale that ran, for every measure."""
    rng = np.random.default_rng(BAND_SEED)
    paper = {(q["table"], q["scale"], q["pair"]): q for q in ratio_rows(rep, tables)}
    points = []
    for table in tables:
        for summary in rep.tables.get(table.slug, []):
            scale = SCALES.get(summary.suite, summary.suite)
            records = rep.records.get(summary.suite, [])
            for imi, base in table.ratios:
                row = paper.get((table.slug, scale, f"{imi} / {base}"))
                if row is None or parse_spec(base)[0].startswith("imipath_"):
                    continue
                solved = {(r.planner, r.instance): r for r in records if r.solved}
                both = sorted(i for (p, i) in solved if p == imi and (base, i) in solved)
                pair = f"{parse_spec(imi)[0]} / {parse_spec(base)[0]}"
                for measure, field in RECORD_FIELD.items():
                    num = np.array([getattr(solved[(imi, i)], field) for i in both], float)
                    den = np.array([getattr(solved[(base, i)], field) for i in both], float)
                    ours = float(num.sum() / den.sum()) if both and den.sum() else math.nan
                    low, high = ratio_band(num, den, rng)
                    points.append(
                        RatioPoint(
                            pair=pair, scale=scale, measure=measure, ours=ours, low=low,
                            high=high, paper=_number(row[f"{measure}_paper"]),
                        )
                    )  # fmt: skip
    return points


def plot_ratios(points: Sequence[RatioPoint], out_dir: Path) -> list[Path]:
    """``MEASURE_ratio.png`` for every measure with a point: one colour per pair, ours solid
    with its band, the paper's dashed, the scales in the paper's order, a line at 1."""
    with needs("viz"):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    scales = [s for s in dict.fromkeys(SCALE_LABELS.values()) if any(p.scale == s for p in points)]
    pairs = list(dict.fromkeys(p.pair for p in points))
    colours = {pair: plt.get_cmap("tab10")(i % 10) for i, pair in enumerate(pairs)}
    paths = []
    for measure, name in MEASURES.items():
        mine = [p for p in points if p.measure == measure and p.scale in scales]
        if not mine:
            continue
        fig, ax = plt.subplots(figsize=(8.0, 4.6))
        ax.axhline(1.0, color="0.4", lw=1.0)
        for pair in pairs:
            series = sorted(
                (p for p in mine if p.pair == pair), key=lambda p: scales.index(p.scale)
            )
            if not series:
                continue
            xs = [scales.index(p.scale) for p in series]
            colour = colours[pair]
            ax.plot(xs, [p.ours for p in series], "-o", color=colour, lw=2.2, label=f"{pair}: ours")
            ax.fill_between(
                xs, [p.low for p in series], [p.high for p in series], color=colour, alpha=0.2,
                lw=0,
            )  # fmt: skip
            ax.plot(
                xs, [p.paper for p in series], "--s", color=colour, mfc="white", lw=1.4,
                label=f"{pair}: the paper",
            )  # fmt: skip
        ax.set_xticks(range(len(scales)), scales)
        ax.set_xlabel("map scale")
        ax.set_ylabel(f"{name}, ImiPath / baseline")
        if measure != "apl":
            ax.set_yscale("log")
            ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
            ax.yaxis.set_minor_formatter(NullFormatter())
        banded = any(not math.isnan(p.low) for p in mine)
        band = "shaded: 95% bootstrap band" if banded else "no band: redrawn from the page's table"
        title = f"{name.capitalize()}: ImiPath / its baseline (below 1: ImiPath lower; {band})"
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        fig.tight_layout()
        path = out_dir / f"{measure}_ratio.png"
        with atomic_write(path, "wb") as fh:
            fig.savefig(fh, format="png", dpi=110, bbox_inches="tight")
        plt.close(fig)
        paths.append(path)
    return paths


__all__ = ["MEASURES", "RatioPoint", "plot_ratios", "ratio_points"]
