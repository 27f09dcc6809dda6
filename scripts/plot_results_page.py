"""Redraw a published results page's plots from its key-ratio table, without a rerun.

Usage::

    python scripts/plot_results_page.py docs/results.md    # writes docs/results_plots/*_ratio.png

``imipath reproduce --publish`` draws the same plots from the run's rows, with 95% bands; the
page keeps only the ratios (no instance rows), so the redrawn plots have none.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from imipath.evaluation.plots import RECORD_FIELD, RatioPoint, plot_ratios
from imipath.registry import parse_spec

HEADING = "### Key ratios (ImiPath / its baseline), ours next to the paper's"
"""The heading of the table the plots are read from (``imipath.evaluation.tables``)."""


def read_points(page: Path) -> list[RatioPoint]:
    """The page's key ratios as plot points, ours being the paired APL ratio."""
    lines = page.read_text().split(HEADING, 1)[1].splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("| Table |"))
    head = [c.strip() for c in lines[start].strip("|").split("|")]
    points = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        row = dict(zip(head, (c.strip() for c in line.strip("|").split("|")), strict=True))
        imi, base = (parse_spec(s.strip())[0] for s in row["Pair"].split(" / "))
        if base.startswith("imipath_"):
            continue
        ours = {
            "apl": row["APL paired ours"].split(" ")[0],
            "explored": row["Explored ours"],
            "time": row["Time ours"],
        }
        paper = {
            "apl": row["APL paper"],
            "explored": row["Explored paper"],
            "time": row["Time paper"],
        }
        for measure in RECORD_FIELD:
            points.append(
                RatioPoint(
                    pair=f"{imi} / {base}", scale=row["Scale"], measure=measure,
                    ours=_number(ours[measure]), low=float("nan"), high=float("nan"),
                    paper=_number(paper[measure]),
                )
            )  # fmt: skip
    return points


def _number(text: str) -> float:
    return float("nan") if text == "n/a" else float(text)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("page", type=Path, help="a page written by imipath reproduce --publish")
    args = parser.parse_args(argv)
    out = args.page.parent / f"{args.page.stem}_plots"
    for path in plot_ratios(read_points(args.page), out):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
