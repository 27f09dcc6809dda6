"""benchmarks/long_queries.py: the episodes file a long-query table is built and resumed from."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture
def lq(monkeypatch: pytest.MonkeyPatch) -> Any:
    monkeypatch.syspath_prepend(str(BENCHMARKS))
    import long_queries

    return long_queries


def _episode(lq: Any, **changes: Any) -> Any:
    base = dict(
        planner="astar_local", label="AR0011SR", solved=True, length=412.25, optimum=400.5,
        steps=390, explored=12345, ms_p50=0.25, ms_p99=3.5, ms_mean=0.75, peak_mb=180.0,
        wall_s=1.5, row=3,
    )  # fmt: skip
    return lq.Episode(**{**base, **changes})


def test_episodes_round_trip_and_the_last_line_of_a_key_wins(lq: Any, tmp_path: Path) -> None:
    path = tmp_path / "eps.csv"
    assert lq.read_episodes(path) == {}
    first = _episode(lq)
    other = _episode(lq, planner="dstar_lite", solved=False, length=float("inf"), row=0)
    again = _episode(lq, length=500.0)
    for ep in (first, other, again):
        lq.append_episode(path, ep)
    got = lq.read_episodes(path)
    assert got == {("astar_local", "AR0011SR", 3): again, ("dstar_lite", "AR0011SR", 0): other}
    assert path.read_text().count("planner,") == 1  # one header
    assert [f.name for f in dataclasses.fields(lq.Episode)] == lq.FIELDS


def test_a_torn_last_line_is_left_out_so_its_episode_runs_again(lq: Any, tmp_path: Path) -> None:
    path = tmp_path / "eps.csv"
    lq.append_episode(path, _episode(lq, row=0))
    lq.append_episode(path, _episode(lq, row=1))
    text = path.read_text()
    path.write_text(text[: text.rindex(",")])  # stopped while writing the second line
    assert set(lq.read_episodes(path)) == {("astar_local", "AR0011SR", 0)}


def test_an_episode_is_a_bench_row_of_its_row(lq: Any) -> None:
    record = _episode(lq).record()
    assert (record.instance, record.planner, record.solved) == (3, "astar_local", True)
    assert (record.length, record.explored, record.time_s) == (412.25, 12345, 1.5)
    assert not _episode(lq, solved=False).record().solved
