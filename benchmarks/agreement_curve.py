"""How path length and search effort of ImiPath_A*_Local depend on the prior's AGREEMENT.

The decision prior is a :class:`NoisyOracle`: at agreement level ``a`` each map cell is "right"
with probability ``a`` (phi = the oracle of :mod:`oracle_prior`, uniform over the moves that
keep a shortest path on the true map) and "wrong" otherwise (mode ``confident``: phi puts
``1 - 1e-3`` on one legal non-optimal move), decided by a hash of (episode seed, cell), so a cell
gets the same answer all episode long and the wrong cells of a level include those of every
higher level. Mode ``soft`` mixes instead: ``phi = a * oracle + (1 - a) * uniform`` everywhere.

For every rule (``--rules``) and level (``--levels``) it runs the rule with the noisy oracle on
the same instances as the baseline ``astar_local`` and the rule's prior-free twin
(``SPEC@model=uniform``), interleaved per instance. Columns: SR; APL / A*_Global (mean over
solved); paired over the instances both the spec and ``astar_local`` solve: APL ratio (mean of
per-instance ratios, and ratio of means), the Wilcoxon signed-rank p with the sign of the mean
difference, explored-nodes ratio (ratio of sums); the measured agreement (share of the rows the
prior is asked for whose top move is optimal, over cells with an optimal move); ms per episode.

Rule ``plus`` is ImiPath+ with the move field (``imipath_astar_local_plus@prior=moves``), which
reads a *field* prior (phi at every map cell at once, read by its compiled searches from arrays):
its noisy oracle is :class:`NoisyOracleField`, the same rows for all cells, and its agreement is
counted at the cells where the agent decides, with the field in force there (:func:`plus_plan`;
the committed plus curve was counted at the cells its searches looked phi up at, when they still
did so one node at a time); its twin is
``imipath_astar_local_plus@prior=moves@model=uniform``. ``--network PATH[,PATH...]`` adds per
FieldNet checkpoint a row of that planner with that model (level ``network``), paired with
``astar_local`` on the same instances, its agreement counted against the true map, and draws it
as a labelled marker on the plot, so it sits on the plus curve at its measured agreement.

The oracle reads the TRUE map, which the agent cannot see: the curve is a bound on what a prior
of a given agreement can give under each rule, never a planner.

Usage (from ``benchmarks/``, one thread)::

    OMP_NUM_THREADS=1 nice -n 19 python agreement_curve.py --sizes 30 --per-size 50 \\
        --csv curve.csv --plot curve.png
    # the plus curve with a network on it (rules plus,B are the default; paper also runs)
    OMP_NUM_THREADS=1 nice -n 19 python agreement_curve.py --sizes 30 --per-size 50 \\
        --rules plus,B --network ../src/imipath/model/pretrained/field/plus.safetensors \\
        --csv curve_plus.csv --plot curve_plus.png
    # or on a suite: --suite NAME --limit N [--data-dir ../shared/data]
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import inspect
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from oracle_prior import OracleLocalPlanner
from prior_levers import Row, episode_fn
from recovery_validation import Instance, generated
from scipy import stats

from imipath.evaluation.builders import load_suite
from imipath.grid.core import Cell, legal_moves
from imipath.grid.moves import NUM_MOVES
from imipath.observe.encode import ObservationEncoder
from imipath.planners import make_planner
from imipath.planners.engine.online.context import LocalContext, LocalDecision
from imipath.planners.engine.result import PlanResult, Status
from imipath.planners.imipath_astar import ImiPathAStarLocal, ImiPathAStarLocalPlanner
from imipath.planners.imipath_plus import ImiPathAStarLocalPlus, ImiPathPlusLocalPlanner
from imipath.prior.field import optimal_move_masks
from imipath.search.astar import astar

BASELINE = "astar_local"
RULES: dict[str, str] = {
    "paper": "imipath_astar_local",
    "B": "imipath_astar_local@accumulate=true@local_goal=exit@recovery_prior=true@rho=1",
    "plus": "imipath_astar_local_plus@prior=moves",
}
"""Named rules (``--rules`` also takes ``NAME=SPEC``); ``plus`` runs a field prior."""
DEFAULT_RULES = "plus,B"
PLUS = "imipath_astar_local_plus@prior=moves"
"""The planner ``--network`` checkpoints run in."""
LEVELS = "1,0.95,0.9,0.85,0.8,0.7,0.6,0.5"
TARGET = 0.96
"""The APL ratio the plot marks as the target."""
WRONG_MASS = 1e-3
"""Mass a confident wrong row leaves to the 7 other moves."""
MODES = ("confident", "soft")

_MASK = (1 << 64) - 1


def _mix(*keys: int) -> int:
    """A 64-bit hash of ``keys`` (splitmix64 chained), the same on every run and platform."""
    h = 0x9E3779B97F4A7C15
    for k in keys:
        h = (h ^ (k & _MASK)) * 0xBF58476D1CE4E5B9 & _MASK
        h = (h ^ (h >> 31)) * 0x94D049BB133111EB & _MASK
        h ^= h >> 29
    return h


def is_wrong(seed: int, cell: Cell, level: float) -> bool:
    """Whether ``cell`` is a wrong cell of the episode ``seed`` at agreement ``level`` (its hash
    in ``[0, 1)`` is ``>= level``, so the wrong cells of a level include those of every higher
    one)."""
    return _mix(seed, cell[0], cell[1], 1) / 2.0**64 >= level


def wrong_row(
    grid: np.ndarray, cell: Cell, best: np.ndarray, *, seed: int, corner_cutting: bool
) -> np.ndarray | None:
    """``(8,)`` float32 confident row on a hashed legal non-optimal move of ``cell`` on the true
    ``grid`` (``best``: its ``(8,)`` optimal moves), ``None`` if there is none."""
    legal = legal_moves(grid, cell, corner_cutting=corner_cutting)
    wrong = np.flatnonzero(legal & ~best)
    if wrong.size == 0:
        return None
    k = int(wrong[_mix(seed, cell[0], cell[1], 2) % wrong.size])
    row = np.full(NUM_MOVES, WRONG_MASS / (NUM_MOVES - 1), dtype=np.float32)
    row[k] = 1.0 - WRONG_MASS
    return row


class NoisyOracleField:
    """The noisy oracle as a field prior (for the ``plus`` rule): the rows of
    :class:`NoisyOracle` for every cell of the map at once, from the TRUE ``grid``.

    The same hash decides right and wrong cells and the same confident wrong row as
    :class:`NoisyOracle` (or its ``soft`` mix); the goal, blocked and unreachable cells get the
    uniform row. :meth:`field` ignores its features (the seen map): a bound, never a planner.

    Args:
        grid, goal, level, seed, mode, corner_cutting: as for :class:`NoisyOracle`.

    Attributes:
        best: ``(H, W, 8)`` bool, the optimal moves on the true map
            (:func:`~imipath.prior.field.optimal_move_masks`).
        phi: ``(H, W, 8)`` float32, the field it returns.
    """

    def __init__(
        self,
        grid: np.ndarray,
        goal: Cell,
        level: float,
        *,
        seed: int,
        mode: str = "confident",
        corner_cutting: bool = False,
    ) -> None:
        if not 0.0 <= level <= 1.0 or mode not in MODES:
            raise ValueError(f"level {level} must be in [0, 1] and mode one of {MODES}")
        grid = np.asarray(grid, dtype=np.bool_)
        self.best = optimal_move_masks(grid, goal, corner_cutting=corner_cutting)
        has = self.best.any(axis=2)
        phi = np.full((*grid.shape, NUM_MOVES), 1.0 / NUM_MOVES, dtype=np.float32)
        phi[has] = self.best[has] / self.best[has].sum(axis=1, keepdims=True)
        if mode == "soft":
            phi[has] = level * phi[has] + (1.0 - level) / NUM_MOVES
        else:
            for r, c in np.argwhere(has).tolist():
                if is_wrong(seed, (r, c), level):
                    row = wrong_row(
                        grid, (r, c), self.best[r, c], seed=seed, corner_cutting=corner_cutting
                    )
                    if row is not None:
                        phi[r, c] = row
        self.phi = phi

    def field(self, features: np.ndarray) -> np.ndarray:
        """``(H, W, 8)`` float32: the noisy-oracle field (``features`` only checked for shape)."""
        if tuple(features.shape[1:]) != self.phi.shape[:2]:
            raise ValueError(f"features {features.shape} do not match the map {self.phi.shape}")
        return self.phi


class CountingCellPrior:
    """Wraps a prior read at ``(B, 2)`` map cells and counts the agreement there.

    Args:
        inner: the prior (``probs`` of ``(B, 2)`` cells, ``encoder``).
        best: ``(H, W, 8)`` bool, the optimal moves on the TRUE map.

    Attributes:
        asked: rows asked for on cells with at least one optimal move.
        agreed: those of them whose top move is optimal.
    """

    def __init__(self, inner: Any, best: np.ndarray) -> None:
        self.inner = inner
        self.encoder = inner.encoder
        self.best = best
        self.asked = self.agreed = 0

    def probs(self, obs: np.ndarray) -> np.ndarray:
        """The inner rows for ``obs`` = ``(B, 2)`` map cells; counts the agreement."""
        rows = np.asarray(self.inner.probs(obs))
        cells = np.asarray(obs, dtype=np.int64).reshape(-1, 2)
        best = self.best[cells[:, 0], cells[:, 1]]
        has = best.any(axis=1)
        top = best[np.arange(len(cells)), np.argmax(rows, axis=1)]
        self.asked += int(has.sum())
        self.agreed += int((top & has).sum())
        return rows


class _FieldRows:
    """A field read at ``(B, 2)`` map cells: a move prior by shape (``probs``, ``encoder``)."""

    def __init__(self, phi: np.ndarray, fov: int) -> None:
        self.phi = phi
        self.encoder = ObservationEncoder(fov=fov)

    def probs(self, obs: np.ndarray) -> np.ndarray:
        cells = np.asarray(obs, dtype=np.int64).reshape(-1, 2)
        return self.phi[cells[:, 0], cells[:, 1]]


class _CurrentField:
    """The plus planner's current field read at ``(B, 2)`` map cells."""

    def __init__(self, local: ImiPathPlusLocalPlanner) -> None:
        self.local = local
        self.encoder = ObservationEncoder(fov=11)  # unread: a prior's shape

    def probs(self, obs: np.ndarray) -> np.ndarray:
        cells = np.asarray(obs, dtype=np.int64).reshape(-1, 2)
        return self.local.seen.field.at(cells[:, 0], cells[:, 1])


class NoisyOracle(CountingCellPrior):
    """The oracle prior with agreement ``level``, one state at a time (a
    :class:`~imipath.prior.Prior` by shape, for the ``paper`` and ``B`` rules): the rows of
    :class:`NoisyOracleField` read at the ``(B, 2)`` map cells asked for, the agreement counted
    (:class:`CountingCellPrior`).

    Args:
        grid: ``(H, W)`` bool, the true map.
        goal: the episode's goal.
        level: agreement in ``[0, 1]``.
        seed: the episode seed of the hash (the same over levels and rules, so runs pair up).
        mode: ``"confident"`` (wrong cells put ``1 - 1e-3`` on a legal non-optimal move) or
            ``"soft"`` (``level * oracle + (1 - level) * uniform`` on every cell).
        corner_cutting: the corner rule of the episode.
        fov: the encoder's window (the planner checks it).
    """

    def __init__(
        self,
        grid: np.ndarray,
        goal: Cell,
        level: float,
        *,
        seed: int,
        mode: str = "confident",
        corner_cutting: bool = False,
        fov: int = 11,
    ) -> None:
        field = NoisyOracleField(
            grid, goal, level, seed=seed, mode=mode, corner_cutting=corner_cutting
        )
        super().__init__(_FieldRows(field.phi, fov), field.best)


def plus_plan(
    planner: ImiPathAStarLocalPlus,
    grid: np.ndarray,
    start: Cell,
    goal: Cell,
    field: NoisyOracleField | None = None,
) -> PlanResult:
    """One episode of the plus ``planner`` (all its options), with ``field`` as its field prior
    (``None``: the planner's own model); ``info["agreement"]`` holds ``(asked, agreed)`` of the
    cells the agent decided at (phi of the field in force at that decision), against the true
    map's optimal moves.

    The field goes in through the local planner (``field_prior``, read when the episode resets
    the seen map), so one planner built from the spec serves every instance and level."""
    local = planner.make_local()
    assert isinstance(local, ImiPathPlusLocalPlanner)
    if field is None:
        best = optimal_move_masks(grid, goal, corner_cutting=planner.corner_cutting)
    else:
        local.field_prior = field
        best = field.best
    counter = CountingCellPrior(_CurrentField(local), best)
    decide = local.decide

    def counted(ctx: LocalContext) -> LocalDecision:
        decision = decide(ctx)  # takes in the seen map first: the field in force now
        counter.probs(np.array([ctx.position]))
        return decision

    local.decide = counted  # type: ignore[method-assign]
    result = planner.run_local(local, grid, start, goal)
    info = {
        **result.info,
        "agreement": (counter.asked, counter.agreed),
        "prior": {"network_calls": local.seen.calls},
    }
    return dataclasses.replace(result, info=info)


_LOCAL_OPTS = [
    p for p in inspect.signature(ImiPathAStarLocalPlanner.__init__).parameters if p != "self"
][1:]
"""The per-step decision maker's options (after ``prior``), read off the planner."""


def noisy_plan(
    planner: ImiPathAStarLocal, prior: NoisyOracle, grid: np.ndarray, start: Cell, goal: Cell
) -> PlanResult:
    """One episode of ``planner`` (all its options) with ``prior`` as phi; ``info["agreement"]``
    holds ``(asked, agreed)``."""
    opts: dict[str, Any] = {k: getattr(planner, k) for k in _LOCAL_OPTS if hasattr(planner, k)}
    local = OracleLocalPlanner(prior, **opts)
    result = planner.run_local(local, grid, start, goal)
    return dataclasses.replace(
        result, info={**result.info, "agreement": (prior.asked, prior.agreed)}
    )


Episode = Callable[[int, np.ndarray, Cell, Cell], PlanResult]
"""``(episode seed, grid, start, goal) -> PlanResult``."""


def noisy_episode(spec: str, level: float, mode: str) -> Episode:
    """Episodes of ``spec`` (an ImiPath_A*_Local spec, or an ImiPath+ one: then the noisy
    oracle as a field, :class:`NoisyOracleField`) with the noisy oracle at ``level``."""
    planner = make_planner(spec)
    if isinstance(planner, ImiPathAStarLocalPlus):
        plus = make_planner(spec, model="uniform")  # the field is swapped in per episode
        assert isinstance(plus, ImiPathAStarLocalPlus)

        def play_plus(seed: int, grid: np.ndarray, start: Cell, goal: Cell) -> PlanResult:
            field = NoisyOracleField(
                grid, goal, level, seed=seed, mode=mode, corner_cutting=plus.corner_cutting
            )
            return plus_plan(plus, grid, start, goal, field)

        return play_plus
    if not isinstance(planner, ImiPathAStarLocal):
        raise SystemExit(f"{spec}: the noisy oracle runs ImiPath_A*_Local(+) specs only")

    def play(seed: int, grid: np.ndarray, start: Cell, goal: Cell) -> PlanResult:
        prior = NoisyOracle(
            grid,
            goal,
            level,
            seed=seed,
            mode=mode,
            corner_cutting=planner.corner_cutting,
            fov=planner.fov,
        )
        return noisy_plan(planner, prior, grid, start, goal)

    return play


def network_episode(path: str) -> Episode:
    """Episodes of :data:`PLUS` with the FieldNet checkpoint ``path``, the agreement at the
    cells it looks phi up at counted against the true map (the seed is unused)."""
    planner = make_planner(PLUS, model=path)
    assert isinstance(planner, ImiPathAStarLocalPlus)
    return lambda seed, grid, start, goal: plus_plan(planner, grid, start, goal)


def plain_episode(spec: str) -> Episode:
    """Episodes of a registry ``spec`` (its own prior; the seed is unused)."""
    play = episode_fn(spec)
    return lambda seed, grid, start, goal: play(grid, start, goal)


@dataclass(frozen=True)
class Case:
    """One table row: the rule's name, its level (``"-"``, ``"uniform"`` or ``a``), its episodes
    and whether they run the noisy oracle."""

    rule: str
    level: str
    play: Episode
    noisy: bool


NETWORK = "network"
"""The level column of a ``--network`` row."""


def cases(
    rules: dict[str, str], levels: list[float], mode: str, networks: dict[str, str] | None = None
) -> list[Case]:
    """The baseline first, then per rule its uniform twin and its levels, then per network
    (label -> checkpoint) its row."""
    out = [Case(BASELINE, "-", plain_episode(BASELINE), False)]
    for name, spec in rules.items():
        out.append(Case(name, "uniform", plain_episode(f"{spec}@model=uniform"), False))
        out += [Case(name, f"{a:g}", noisy_episode(spec, a, mode), True) for a in levels]
    for label, path in (networks or {}).items():
        out.append(Case(label, NETWORK, network_episode(path), True))
    return out


def run(
    todo: list[Case], instances: list[Instance], seed: int
) -> tuple[list[list[Row]], list[tuple[int, int]]]:
    """Every instance with every case, interleaved per instance, after one warm-up each.

    Returns per case its ``Row`` per instance and its ``(asked, agreed)`` totals.
    """
    for case in todo:
        case.play(0, np.zeros((15, 15), dtype=bool), (0, 0), (14, 14))
    rows: list[list[Row]] = [[] for _ in todo]
    agree = [[0, 0] for _ in todo]
    for i, (grid, start, goal) in enumerate(instances):
        ep_seed = _mix(seed, i)
        for j, case in enumerate(todo):
            t0 = time.perf_counter()
            res = case.play(ep_seed, grid, start, goal)
            dt = time.perf_counter() - t0
            asked, agreed = res.info.get("agreement", (0, 0))
            agree[j][0] += asked
            agree[j][1] += agreed
            solved = res.status == Status.SOLVED
            rows[j].append(Row(solved, res.length, res.explored, dt, 0, res.steps))
    return rows, [(a, b) for a, b in agree]


def wilcoxon(d: np.ndarray) -> tuple[float, str]:
    """Signed-rank p of the paired differences ``d`` ``(n,)`` and the sign of their mean
    (``"="`` when none differs)."""
    if not np.any(np.abs(d) > 1e-9):
        return 1.0, "="
    return float(stats.wilcoxon(d).pvalue), "-" if d.mean() < 0 else "+"


COLUMNS = [
    "set",
    "rule",
    "level",
    "SR",
    "APL/opt",
    "paired",
    "APL ratio",
    "APL ratio of means",
    "Wilcoxon p",
    "sign",
    "explored ratio",
    "agreement",
    "ms/episode",
]


def summarise(
    case: Case, rows: list[Row], base: list[Row], optimum: list[float], agree: tuple[int, int]
) -> dict[str, Any]:
    """One row of the table (the keys of :data:`COLUMNS` but ``set``)."""
    sr = sum(r.solved for r in rows) / len(rows)
    apl_opt = [r.length / o for r, o in zip(rows, optimum, strict=True) if r.solved and o > 0]
    pairs = [(b, r) for b, r in zip(base, rows, strict=True) if b.solved and r.solved]
    ratios = [r.length / b.length for b, r in pairs if b.length > 0]
    d = np.array([r.length - b.length for b, r in pairs])
    p, sign = wilcoxon(d)
    asked, agreed = agree
    return {
        "rule": case.rule,
        "level": case.level,
        "SR": sr,
        "APL/opt": statistics.fmean(apl_opt) if apl_opt else float("nan"),
        "paired": len(pairs),
        "APL ratio": statistics.fmean(ratios) if ratios else float("nan"),
        "APL ratio of means": sum(r.length for _, r in pairs)
        / max(sum(b.length for b, _ in pairs), 1e-12),
        "Wilcoxon p": p,
        "sign": sign,
        "explored ratio": sum(r.explored for _, r in pairs)
        / max(sum(b.explored for b, _ in pairs), 1),
        "agreement": agreed / asked if case.noisy and asked else float("nan"),
        "ms/episode": 1000 * statistics.fmean(r.seconds for r in rows),
    }


def markdown(table: list[dict[str, Any]]) -> None:
    """Print ``table`` as markdown."""
    print(
        "| rule | level | SR | APL/opt | paired | APL ratio | ratio of means | Wilcoxon p "
        "| explored ratio | agreement | ms/episode |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for t in table:
        agree = "-" if np.isnan(t["agreement"]) else f"{t['agreement']:.3f}"
        print(
            f"| {t['rule']} | {t['level']} | {100 * t['SR']:.0f}% | {t['APL/opt']:.3f} | "
            f"{t['paired']} | {t['APL ratio']:.3f} | {t['APL ratio of means']:.3f} | "
            f"{t['Wilcoxon p']:.2g} ({t['sign']}) | {t['explored ratio']:.2f} | {agree} | "
            f"{t['ms/episode']:.1f} |",
            flush=True,
        )


def thresholds(table: list[dict[str, Any]], rules: list[str]) -> None:
    """Print per rule the lowest level down to which (from level 1 on) the APL ratio stays
    <= :data:`TARGET`, and the same for staying below the uniform twin's."""
    for rule in rules:
        mine = [t for t in table if t["rule"] == rule]
        twin = next(t["APL ratio"] for t in mine if t["level"] == "uniform")
        noisy = sorted(
            (t for t in mine if t["level"] not in ("uniform", "network")),
            key=lambda t: -float(t["level"]),
        )
        bars = [(f"APL ratio <= {TARGET}", TARGET + 1e-12), (f"APL ratio < twin {twin:.3f}", twin)]
        for what, bar in bars:
            last = None
            for t in noisy:
                if not t["APL ratio"] < bar:
                    break
                last = t
            got = (
                "never" if last is None else f"{last['level']} (agreement {last['agreement']:.3f})"
            )
            print(f"- {rule}: {what} down to level {got}")


RULE_WORDS: dict[str, str] = {
    "paper": "ImiPath_A*_Local",
    "B": "ImiPath+ rule, the paper's unshifted term",
    "plus": "ImiPath+",
}
"""How the plot names each rule of :data:`RULES`."""

MODE_WORDS = {
    "confident": "a wrong cell puts all its weight on a non-optimal move",
    "soft": "the prior mixes the optimal moves with the uniform one",
}
"""How the plot's title says what ``--mode`` does."""


def plot_title(maps: str, mode: str) -> str:
    """The plot's title: what the curve measures, on which maps, under which noise."""
    return (
        f"ImiPath+ with a prior read from the true map, right at a given share of cells ({maps})"
        f"\nwhere it is wrong, {MODE_WORDS[mode]}"
    )


def plot(table: list[dict[str, Any]], rules: list[str], path: Path, title: str) -> None:
    """Path length (left) and explored nodes (right), each over A*_Local's, against the share of
    looked-up cells where the prior's top move is optimal, one line per rule, the rule without a
    prior dotted; each ``--network`` row a labelled star at its measured agreement."""
    from requires import require

    require("viz")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), sharex=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    nets = [t for t in table if t["level"] == NETWORK and np.isfinite(t["agreement"])]
    for ax, key, name in zip(
        axes, ("APL ratio", "explored ratio"), ("path length", "explored nodes"), strict=True
    ):
        ax.axhline(1.0, color="0.2", lw=1.0, label="A*_Local")
        for rule, color in zip(rules, colors, strict=False):
            mine = [t for t in table if t["rule"] == rule]
            words = RULE_WORDS.get(rule, rule)
            pts = sorted((t["agreement"], t[key]) for t in mine if t["level"] != "uniform")
            ax.plot([a for a, _ in pts], [v for _, v in pts], "o-", color=color, label=words)
            twin = next((t for t in mine if t["level"] == "uniform"), None)
            if twin is not None:
                ax.axhline(twin[key], color=color, ls=":", label=f"{words} without a prior")
        for t, color in zip(nets, colors[len(rules) :] + colors, strict=False):
            if np.isfinite(t[key]):
                ax.plot(t["agreement"], t[key], "*", ms=15, mec="k", color=color, label=t["rule"])
        if key == "APL ratio":
            ax.axhline(TARGET, color="gray", ls="--", lw=0.8, label=f"goal: {TARGET:g} of A*_Local")
        ax.set_xlabel("share of the looked-up cells where the prior's top move is optimal")
        ax.set_ylabel(f"{name}, over A*_Local's")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="upper right")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def parse_rules(text: str) -> dict[str, str]:
    """``paper,B,NAME=SPEC`` -> name -> spec."""
    out = {}
    for item in text.split(","):
        name, _, spec = item.partition("=")
        out[name] = spec or RULES[name]
    return out


def parse_networks(items: list[str]) -> dict[str, str]:
    """``[LABEL=]PATH[,...]`` (repeatable) -> label -> checkpoint path. The label defaults to
    ``trained network FILE-STEM`` (``DIR/.../model`` for a generic ``model`` stem)."""
    out: dict[str, str] = {}
    for item in ",".join(items).split(","):
        if not item:
            continue
        label, sep, path = item.partition("=")
        if not sep:
            path, name = label, Path(label)
            stem = name.stem if name.stem != "model" else "/".join((*name.parts[-3:-1], name.stem))
            label = f"trained network {stem}"
        if label in out:
            raise SystemExit(f"--network: label {label!r} twice (name them LABEL=PATH)")
        if not Path(path).is_file():
            raise SystemExit(f"--network: no checkpoint at {path}")
        out[label] = path
    return out


def main() -> None:
    """Parse the arguments; print, and optionally write and plot, one table per instance set."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[30])
    parser.add_argument("--per-size", type=int, default=50)
    parser.add_argument("--suite", default=None, help="a benchmark suite (final table only)")
    parser.add_argument("--limit", type=int, default=100)
    parser.add_argument("--data-dir", type=Path, default=None)
    parser.add_argument("--levels", default=LEVELS, help="comma-separated agreement levels")
    parser.add_argument("--rules", default=DEFAULT_RULES, help="names of RULES or NAME=SPEC, comma")
    parser.add_argument(
        "--network",
        action="append",
        default=[],
        metavar="[LABEL=]PATH[,...]",
        help=f"FieldNet checkpoints run in {PLUS} (extra rows and plot markers)",
    )
    parser.add_argument("--mode", choices=MODES, default="confident")
    parser.add_argument("--seed", type=int, default=0, help="hash seed of the wrong cells")
    parser.add_argument("--csv", type=Path, default=None)
    parser.add_argument("--plot", type=Path, default=None, help="PNG (the last instance set)")
    args = parser.parse_args()
    rules = parse_rules(args.rules)
    networks = parse_networks(args.network)
    levels = [float(a) for a in args.levels.split(",")]
    if args.suite:
        suite = load_suite(args.suite, args.data_dir).head(args.limit)
        sets = [(args.suite, [(x.grid, x.start, x.goal) for x in suite.instances])]
    else:
        sets = [(f"validation {s}x{s}", list(generated(s, args.per_size))) for s in args.sizes]
    todo = cases(rules, levels, args.mode, networks)
    out: list[dict[str, Any]] = []
    for label, instances in sets:
        print(f"\n{label} ({len(instances)} instances, mode {args.mode})\n", flush=True)
        optimum = [astar(g, s, t).length for g, s, t in instances]
        rows, agree = run(todo, instances, args.seed)
        table = [
            summarise(c, r, rows[0], optimum, a) for c, r, a in zip(todo, rows, agree, strict=True)
        ]
        markdown(table)
        print()
        thresholds(table, list(rules))
        out += [{"set": label, **t} for t in table]
        if args.plot:
            plot(table, list(rules), args.plot, plot_title(label, args.mode))
    if args.csv:
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        with args.csv.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=COLUMNS)
            writer.writeheader()
            writer.writerows(out)


if __name__ == "__main__":
    main()
