"""Per-scale plots of a reproduction (matplotlib, the ``viz`` extra)."""

from __future__ import annotations

from pathlib import Path

from imipath.evaluation.experiments import (
    SCALES,
)
from imipath.evaluation.metrics import PlannerMetrics
from imipath.evaluation.tables import Reproduction
from imipath.extras import needs
from imipath.files import atomic_write

PLOT_METHODS = (
    "astar_local",
    "imipath_astar_local",
    "dstar_lite",
    "pfaco",
    "imipath_pfaco",
    "stapnet",
)
"""Methods drawn in the per-scale plots (when they ran)."""


def plot_scales(rep: Reproduction, out_dir: Path) -> list[Path]:
    """PNG line plots of APL, time, explored nodes and SR per scale for :data:`PLOT_METHODS`."""
    with needs("viz"):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

    per: dict[str, dict[str, PlannerMetrics]] = {}
    for summaries in rep.tables.values():
        for s in summaries:
            for m in s.rows:
                if m.planner in PLOT_METHODS:
                    per.setdefault(m.planner, {})[s.suite] = m
    order = [s for s in SCALES if any(s in v for v in per.values())]
    paths = []
    for attr, label, log in (
        ("apl_mean", "APL (cells)", False),
        ("time_s", "time per instance (s)", True),
        ("explored_mean", "explored nodes", True),
        ("sr_pct", "success rate (%)", False),
    ):
        fig, ax = plt.subplots(figsize=(6.5, 4.0))
        for planner, by_suite in per.items():
            xs = [i for i, s in enumerate(order) if s in by_suite]
            ys = [getattr(by_suite[order[i]], attr) for i in xs]
            ax.plot(xs, ys, "o-", label=planner)
        ax.set_xticks(range(len(order)), [SCALES[s] for s in order], rotation=20)
        ax.set_ylabel(label)
        if log:
            ax.set_yscale("log")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        path = out_dir / f"{attr.split('_')[0]}_per_scale.png"
        with atomic_write(path, "wb") as fh:
            fig.savefig(fh, format="png", dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths
