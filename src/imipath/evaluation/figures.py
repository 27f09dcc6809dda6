"""The named figures of the pages (:mod:`imipath.evaluation.pages`), each read from the
committed results file that holds it.

The results files:

- ``docs/results.md``: the tables ``imipath reproduce --publish docs/results.md`` writes (the
  like-for-like comparison of each ImiPath variant with its baseline);
- ``src/imipath/evaluation/paper_results.csv``: the paper's published numbers;
- ``docs/ablations_plots/STUDY_summary.csv``: what ``imipath ablate --publish`` copies there;
- ``docs/images/demo_output.txt``: what ``imipath demo`` prints;
- ``docs/closed_loop_plots/gym_stapnet.txt``: what ``python examples/gym_stapnet.py`` prints,
  ``channels_navigate.txt`` what the page's ``imipath navigate`` command prints;
- ``docs/imipath_astar_plots/recovery_validation.txt``: what the page's
  ``benchmarks/recovery_validation.py`` command prints;
- ``docs/imipath_astar_plots/plus_SUITE_pairs.txt``: what ``benchmarks/plus_pairs.py`` prints
  for an ``imipath bench`` folder of the ImiPath+ planners, and ``plus_SUITE_summary.csv``: that
  folder's ``summary.csv`` (the commands are in docs/imipath_astar.md);
- ``docs/occupancy_plots/*``: what the commands of docs/occupancy.md print (the tables of
  ``scripts/lofo_occupancy.py``'s output in ``lofo_occupancy.md``, of its other training seeds in
  ``lofo_occupancy_seedN.md``, the table over the seeds in ``lofo_occupancy_seeds.md``);
- ``docs/scale_plots/*`` and ``docs/benchmarks_plots/*``: what the benchmark commands of
  docs/scale.md and docs/benchmarks.md print.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable

from imipath.errors import ImipathError
from imipath.evaluation.ablation_report import epoch_table
from imipath.evaluation.pages import Figure, Results

__all__ = ["FIGURES"]

FIGURES: dict[str, Figure] = {}
"""Figure name (the marker's NAME) -> the function that writes its text."""

RESULTS_PAGE = "docs/results.md"
LIKE_FOR_LIKE = "### Like for like"
PAPER_RESULTS = "src/imipath/evaluation/paper_results.csv"
GYM_STAPNET = "docs/closed_loop_plots/gym_stapnet.txt"
PLUS_SUITES = ("large", "paper_large", "mp_test")


def figure(name: str) -> Callable[[Figure], Figure]:
    """Register a figure under ``name``."""

    def register(fn: Figure) -> Figure:
        FIGURES[name] = fn
        return fn

    return register


def span(values: Iterable[float], digits: int) -> str:
    """``LOW-HIGH`` at ``digits`` decimals (one value when they agree)."""
    vals = sorted(values)
    if not vals:
        raise ImipathError("no rows to span")
    lo, hi = f"{vals[0]:.{digits}f}", f"{vals[-1]:.{digits}f}"
    return lo if lo == hi else f"{lo}-{hi}"


def _pairs(results: Results, baseline: str) -> list[dict[str, str]]:
    """The like-for-like rows of ``baseline`` (its shared recovery rule, every scale)."""
    rows = [r for r in results.rows(RESULTS_PAGE, LIKE_FOR_LIKE) if r["baseline"] == baseline]
    if not rows:
        raise ImipathError(f"{RESULTS_PAGE}: no like-for-like row of {baseline}")
    return rows


@figure("like_for_like")
def _like_for_like(
    results: Results, baseline: str, column: str, digits: str, of: str = "span"
) -> str:
    """A like-for-like ratio of ``baseline`` (``apl_ratio``, ``explored_ratio``,
    ``time_ratio``, ``wilcoxon_p``, ``sr_imipath``...): its span over the scales, their ``min``
    or ``max``, or its value on one suite (``of``: the suite's name)."""
    rows = _pairs(results, baseline)
    if of == "span":
        return span((float(r[column]) for r in rows), int(digits))
    if of in ("min", "max"):
        values = [float(r[column]) for r in rows]
        return f"{min(values) if of == 'min' else max(values):.{int(digits)}f}"
    row = next((r for r in rows if r["suite"] == of), None)
    if row is None:
        raise ImipathError(f"{of!r} is not span, min, max or a suite of {baseline}'s rows")
    return f"{float(row[column]):.{int(digits)}f}"


SIDE_BY_SIDE = "### Our numbers next to the paper's"
SIDE_COLUMNS = {
    "apl": "APL ours",
    "apl_paper": "APL paper",
    "sr": "SR ours",
    "sr_paper": "SR paper",
}
"""A short name of each column of the side-by-side table that figures read."""
COLONIES = ("as", "eas", "mmas", "mmas2020", "ihmaco", "pfaco")
"""The classical colonies (each also ``_light``), in the paper's names upper-cased."""


def _side_by_side(results: Results, table: str, scale: str) -> dict[str, dict[str, str]]:
    """Method -> its row of the side-by-side table at ``table`` and ``scale`` (``_`` for a
    space: ``FoV_Scale``)."""
    scale = scale.replace("_", " ")
    rows = results.rows(RESULTS_PAGE, SIDE_BY_SIDE)
    found = {r["Method"]: r for r in rows if r["Table"] == table and r["Scale"] == scale}
    if not found:
        raise ImipathError(f"{RESULTS_PAGE}: no side-by-side rows of {table} at {scale}")
    return found


def _mean(cell: str) -> float:
    """The mean of a ``MEAN ± SD`` cell."""
    return float(cell.split(" ± ")[0])


@figure("side_by_side")
def _side_by_side_cell(
    results: Results, table: str, scale: str, method: str, column: str, digits: str
) -> str:
    """A mean (``apl``, ``apl_paper``) or a rate (``sr``, ``sr_paper``) of the side-by-side
    table."""
    row = _side_by_side(results, table, scale).get(method)
    if row is None:
        raise ImipathError(f"{RESULTS_PAGE}: no side-by-side row of {method}")
    return f"{_mean(row[SIDE_COLUMNS[column]]):.{int(digits)}f}"


@figure("colony_order")
def _colony_order(results: Results, table: str, scale: str, column: str) -> str:
    """The classical colonies of a table and scale by mean APL (``apl`` or ``apl_paper``),
    shortest first: ``PFACO 26.09, PFACO_light 26.12, ...``."""
    rows = _side_by_side(results, table, scale)
    names = [m for m in rows if m.removesuffix("_light") in COLONIES]
    means = sorted((_mean(rows[m][SIDE_COLUMNS[column]]), m) for m in names)
    shown = (
        m.removesuffix("_light").upper() + m[len(m.removesuffix("_light")) :] for _, m in means
    )
    return ", ".join(f"{name} {apl:.2f}" for name, (apl, _) in zip(shown, means, strict=True))


@figure("paper_local")
def _paper_local(results: Results, column: str, digits: str) -> str:
    """The span over the scales of the paper's ImiPath_A*_Local / A*_Local (Table 3) in a column
    of ``paper_results.csv`` (``apl_mean``, ``explored_mean``, ``time_s``)."""
    rows = [r for r in results.rows(PAPER_RESULTS) if r["table"] == "tab:astar"]
    mine = {r["scale"]: float(r[column]) for r in rows if r["method"] == "ImiPath_A*_Local"}
    base = {r["scale"]: float(r[column]) for r in rows if r["method"] == "A*_Local"}
    return span((mine[s] / base[s] for s in mine.keys() & base.keys()), int(digits))


@figure("ablation.epochs")
def _ablation_epochs(results: Results, summary: str) -> str:
    """The per-epoch WR table of an ablation study from its published ``summary.csv``."""
    return "\n".join(epoch_table(results.rows(summary)))


@figure("output")
def _output(results: Results, path: str) -> str:
    """The first line a command printed (its committed output ``path``), as code."""
    lines = results.lines(path)
    if not lines:
        raise ImipathError(f"{path}: empty")
    return f"`{lines[0]}`"


DEMO = "docs/images/demo_output.txt"
DEMO_QUANTITIES = {"length": "path length", "explored": "explored nodes"}


@figure("demo")
def _demo(results: Results, planner: str, quantity: str) -> str:
    """What ``imipath demo`` says a learned planner changed against A*_Local (``length`` or
    ``explored``): ``1.8% shorter``."""
    change = re.compile(
        rf"change of {re.escape(planner)} against astar_local here: .*?"
        rf"{DEMO_QUANTITIES[quantity]} [^(]*\([^,]+, ([^)]+)\)"
    )
    for line in results.lines(DEMO):
        found = change.match(line)
        if found:
            return found[1]
    raise ImipathError(f"{DEMO}: no change line of {planner}")


_EPISODE = re.compile(r"seed (\d+): (goal reached|truncated) in (\d+) steps")


def _episodes(results: Results) -> list[tuple[int, bool, int]]:
    """(seed, goal reached, steps) per line of the example's output."""
    out = []
    for line in results.lines(GYM_STAPNET):
        m = _EPISODE.match(line)
        if m:
            out.append((int(m[1]), m[2] == "goal reached", int(m[3])))
    if not out:
        raise ImipathError(f"{GYM_STAPNET}: no episode lines")
    return out


@figure("gym_stapnet.reached")
def _gym_reached(results: Results) -> str:
    """How many of the example's episodes reach the goal (``all N`` or ``K of N``)."""
    eps = _episodes(results)
    reached = sum(ok for _, ok, _ in eps)
    return f"all {reached}" if reached == len(eps) else f"{reached} of {len(eps)}"


@figure("gym_stapnet.steps")
def _gym_steps(results: Results) -> str:
    """The steps of the episodes that reach the goal: the range, the longest and the next."""
    eps = sorted((e for e in _episodes(results) if e[1]), key=lambda e: -e[2])
    text = f"{eps[-1][2]} to {eps[0][2]} steps; seed {eps[0][0]} is the longest"
    return text + (f", seed {eps[1][0]} the next at {eps[1][2]}" if len(eps) > 1 else "")


RECOVERY = "docs/imipath_astar_plots/recovery_validation.txt"
RECOVERY_RULES = {
    "none": "`none` (paper)",
    "unvisited": "`unvisited`",
    "seen": "`seen`, leave on record (default)",
    "seen_never": "`seen`, never leave",
}
"""The rules ``benchmarks/recovery_validation.py`` compares, and their columns' headers."""
_SET = re.compile(r"^(.+) \(\d+ instances\)$")


@figure("recovery.table")
def _recovery_table(results: Results) -> str:
    """SR and APL / optimum of each recovery rule per validation set, the default in bold."""
    lines = [
        "| validation set | " + " | ".join(RECOVERY_RULES.values()) + " |",
        "|---|" + "---|" * len(RECOVERY_RULES),
    ]
    for line in results.lines(RECOVERY):
        found = _SET.match(line)
        if found is None:
            continue
        rows = {r["rule"]: r for r in results.rows(RECOVERY, line)}
        cells = []
        for rule in RECOVERY_RULES:
            cell = f"{rows[rule]['SR']}, {rows[rule]['APL / optimum']}"
            cells.append(f"**{cell}**" if rule == "seen" else cell)
        lines.append(f"| {found[1]} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


@figure("recovery")
def _recovery_span(results: Results, rule: str, column: str) -> str:
    """The span over the validation sets of a rule's column (``SR``: percent, or ``APL``)."""
    header = {"SR": "SR", "APL": "APL / optimum"}[column]
    headings = [ln for ln in results.lines(RECOVERY) if _SET.match(ln)]
    rows = [r for h in headings for r in results.rows(RECOVERY, h) if r["rule"] == rule]
    if not rows:
        raise ImipathError(f"{RECOVERY}: no rows of the rule {rule!r}")
    values = [float(r[header].rstrip("%")) for r in rows]
    return span(values, 0) + "%" if column == "SR" else span(values, 3)


PLUS_PLANNERS = (
    ("imipath_astar_local_plus", "astar_local"),
    ("imipath_astar_local_plus@prior=moves", "astar_local"),
    ("imipath_pfaco_plus", "pfaco"),
)
"""The ImiPath+ planners (the A* one with each of its priors) and their baselines; each has a
prior-free twin, ``@model=uniform``."""
PLUS_BASELINES = {**dict(PLUS_PLANNERS), "astar_global": "astar_local"}
"""The baseline of each planner of the pairs files (A*_Global: the optimum's reference row)."""
PLUS_NOT_TARGETS = {("imipath_pfaco_plus", "mp_test")}
"""(planner, suite) rows the ImiPath+ targets do not cover."""
PLUS_HEADER = (
    "| pair | suite | APL ratio, mean of ratios (target <= 0.96, `-`) | prior-free twin / "
    "baseline, mean of ratios | Wilcoxon p | ratio of APLs | prior-free twin / baseline, ratio "
    "of APLs | explored ratio "
    "(<= 0.6) | time ratio (<= 3) | ms / episode (baseline) | SR (100%) |\n"
    "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
)


def _plus_file(suite: str, kind: str) -> str:
    """The committed results file ``kind`` (``pairs.txt``, ``summary.csv``) of ``suite``."""
    return f"docs/imipath_astar_plots/plus_{suite}_{kind}"


def _plus_pair(results: Results, suite: str, other: str, baseline: str) -> dict[str, str]:
    """The ``benchmarks/plus_pairs.py`` row of ``other / baseline`` on ``suite``."""
    path = _plus_file(suite, "pairs.txt")
    for row in results.rows(path):
        if row["pair"] == f"{other} / {baseline}":
            return row
    raise ImipathError(f"{path}: no pair {other} / {baseline}")


def _plus_apl(results: Results, suite: str, planner: str) -> tuple[float, float]:
    """(mean APL, seconds per episode) of ``planner`` in the suite's ``summary.csv``."""
    path = _plus_file(suite, "summary.csv")
    for row in results.rows(path):
        if row["planner"] == planner:
            return float(row["apl_mean"]), float(row["time_s"])
    raise ImipathError(f"{path}: no planner {planner}")


def _met(value: str, target: float) -> str:
    """``value`` in bold where it meets its target (at most ``target``)."""
    return f"**{value}**" if float(value) <= target else value


@figure("plus.table")
def _plus_table(results: Results) -> str:
    """Each ImiPath+ planner against its baseline and its prior-free twin's ratios, per suite;
    a value that meets its target in bold."""
    lines = [PLUS_HEADER]
    for planner, baseline in PLUS_PLANNERS:
        for k, suite in enumerate(PLUS_SUITES):
            row = _plus_pair(results, suite, planner, baseline)
            twin = _plus_pair(results, suite, f"{planner}@model=uniform", baseline)
            (apl, t), (apl_base, t_base) = (
                _plus_apl(results, suite, p) for p in (planner, baseline)
            )
            sr = row["SR base / other"].split(" / ")[1]
            pair = f"`{planner}` / `{baseline}`" if k == 0 else ""
            note = " (not a target)" if (planner, suite) in PLUS_NOT_TARGETS else ""
            lines.append(
                f"| {pair} | {suite}{note} | "
                f"{_met(row['APL ratio (mean of ratios)'], 0.96)} | "
                f"{twin['APL ratio (mean of ratios)']} | {row['Wilcoxon p']} | "
                f"{_met(row['ratio of APLs'], 0.96)} ({apl:.2f} / {apl_base:.2f}) | "
                f"{twin['ratio of APLs']} | {_met(row['explored ratio'], 0.6)} | "
                f"{_met(row['time ratio'], 3)} | {1000 * t:.1f} ({1000 * t_base:.1f}) | {sr} |"
            )
    return "\n".join(lines)


PLUS_COLUMNS = {
    "mean_ratio": ("APL ratio (mean of ratios)", 3),
    "apl_ratio": ("ratio of APLs", 3),
    "explored": ("explored ratio", 2),
    "time": ("time ratio", 1),
}
"""A short name of each ``benchmarks/plus_pairs.py`` column: (its header, decimals)."""


@figure("plus_vs")
def _plus_versus(results: Results, other: str, baseline: str, column: str, *suites: str) -> str:
    """A column of the pair ``other / baseline`` (any pair of the pairs files): the span over
    ``suites`` (none: all three) of a :data:`PLUS_COLUMNS` column, or with ``p`` the Wilcoxon
    p of one suite, with ``counts`` its instances shorter / longer."""
    if column in ("p", "counts"):
        if len(suites) != 1:
            raise ImipathError(f"plus_vs ... {column} takes one suite")
        row = _plus_pair(results, suites[0], other, baseline)
        return row["Wilcoxon p"].split(" ")[0] if column == "p" else row["shorter / longer"]
    if column not in PLUS_COLUMNS:
        raise ImipathError(f"no column {column!r} (one of p, counts, {', '.join(PLUS_COLUMNS)})")
    header, digits = PLUS_COLUMNS[column]
    rows = (_plus_pair(results, s, other, baseline) for s in suites or PLUS_SUITES)
    return span((float(r[header]) for r in rows), digits)


@figure("plus_half")
def _plus_half(
    results: Results, other: str, baseline: str, column: str, suite: str, group: str
) -> str:
    """A column (:data:`PLUS_COLUMNS`, or ``p``, or ``counts``: shorter / longer) of the pair
    ``other / baseline`` on a part of a suite: ``first`` or ``last`` (its halves, from
    ``plus_SUITE_halves.txt``, ``benchmarks/plus_pairs.py --split halves``), ``family:NAME``
    (from ``plus_SUITE_families.txt``, ``--split family``) or ``outside:MODEL`` (the instances
    outside a model's training maps, from ``plus_SUITE_outside.txt``, ``--outside MODEL``)."""
    kind, _, name = group.partition(":")
    if kind == "family":
        path, start = _plus_file(suite, "families.txt"), f"family {name} "
    elif kind == "outside":
        path, start = _plus_file(suite, "outside.txt"), f"outside {name}'s "
    else:
        path, start = _plus_file(suite, "halves.txt"), f"{group} "
    heading = next((ln for ln in results.lines(path) if ln.startswith(start)), None)
    if heading is None:
        raise ImipathError(f"{path}: no part {group!r}")
    pair = f"{other} / {baseline}"
    row = next((r for r in results.rows(path, heading) if r["pair"] == pair), None)
    if row is None:
        raise ImipathError(f"{path}: no pair {pair} in the part {group!r}")
    if column == "p":
        return row["Wilcoxon p"].split(" ")[0]
    if column == "counts":
        return row["shorter / longer"]
    header, digits = PLUS_COLUMNS[column]
    return f"{float(row[header]):.{digits}f}"


@figure("printed")
def _printed(results: Results, path: str) -> str:
    """A command's whole committed output ``path``: as it is when it is Markdown (``.md``: the
    command prints tables), else as a code block."""
    text = "\n".join(results.lines(path)).strip()
    return text if path.endswith(".md") else f"```text\n{text}\n```"


LOFO_OCCUPANCY = "docs/occupancy_plots/lofo_occupancy.md"
"""What ``scripts/lofo_occupancy.py`` prints (its tables, one per left-out family)."""


@figure("lofo_occupancy")
def _lofo_occupancy(results: Results, row: str, *families: str) -> str:
    """The span over ``families`` (none: every one in the file) of the APL ratio (mean of
    per-instance ratios to ``astar_local``) of a row, named by its label with ``_`` for
    spaces and ``F`` for the family (``occupancy,_model_without_F``)."""
    heads = [ln for ln in results.lines(LOFO_OCCUPANCY) if ln.startswith("left out: ")]
    names = [h.removeprefix("left out: ").split(" ")[0] for h in heads]
    values = []
    for head, name in zip(heads, names, strict=True):
        if families and name not in families:
            continue
        label = row.replace("_", " ")
        hits = [r for r in results.rows(LOFO_OCCUPANCY, head) if r["planner"] == label]
        if not hits:
            raise ImipathError(f"{LOFO_OCCUPANCY}: no row {label!r} for {name}")
        values.append(float(hits[0]["APL ratio"]))
    return span(values, 3)


LOFO_SEEDS = "docs/occupancy_plots/lofo_occupancy_seeds.md"
"""What ``scripts/lofo_occupancy.py --summary`` prints (one table per family over the seeds)."""


@figure("lofo_seeds")
def _lofo_seeds(results: Results, row: str, column: str, *families: str) -> str:
    """The span over ``families`` (none: every one in the file) of a row's APL ratio over the
    training seeds (the row named as for ``lofo_occupancy``): ``mean``, ``worst`` (the largest
    seed's) or ``best`` (the smallest seed's)."""
    if column not in ("mean", "worst", "best"):
        raise ImipathError(f"lofo_seeds: no column {column!r} (mean, worst or best)")
    heads = [ln for ln in results.lines(LOFO_SEEDS) if ln.startswith("left out: ")]
    label = row.replace("_", " ")
    values = []
    for head in heads:
        if families and head.removeprefix("left out: ").split(" ")[0] not in families:
            continue
        hits = [r for r in results.rows(LOFO_SEEDS, head) if r["planner"] == label]
        if not hits:
            raise ImipathError(f"{LOFO_SEEDS}: no row {label!r} after {head!r}")
        seeds = [float(v) for k, v in hits[0].items() if k.startswith("seed ")]
        pick = {"mean": float(hits[0]["mean"]), "worst": max(seeds), "best": min(seeds)}
        values.append(pick[column])
    return span(values, 3)


LONG_PLUS = "docs/scale_plots/long_plus.md"
"""What ``benchmarks/long_queries.py suite`` printed for the plus planners on the long queries."""

LONG_FIRST5 = "docs/scale_plots/long_plus_first5.md"
"""The same on the first 5 rows of each map, the move field among the planners."""


def _long_cell(results: Results, path: str, planner: str, family: str, column: str) -> str:
    hits = [r for r in results.rows(path) if r["planner"] == f"`{planner}`" and r["map"] == family]
    if not hits:
        raise ImipathError(f"{path}: no row for {planner!r} on {family!r}")
    return hits[0][column.replace("_", " ")]


@figure("long")
def _long(results: Results, planner: str, family: str, column: str = "x optimum") -> str:
    """A cell of the long-query table (:data:`LONG_PLUS`): ``planner``'s ``column`` (``_`` for
    spaces) on the map ``family``, as printed."""
    return _long_cell(results, LONG_PLUS, planner, family, column)


@figure("long_first5")
def _long_first5(results: Results, planner: str, family: str, column: str = "x optimum") -> str:
    """A cell of the 5-row long-query table (:data:`LONG_FIRST5`), as ``long`` reads its own."""
    return _long_cell(results, LONG_FIRST5, planner, family, column)


@figure("long_pair")
def _long_pair(results: Results, other: str, baseline: str, family: str, column: str) -> str:
    """A cell of the paired table of the map ``family`` in :data:`LONG_PLUS` (``long_queries.py
    suite --pairs``): the pair ``other / baseline``'s ``column`` (``_`` for spaces; ``p``: the
    Wilcoxon p without its side)."""
    rows = results.rows(LONG_PLUS, f"paired on {family} ")
    hits = [r for r in rows if r["pair"] == f"{other} / {baseline}"]
    if not hits:
        raise ImipathError(f"{LONG_PLUS}: no pair {other} / {baseline} on {family!r}")
    if column == "p":
        return hits[0]["Wilcoxon p"].split(" ")[0]
    return hits[0][column.replace("_", " ")]


@figure("plus")
def _plus_span(results: Results, planner: str, column: str, *suites: str) -> str:
    """The span over ``suites`` (none: all three) of a column (:data:`PLUS_COLUMNS`) of
    ``planner`` against its baseline (a twin, ``PLANNER@model=uniform``, against its
    planner's)."""
    if column not in PLUS_COLUMNS:
        raise ImipathError(f"no column {column!r} (one of {', '.join(PLUS_COLUMNS)})")
    header, digits = PLUS_COLUMNS[column]
    baseline = PLUS_BASELINES[planner.split("@")[0]]
    rows = (_plus_pair(results, s, planner, baseline) for s in suites or PLUS_SUITES)
    return span((float(r[header]) for r in rows), digits)
