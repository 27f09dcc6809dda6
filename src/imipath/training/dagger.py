"""DAgger for the closed-loop STAPNet policy (beyond the paper).

One round: roll the current learner out exactly as it is evaluated (the ``stapnet`` planner's
decision rule through :func:`~imipath.planners.engine.online.run_episode`, the network's encoder,
memory ``"none"``, the 11x11 view; the caller passes that episode as a
:data:`~imipath.training.episodes.LearnerEpisode`) on fresh training maps, and label every state
it visited with the optimal moves of the exact cost-to-go field of the goal (Dijkstra on the full
map). The states show the learner its own mistakes (loops, dead ends) with the move an oracle
would make there.
The labelled states are stored as one more shard and aggregated with the demonstrations for the
warm-started retraining (:mod:`imipath.training.trainer`).

Seeds: map ``j`` of round ``r`` under the run seed ``S`` uses
``SeedSequence([DAGGER_SEED_TAG, S, r], spawn_key=(j,))`` with ``DAGGER_SEED_TAG = 0xDA66``,
distinct from the demonstration tag ``0x7EA1`` and from the evaluation tag ``0xE7A1``, so the
rollout maps are training maps and never benchmark maps.

Storage: the data package's datasets are written once, so the rounds go to a separate dataset
folder, ``RUN/dagger/``, readable with :func:`imipath.data.open_dataset` (a ``train`` split,
shard ``r`` = round ``r``, and a manifest of the same format). The expert move of a DAgger sample
is its lowest-index optimal move (what a one-hot target would use); its mask holds all of them.
"""

from __future__ import annotations

import dataclasses
import logging
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from imipath.data.demonstrations import optimal_move_masks
from imipath.data.shards import (
    MANIFEST,
    MAP_COLUMNS,
    ShardArrays,
    ShardRecord,
    manifest_header,
    pack_observations,
    read_json,
    store_shard,
)
from imipath.errors import DatasetError, QueryError
from imipath.files import file_sha256, write_json
from imipath.grid.sampling import Instance, generate_instance
from imipath.prior import Prior
from imipath.search.dijkstra import distance_field
from imipath.training.episodes import EpisodeResult, LearnerEpisode

logger = logging.getLogger(__name__)

DAGGER_SEED_TAG = 0xDA66
"""First entropy word of every DAgger rollout map seed (never the evaluation tag 0xE7A1)."""

DAGGER_FOLDER = "dagger"
"""Sub-folder of a run that holds the aggregated DAgger samples."""

MEMORY = "none"
"""Knowledge mode of the rollouts: the paper's, the one the ``stapnet`` planner is evaluated in."""


@dataclass(frozen=True, kw_only=True)
class RoundStats:
    """What one DAgger round collected.

    Attributes:
        round: the round index (1-based).
        episodes: rollouts run.
        solved: rollouts that reached the goal within the step budget.
        samples: labelled states collected.
        mean_steps: mean moves per rollout.
        suboptimal: share of the learner's moves that were not optimal.
    """

    round: int
    episodes: int
    solved: int
    samples: int
    mean_steps: float
    suboptimal: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict of every field."""
        return dataclasses.asdict(self)


def rollout_seed(seed: int, round_index: int, j: int) -> np.random.SeedSequence:
    """Seed of map ``j`` of round ``round_index`` (see the module docstring)."""
    return np.random.SeedSequence([DAGGER_SEED_TAG, int(seed), int(round_index)], spawn_key=(j,))


def _first_bits(masks: np.ndarray) -> np.ndarray:
    """Lowest set bit of each uint8 mask (0 for an empty mask)."""
    bits = np.unpackbits(masks.reshape(-1, 1), axis=1, bitorder="little").astype(bool)
    return np.where(bits.any(axis=1), bits.argmax(axis=1), 0).astype(np.uint8)


def collect_round(
    prior: Prior,
    *,
    seed: int,
    round_index: int,
    episodes: int,
    sizes: tuple[int, int],
    families: Sequence[str],
    episode: LearnerEpisode,
    max_steps_factor: float = 4.0,
    min_distance: float = 1.0 / 3.0,
    corner_cutting: bool = False,
    progress: Callable[[int], None] | None = None,
) -> tuple[ShardArrays, RoundStats]:
    """Roll the learner out on ``episodes`` fresh maps and label the visited states.

    Args:
        prior: the learner (its encoder is the evaluation encoder).
        seed: the run seed ``S``.
        round_index: the round ``r`` (>= 1).
        episodes: number of rollouts.
        sizes: ``(low, high)`` map sides, inclusive.
        families: map families, cycled (``families[j % len]``).
        episode: runs the learner's planner in closed loop (e.g.
            :func:`imipath.planners.stapnet.learner_episode`).
        max_steps_factor: a rollout stops after ``factor * side`` moves.
        min_distance: smallest start-goal octile distance as a fraction of the side.
        corner_cutting: the diagonal-move rule.
        progress: called with 1 after each rollout.

    Returns:
        ``(arrays, stats)``: the samples in stored form (map ids ``r << 32 | j``) and statistics.
    """
    obs_parts: list[np.ndarray] = []
    mask_parts: list[np.ndarray] = []
    step_parts: list[np.ndarray] = []
    id_parts: list[np.ndarray] = []
    rows: list[list[int]] = []
    solved = steps_total = bad_moves = 0
    for j in range(episodes):
        rng = np.random.default_rng(rollout_seed(seed, round_index, j))
        family = families[j % len(families)]
        side = int(rng.integers(sizes[0], sizes[1] + 1))
        rollout = _rollout(
            prior,
            family,
            side,
            episode=episode,
            rng=rng,
            min_distance=min_distance * side,
            max_steps=max(1, int(max_steps_factor * side)),
            corner_cutting=corner_cutting,
        )
        if rollout is None:
            continue
        inst, result, record = rollout
        if progress is not None:
            progress(1)
        if not record:
            continue
        cells = np.asarray(result.path[: len(record)], dtype=np.int64)
        field = distance_field(inst.grid, inst.goal, corner_cutting=corner_cutting)
        masks = optimal_move_masks(inst.grid, field, cells, corner_cutting=corner_cutting)
        bad_moves += _suboptimal_moves(field, result.path)
        keep = masks > 0
        n = int(keep.sum())
        solved += int(result.solved)
        steps_total += result.steps
        if n == 0:
            continue
        ident = (round_index << 32) | j
        obs_parts.append(np.stack(record)[keep])
        mask_parts.append(masks[keep])
        step_parts.append(np.flatnonzero(keep).astype(np.int32))
        id_parts.append(np.full(n, ident, dtype=np.int64))
        rows.append([ident, list(families).index(family), *inst.shape, *inst.start, *inst.goal, n])
    if not obs_parts:
        raise DatasetError(
            f"DAgger round {round_index} collected no samples from {episodes} rollouts; "
            "raise dagger_episodes, or choose dagger_sizes and families on which queries "
            "can be drawn"
        )
    obs = np.concatenate(obs_parts)
    masks = np.concatenate(mask_parts)
    bits, history = pack_observations(obs)
    arrays = ShardArrays(
        bits=bits,
        history=history,
        moves=_first_bits(masks),
        masks=masks,
        steps=np.concatenate(step_parts),
        map_ids=np.concatenate(id_parts),
        maps=np.array(rows, dtype=np.int64).reshape(-1, len(MAP_COLUMNS)),
    )
    stats = RoundStats(
        round=round_index,
        episodes=episodes,
        solved=solved,
        samples=len(arrays),
        mean_steps=steps_total / max(episodes, 1),
        suboptimal=bad_moves / max(steps_total, 1),
    )
    return arrays, stats


def _rollout(
    prior: Prior,
    family: str,
    side: int,
    *,
    episode: LearnerEpisode,
    rng: np.random.Generator,
    min_distance: float,
    max_steps: int,
    corner_cutting: bool,
) -> tuple[Instance, EpisodeResult, list[np.ndarray]] | None:
    """One closed-loop episode of the learner on a fresh ``side x side`` map of ``family``.

    Returns:
        ``(instance, result, observations)``, the observations ``(4, W, W)`` the learner decided
        on, in order; None when no query at least ``min_distance`` cells apart could be drawn.
    """
    try:
        inst = generate_instance(
            family, side, rng=rng, min_distance=min_distance, corner_cutting=corner_cutting
        )
    except QueryError:
        return None
    record: list[np.ndarray] = []
    result = episode(
        prior,
        inst.grid,
        inst.start,
        inst.goal,
        memory=MEMORY,
        max_steps=max_steps,
        corner_cutting=corner_cutting,
        record=record,
    )
    return inst, result, record


def _suboptimal_moves(field: np.ndarray, path: Sequence[tuple[int, int]]) -> int:
    """How many moves of ``path`` do not descend the cost-to-go ``field`` ``(H, W)`` optimally."""
    if len(path) < 2:
        return 0
    cells = np.asarray(path, dtype=np.int64)
    taken = np.diff(cells, axis=0)
    here = field[cells[:-1, 0], cells[:-1, 1]]
    there = field[cells[1:, 0], cells[1:, 1]]
    step_cost = np.where(np.abs(taken).sum(axis=1) == 2, np.sqrt(2.0), 1.0)
    return int((np.abs(step_cost + there - here) > 1e-9 * np.maximum(here, 1)).sum())


def _manifest(
    encoding: dict[str, Any], families: Sequence[str], records: list[dict[str, Any]]
) -> dict[str, Any]:
    return {
        **manifest_header(),
        "source": "dagger",
        "config": {"families": list(families), "memory": MEMORY},
        "encoding": dict(encoding),
        "seed_rule": (
            f"map j of round r: SeedSequence([{DAGGER_SEED_TAG:#x}, seed, r], spawn_key=(j,)); "
            "map_id = r << 32 | j"
        ),
        "splits": {
            "train": {
                "samples": sum(r["samples"] for r in records),
                "maps": sum(r["maps"] for r in records),
                "shards": records,
            }
        },
    }


def existing_rounds(folder: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The shard records of the rounds already stored in ``folder`` (empty when none)."""
    path = Path(folder) / MANIFEST
    if not path.is_file():
        return []
    manifest = read_json(path)
    return list(manifest.get("splits", {}).get("train", {}).get("shards", []))


def store_round(
    folder: str | os.PathLike[str],
    arrays: ShardArrays,
    stats: RoundStats,
    *,
    encoding: dict[str, Any],
    families: Sequence[str],
    fingerprint: str,
) -> ShardRecord:
    """Write round ``stats.round`` as shard ``round - 1`` of ``folder`` and update its manifest.

    Rounds must be stored in order; a round stored before is replaced (with those after it).
    """
    root = Path(folder)
    root.mkdir(parents=True, exist_ok=True)
    index = stats.round - 1
    records = [r for r in existing_rounds(root) if int(r["index"]) < index]
    if len(records) != index:
        raise DatasetError(
            f"DAgger round {stats.round} stored before round {len(records) + 1}; "
            f"store the rounds of {root} in order, from round 1"
        )
    info = store_shard(
        root,
        arrays,
        fov=int(encoding["fov"]),
        split="train",
        index=index,
        fingerprint=fingerprint,
        stats=stats.to_dict(),
    )
    write_json(root / MANIFEST, _manifest(encoding, families, [*records, info["record"]]))
    return ShardRecord.from_dict(info["record"])


def verify_rounds(folder: str | os.PathLike[str], rounds: int) -> bool:
    """Whether ``folder`` holds exactly ``rounds`` intact rounds (for resuming)."""
    records = existing_rounds(folder)
    if len(records) != rounds:
        return False
    for r in records:
        path = Path(folder) / r["file"]
        if not path.is_file() or file_sha256(path) != r["sha256"]:
            return False
    return True


__all__ = [
    "DAGGER_FOLDER",
    "DAGGER_SEED_TAG",
    "MEMORY",
    "RoundStats",
    "collect_round",
    "existing_rounds",
    "rollout_seed",
    "store_round",
    "verify_rounds",
]
