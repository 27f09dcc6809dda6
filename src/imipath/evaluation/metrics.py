"""Per-instance records and per-planner metrics of a benchmark.

Aggregation rules:

- APL (average path length, cells; 1 straight, sqrt(2) diagonal) mean and SD (``ddof = 1``) over
  the solved instances only; SD is NaN with fewer than two successes.
- Time (seconds per instance, from :attr:`PlanResult.time_s`) and explored nodes (node expansions
  summed over every replan) over all instances, solved or not: effort spent on a failure counts.
- SR: solved instances / instances, in percent.
- Steps and turns (direction changes along the path) over the solved instances.
- Collisions (episodes that ended in one) and waits (STOP actions, mean) over all instances.
- POGEMA's ISR, CSR, SoC and makespan (suites with ``metrics="pogema"``, one agent) over all
  instances, from the same records: see :func:`pogema_soc`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.core import Cell
from imipath.grid.moves import SQRT2, move_index
from imipath.options import INT_MAX, short_repr
from imipath.planners.engine.result import ExploredAlias, PlanResult, Status

INSTANCE_COLUMNS: tuple[str, ...] = (
    "suite",
    "instance",
    "planner",
    "status",
    "length",
    "time_s",
    "explored",
    "steps",
    "turns",
    "replans",
    "waits",
)
"""Columns of ``instances.csv``, in order."""

LEGACY_COLUMNS: tuple[str, ...] = INSTANCE_COLUMNS[:-1]
"""The columns before ``waits`` (a file with this header reads with ``waits`` 0)."""

RENAMED_COLUMNS: dict[str, str] = {"expansions": "explored"}
"""Old column name -> new: files written before the rename still read (until 0.2)."""


def current_names(header: Sequence[str]) -> tuple[str, ...]:
    """``header`` with every renamed column under its new name."""
    return tuple(RENAMED_COLUMNS.get(name, name) for name in header)


def count_turns(path: Sequence[Cell]) -> int:
    """Direction changes along a path: consecutive moves with different move indices.

    A straight path has 0 turns; a path of fewer than three cells has 0 turns. Waits (a cell
    repeated, in a timed path) are no move and are skipped.
    """
    moves = [
        move_index(b[0] - a[0], b[1] - a[1])
        for a, b in zip(path[:-1], path[1:], strict=True)
        if a != b
    ]
    return sum(1 for m0, m1 in zip(moves[:-1], moves[1:], strict=True) if m0 != m1)


def count_waits(path: Sequence[Cell]) -> int:
    """Waits along a timed path: steps that stay in their cell (0 for a path of moves)."""
    return sum(1 for a, b in zip(path[:-1], path[1:], strict=True) if a == b)


@dataclass(frozen=True, kw_only=True)
class InstanceRecord(ExploredAlias):
    """One row of ``instances.csv``: a planner's outcome on one suite instance.

    Attributes:
        suite: suite name.
        instance: instance index in the suite.
        planner: planner name.
        status: a :class:`~imipath.planners.engine.result.Status` value (``"solved"``, ...).
        length: length of the returned path or executed trajectory (cells; waits add 0).
        time_s: wall time of the query (s); for an episode in a scene, the planning time
            (the planner's decisions, the simulation aside).
        explored: node expansions, summed over replans.
        steps: moves executed.
        turns: direction changes along the path.
        replans: local searches run (0 for a global search).
        waits: STOP actions taken (episodes in scenes; 0 elsewhere).
    """

    suite: str
    instance: int
    planner: str
    status: str
    length: float
    time_s: float
    explored: int
    steps: int
    turns: int
    replans: int
    waits: int = 0

    @property
    def key(self) -> tuple[str, int, str]:
        """``(suite, instance, planner)``: what identifies a row."""
        return (self.suite, self.instance, self.planner)

    @property
    def solved(self) -> bool:
        """True when the goal was reached."""
        return self.status == Status.SOLVED.value

    @classmethod
    def from_result(
        cls, suite: str, instance: int, planner: str, result: PlanResult
    ) -> InstanceRecord:
        """The record of one planning result."""
        return cls(
            suite=suite,
            instance=instance,
            planner=planner,
            status=Status(result.status).value,
            length=float(result.length),
            time_s=float(result.info.get("plan_time_s", result.time_s)),
            explored=int(result.explored),
            steps=int(result.steps),
            turns=count_turns(result.path),
            replans=int(result.replans),
            waits=count_waits(result.path),
        )

    def to_row(self) -> dict[str, str]:
        """CSV cells; floats in their shortest round-trip form, so a re-read row is identical."""
        return {f.name: repr(v) if isinstance(v, float) else str(v) for f, v in self._items()}

    def _items(self) -> list[tuple[Any, Any]]:
        return [(f, getattr(self, f.name)) for f in fields(self)]

    @classmethod
    def from_row(cls, row: Mapping[str, str | None], where: str = "row") -> InstanceRecord:
        """Parse a CSV row written by :meth:`to_row`, and check that it could have been written.

        Args:
            row: column -> cell (``None`` where a torn row lacks the cell).
            where: how error messages name the row (``"instances.csv line 7"``).

        Raises:
            ConfigError: a missing or unparsable cell, or a value no run writes (see
                :meth:`problem`).
        """
        old = {new: name for name, new in RENAMED_COLUMNS.items()}
        cells = {name: row.get(name, row.get(old.get(name, name))) for name in INSTANCE_COLUMNS}
        if "waits" not in row:  # a file of the columns before waits
            cells["waits"] = "0"
        extra = row.get(None) or ()  # type: ignore[call-overload]
        if extra or None in cells.values():
            given = sum(cell is not None for cell in cells.values()) + len(extra)
            raise ConfigError(f"{where} is torn: {given} of {len(INSTANCE_COLUMNS)} columns")
        try:
            record = cls(**{f.name: _PARSE[f.name](cells[f.name]) for f in fields(cls)})
        except (ValueError, TypeError, OverflowError) as exc:
            raise ConfigError(f"{where}: {short_repr(str(exc))}") from None
        problem = record.problem()
        if problem:
            raise ConfigError(f"{where}: {problem}")
        return record

    def problem(self) -> str:
        """What makes this record impossible (``""``: nothing): a negative instance or count,
        a length or time that is not a finite number >= 0, or a length that its steps cannot
        walk (each move costs 1 to sqrt(2), a wait 0: ``steps - waits <= length <= sqrt(2)
        steps``)."""
        for name in ("instance", "explored", "steps", "turns", "replans", "waits"):
            if not 0 <= getattr(self, name) <= INT_MAX:
                return f"{name} {short_repr(getattr(self, name))} is not a count >= 0"
        for name in ("length", "time_s"):
            if not 0 <= getattr(self, name) < math.inf:
                return f"{name} {getattr(self, name)!r} is not a finite number >= 0"
        moves = max(0, self.steps - self.waits)
        if not moves - 1e-6 <= self.length <= SQRT2 * self.steps + 1e-6:
            return f"length {self.length:g} cannot be walked in {self.steps} steps"
        return ""


def _status(text: str) -> str:
    return Status(text).value


_PARSE: dict[str, Any] = {
    "suite": str,
    "instance": int,
    "planner": str,
    "status": _status,
    "length": float,
    "time_s": float,
    "explored": int,
    "steps": int,
    "turns": int,
    "replans": int,
    "waits": int,
}
"""How each column of ``instances.csv`` is read."""


@dataclass(frozen=True, kw_only=True)
class PlannerMetrics:
    """One planner's aggregate over a suite (a row of the paper's tables).

    Attributes:
        planner: planner name.
        suite: suite name.
        n: instances run.
        solved: instances solved.
        sr_pct: success rate (%).
        apl_mean: mean path length over successes (cells; NaN without successes).
        apl_sd: SD of the path length over successes, ``ddof = 1`` (NaN with < 2 successes).
        time_s: mean wall time per instance (s).
        explored_mean: mean node expansions per instance.
        explored_sd: SD of node expansions, ``ddof = 1``.
        steps_mean: mean executed moves over successes.
        turns_mean: mean direction changes over successes.
        collisions: instances that ended in a collision (scenes).
        waits_mean: mean STOP actions per instance (scenes).
        apl_p: significance mark against the reference (see :mod:`imipath.evaluation.stats`).
    """

    planner: str
    suite: str
    n: int
    solved: int
    sr_pct: float
    apl_mean: float
    apl_sd: float
    time_s: float
    explored_mean: float
    explored_sd: float
    steps_mean: float
    turns_mean: float
    collisions: int = 0
    waits_mean: float = 0.0
    apl_p: str = ""


def _mean(values: Sequence[float]) -> float:
    return float(np.mean(values)) if len(values) else math.nan


def _sd(values: Sequence[float]) -> float:
    return float(np.std(values, ddof=1)) if len(values) >= 2 else math.nan


def summarize(records: Sequence[InstanceRecord]) -> PlannerMetrics:
    """Aggregate the records of one planner on one suite (rules in the module docstring).

    Raises:
        ConfigError: no records, or records of several planners or suites.
    """
    if not records:
        raise ConfigError("cannot summarise an empty list of records")
    planners = {r.planner for r in records}
    suites = {r.suite for r in records}
    if len(planners) != 1 or len(suites) != 1:
        raise ConfigError(
            f"summarize takes the records of one planner on one suite, got planners "
            f"{sorted(planners)} on suites {sorted(suites)}"
        )
    wins = [r for r in records if r.solved]
    lengths = [r.length for r in wins]
    explored = [float(r.explored) for r in records]
    return PlannerMetrics(
        planner=records[0].planner,
        suite=records[0].suite,
        n=len(records),
        solved=len(wins),
        sr_pct=100.0 * len(wins) / len(records),
        apl_mean=_mean(lengths),
        apl_sd=_sd(lengths),
        time_s=_mean([r.time_s for r in records]),
        explored_mean=_mean(explored),
        explored_sd=_sd(explored),
        steps_mean=_mean([float(r.steps) for r in wins]),
        turns_mean=_mean([float(r.turns) for r in wins]),
        collisions=sum(r.status == Status.COLLISION.value for r in records),
        waits_mean=_mean([float(r.waits) for r in records]),
    )


# --- POGEMA's metrics (the pogema-* suites) ----------------------------------------------------

POGEMA_METRICS = "pogema"
"""The column set of a suite whose tables carry POGEMA's metrics (``SuiteSpec.metrics``)."""

METRIC_SETS: tuple[str, ...] = ("", POGEMA_METRICS)
"""Every column set a suite may name (``""``: the paper's columns only)."""

POGEMA_COLUMNS: tuple[str, ...] = ("isr", "csr", "soc_mean", "makespan_mean", "step_budget")
"""The columns ``summary.csv`` adds for a POGEMA suite, after :data:`SUMMARY_COLUMNS
<imipath.evaluation.report.SUMMARY_COLUMNS>`."""


def check_metric_set(name: str) -> str:
    """``name`` if it is one of :data:`METRIC_SETS`.

    Raises:
        ConfigError: any other name.
    """
    if name not in METRIC_SETS:
        raise ConfigError(
            f"unknown metric columns {name!r}; known: {', '.join(repr(m) for m in METRIC_SETS)}"
        )
    return name


def pogema_soc(record: InstanceRecord, step_budget: int | None) -> float:
    """POGEMA's sum of costs of a one-agent episode, from its record (actions).

    pogema 1.4.0 ``SumOfCostsAndMakespanMetric._compute_stats`` (``pogema/wrappers/metrics.py``)
    keeps, per agent, the 0-based index of the step from which it stays on its target (the
    last step when the episode ends first) and reports ``SoC = sum(index) + num_agents``:
    for one agent, the actions taken until it reaches its target, waits included
    (``record.steps``), or the whole budget (``max_episode_steps``) when it never does. With
    one agent, its ``makespan = max(index) + 1`` is the same number.

    Args:
        record: one episode's row.
        step_budget: the episode's step budget (the planner's ``max_steps``), or None when the
            planner runs no episode (an offline search).

    Returns:
        The SoC; NaN for a failure without a budget.
    """
    if record.solved:
        return float(record.steps)
    return math.nan if step_budget is None else float(step_budget)


@dataclass(frozen=True, kw_only=True)
class PogemaMetrics:
    """One planner's POGEMA metrics over a single-agent suite (means over episodes).

    Attributes:
        planner: planner name.
        n: episodes.
        isr: POGEMA's ISR (agents on target / agents, mean over episodes, in [0, 1]); with one
            agent, the success rate.
        csr: POGEMA's CSR (episodes where every agent is on target); with one agent, = ISR.
        soc_mean: mean :func:`pogema_soc` (actions; NaN when a failure has no budget).
        makespan_mean: mean makespan; with one agent, = ``soc_mean``.
        step_budget: the budget a failed episode counts (actions), or None.
    """

    planner: str
    n: int
    isr: float
    csr: float
    soc_mean: float
    makespan_mean: float
    step_budget: int | None


def pogema_metrics(records: Sequence[InstanceRecord], step_budget: int | None) -> PogemaMetrics:
    """POGEMA's metrics of one planner's single-agent episodes, from their records.

    Raises:
        ConfigError: no records, or records of several planners.
    """
    if not records:
        raise ConfigError("cannot summarise an empty list of records")
    planners = {r.planner for r in records}
    if len(planners) != 1:
        raise ConfigError(f"pogema_metrics takes one planner's records, got {sorted(planners)}")
    isr = sum(r.solved for r in records) / len(records)
    soc = _mean([pogema_soc(r, step_budget) for r in records])
    return PogemaMetrics(
        planner=records[0].planner,
        n=len(records),
        isr=isr,
        csr=isr,
        soc_mean=soc,
        makespan_mean=soc,
        step_budget=step_budget,
    )
