"""The validation instances, and the outcomes on them of the reference and of the ImiPath
curve's prior-free twin (kept in ``validation.json``)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from imipath.data.generate import GenerateConfig, draw_instance
from imipath.errors import QueryError
from imipath.evaluation.ablation.protocol import REFERENCE, TWIN, Protocol, read_study_json
from imipath.evaluation.ablation.win_ratio import Outcome
from imipath.files import write_json
from imipath.grid.core import Cell
from imipath.planners.engine.registry import make_planner
from imipath.planners.engine.result import Status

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


BASELINES: dict[str, str] = {"reference": REFERENCE, "twin": TWIN}
"""The untrained planners of ``validation.json``: role -> planner (their outcomes are kept
under ``outcomes`` and ``twin_outcomes``)."""

_OUTCOME_KEYS = {"reference": "outcomes", "twin": "twin_outcomes"}


def _baselines(out: Path, protocol: Protocol) -> dict[str, Any]:
    """``validation.json``, with the outcomes of every :data:`BASELINES` planner (those
    missing, or from another protocol, are rolled out and written)."""
    path = out / "validation.json"
    data: dict[str, Any] = {}
    if path.is_file():
        data = read_study_json(path)
        if data.get("protocol") != protocol.to_dict():
            data = {}
    missing = [
        role
        for role, planner in BASELINES.items()
        if data.get(role) != planner or _OUTCOME_KEYS[role] not in data
    ]
    if missing:
        queries = validation_queries(protocol)
        data["protocol"] = protocol.to_dict()
        for role in missing:
            data[role] = BASELINES[role]
            outcomes = rollouts(make_planner(BASELINES[role]), queries)
            data[_OUTCOME_KEYS[role]] = _outcomes_json(outcomes)
        write_json(path, data)
    return data


def reference_outcomes(out: Path, protocol: Protocol) -> list[Outcome]:
    """The reference's outcomes on the validation instances (computed once, kept in
    ``validation.json``)."""
    return _outcomes_of(_baselines(out, protocol)["outcomes"])


def twin_outcomes(out: Path, protocol: Protocol) -> list[Outcome]:
    """The prior-free twin's (:data:`TWIN`) outcomes on the validation instances (computed
    once, kept in ``validation.json``; a file written before the twin was kept gains them)."""
    return _outcomes_of(_baselines(out, protocol)["twin_outcomes"])
