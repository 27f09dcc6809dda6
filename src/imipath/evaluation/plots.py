"""Per-scale plots of a reproduction (matplotlib, the ``viz`` extra)."""

from __future__ import annotations

from pathlib import Path

from imipath.evaluation.experiments import BENCHMARKS, SCALE_LABELS, SCALES
from imipath.evaluation.metrics import PlannerMetrics
from imipath.evaluation.tables import Reproduction
from imipath.extras import needs
from imipath.files import atomic_write
from imipath.registry import parse_spec

BENCHMARK_STYLE = {"paper": "-", "generated": "--"}
"""Line style of each benchmark's rows: the paper suites solid, the generated suites dashed."""


def _benchmark(suite: str) -> str:
    return next((b for b, scales in BENCHMARKS.items() if suite in scales.values()), "generated")


def plot_scales(rep: Reproduction, out_dir: Path) -> list[Path]:
    """PNG line plots of APL, time, explored nodes and SR per scale, one line per row and
    benchmark; one x tick per scale; the ImiPath rows drawn bold."""
    with needs("viz"):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

    per: dict[tuple[str, str], dict[str, PlannerMetrics]] = {}
    for summaries in rep.tables.values():
        for s in summaries:
            if SCALES.get(s.suite) not in SCALE_LABELS.values():
                continue
            for m in s.rows:
                per.setdefault((m.planner, _benchmark(s.suite)), {})[SCALES[s.suite]] = m
    if not per:  # no table at the map scales (Table 4 alone)
        return []
    labels = list(dict.fromkeys(SCALE_LABELS.values()))
    order = [x for x in labels if any(x in v for v in per.values())]
    paths = []
    for attr, label, log in (
        ("apl_mean", "APL (cells)", False),
        ("time_s", "time per instance (s)", True),
        ("explored_mean", "explored nodes", True),
        ("sr_pct", "success rate (%)", False),
    ):
        fig, ax = plt.subplots(figsize=(9.0, 4.8))
        ax.set_prop_cycle(color=[plt.get_cmap("tab20")(i) for i in range(20)])
        for (planner, bench), by_scale in sorted(per.items()):
            xs = [i for i, x in enumerate(order) if x in by_scale]
            ys = [getattr(by_scale[order[i]], attr) for i in xs]
            imipath = parse_spec(planner)[0].startswith("imipath_")
            ax.plot(
                xs,
                ys,
                BENCHMARK_STYLE.get(bench, ":"),
                marker="o",
                lw=2.6 if imipath else 1.0,
                alpha=1.0 if imipath else 0.6,
                label=f"{planner} ({bench})",
            )
        ax.set_xticks(range(len(order)), order, rotation=20)
        ax.set_ylabel(label)
        if log:
            ax.set_yscale("log")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, loc="center left", bbox_to_anchor=(1.01, 0.5))
        fig.tight_layout()
        path = out_dir / f"{attr.split('_')[0]}_per_scale.png"
        with atomic_write(path, "wb") as fh:
            fig.savefig(fh, format="png", dpi=110, bbox_inches="tight")
        plt.close(fig)
        paths.append(path)
    return paths
