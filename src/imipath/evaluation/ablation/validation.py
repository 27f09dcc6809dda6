"""The validation instances and the reference's outcomes on them (kept in ``validation.json``)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from imipath.data.generate import GenerateConfig, draw_instance
from imipath.errors import QueryError
from imipath.evaluation.ablation.protocol import REFERENCE, Protocol, read_study_json
from imipath.evaluation.ablation.win_ratio import Outcome
from imipath.files import write_json
from imipath.grid.core import Cell
from imipath.planners.registry import make_planner
from imipath.planners.result import Status

Query = tuple[np.ndarray, Cell, Cell]


def validation_queries(protocol: Protocol) -> list[Query]:
    """The WR instances: the first ``protocol.instances`` maps (with their queries) of the
    validation seed stream of the datasets (split ``val``, shard 0), which no dataset trains on.
    The same for every expert (the expert does not enter the map draw)."""
    config = GenerateConfig(samples=1, seed=protocol.data_seed, sizes=protocol.sizes)
    out: list[Query] = []
    j = 0
    while len(out) < protocol.instances:
        try:
            inst, _ = draw_instance(config, "val", 0, j)
        except QueryError:
            j += 1
            continue
        out.append((inst.grid, inst.start, inst.goal))
        j += 1
    return out


def rollouts(planner: Any, queries: Sequence[Query]) -> list[Outcome]:
    """One closed-loop episode of ``planner`` per query (seed 0)."""
    out = []
    for grid, start, goal in queries:
        result = planner.plan(grid, start, goal, rng=np.random.default_rng(0))
        out.append(Outcome(result.status == Status.SOLVED, float(result.length)))
    return out


def _outcomes_json(outcomes: Sequence[Outcome]) -> list[list[Any]]:
    return [[o.solved, o.length] for o in outcomes]


def _outcomes_of(rows: Iterable[Sequence[Any]]) -> list[Outcome]:
    return [Outcome(bool(s), float(n)) for s, n in rows]


def reference_outcomes(out: Path, protocol: Protocol) -> list[Outcome]:
    """The reference's outcomes on the validation instances (computed once, kept in
    ``validation.json``)."""
    path = out / "validation.json"
    if path.is_file():
        data = read_study_json(path)
        if data.get("protocol") == protocol.to_dict() and data.get("reference") == REFERENCE:
            return _outcomes_of(data["outcomes"])
    outcomes = rollouts(make_planner(REFERENCE), validation_queries(protocol))
    write_json(
        path,
        {
            "protocol": protocol.to_dict(),
            "reference": REFERENCE,
            "outcomes": _outcomes_json(outcomes),
        },
    )
    return outcomes
