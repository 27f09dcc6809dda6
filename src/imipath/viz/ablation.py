"""The ablation figure: win ratio vs training epoch, one line per setting with its 95% band.

Input: the rows of a study's ``summary.csv`` (:func:`imipath.evaluation.ablation.summarize_points`):
``setting``, ``epoch``, ``seeds``, ``wr_mean``, ``ci_low``, ``ci_high``. Settings keep the order
of their first row; an epoch with fewer than two seeds has no band.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from imipath.viz.plot import pyplot, save_figure

FORMATS: tuple[str, ...] = ("png", "pdf")
"""Files written per figure."""


def _series(rows: Sequence[Mapping[str, Any]]) -> dict[str, list[tuple[int, float, float, float]]]:
    """Setting -> ``(epoch, mean, low, high)`` sorted by epoch."""
    out: dict[str, list[tuple[int, float, float, float]]] = {}
    for r in rows:
        out.setdefault(str(r["setting"]), []).append(
            (int(r["epoch"]), float(r["wr_mean"]), float(r["ci_low"]), float(r["ci_high"]))
        )
    return {k: sorted(v) for k, v in out.items()}


def plot_win_ratio(
    rows: Sequence[Mapping[str, Any]],
    *,
    title: str,
    epochs: int | None = None,
    out: str | os.PathLike[str] | None = None,
) -> list[Path]:
    """Draw the curves of ``rows`` (x axis: epochs 1..``epochs`` when given); with ``out`` (a
    path without suffix) write ``out.png`` and ``out.pdf`` and return their paths.

    Raises:
        MissingExtraError: matplotlib is not installed (``imipath[viz]``).
    """
    plt = pyplot(writing=out is not None)
    fig, ax = plt.subplots(figsize=(7.6, 4.0))
    colours = plt.get_cmap("tab10")
    for k, (setting, pts) in enumerate(_series(rows).items()):
        xs = [p[0] for p in pts]
        colour = colours(k % 10)
        ax.plot(xs, [p[1] for p in pts], marker="o", ms=3, lw=1.6, color=colour, label=setting)
        band = [(e, lo, hi) for e, _, lo, hi in pts if not (math.isnan(lo) or math.isnan(hi))]
        if band:
            ax.fill_between(
                [b[0] for b in band],
                [max(0.0, b[1]) for b in band],
                [min(1.0, b[2]) for b in band],
                color=colour,
                alpha=0.18,
                lw=0,
            )
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    if epochs is not None:
        ax.set_xlim(0.8, epochs + 0.2)
    ax.set_xlabel("epoch")
    ax.set_ylabel("win ratio vs A*_Local")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(
        fontsize=8,
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        title="band: 95% CI\nof the mean over seeds",
        title_fontsize=7,
    )
    fig.tight_layout()
    if out is None:
        return []
    stem = Path(out)
    paths = [stem.with_name(f"{stem.name}.{fmt}") for fmt in FORMATS]
    for path in paths:
        save_figure(fig, path)
    return paths


__all__ = ["FORMATS", "plot_win_ratio"]
