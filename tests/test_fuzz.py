"""The short profile of ``benchmarks/fuzz.py``: one map per registered planner, no failure."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from imipath.planners import PlanResult, Status, available_planners

FUZZ = Path(__file__).resolve().parents[1] / "benchmarks" / "fuzz.py"


@pytest.fixture(scope="module")
def fuzz() -> ModuleType:
    spec = importlib.util.spec_from_file_location("imipath_fuzz", FUZZ)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def test_every_planner_on_small_maps_gives_legal_results(fuzz: ModuleType) -> None:
    names = available_planners()
    report = fuzz.fuzz(0, len(names), sizes=(5, 16))
    assert report.failures == []
    assert report.exceptions == 0 and report.invalid == 0
    assert set(report.per_planner) == set(names)
    assert report.refused == report.maps == len(names)  # every invalid query was refused
    assert sum(report.statuses.values()) == 2 * len(names)


def test_maps_cover_the_sizes_and_do_not_depend_on_the_count(fuzz: ModuleType) -> None:
    sides = set()
    for child in np.random.SeedSequence(5).spawn(40):
        _, grid = fuzz.draw_map(np.random.default_rng(child), (5, 64))
        sides.update(grid.shape)
        assert (~grid).sum() >= 2
    assert min(sides) < 11 and max(sides) > 40
    a = fuzz.fuzz(3, 2, sizes=(5, 8), planners=["astar_global"])
    b = fuzz.fuzz(3, 1, sizes=(5, 8), planners=["astar_global"], start=1)
    assert a.queries == 6 and b.queries == 3 and b.failures == []


def result(path: list[tuple[int, int]], status: Status = Status.SOLVED, **kw: float) -> PlanResult:
    from imipath.grid.paths import path_length

    return PlanResult(
        status=status,
        path=tuple(path),
        length=float(kw["length"]) if "length" in kw else path_length(path),
        explored=0,
        steps=int(kw.get("steps", len(path) - 1)),
        time_s=0.0,
        planner="test",
    )


@pytest.mark.parametrize(
    ("path", "status", "extra", "complete", "reason"),
    [
        ([(0, 0), (1, 1), (2, 1)], Status.SOLVED, {}, False, "cuts a corner"),
        ([(0, 0), (2, 0), (2, 1)], Status.SOLVED, {"length": 3.0}, False, "not a single move"),
        ([(1, 0), (2, 0)], Status.SOLVED, {}, False, "starts at"),
        ([(0, 0), (1, 0)], Status.SOLVED, {}, False, "ends at"),
        ([(0, 0), (1, 0), (2, 0), (2, 1)], Status.SOLVED, {"length": 1.0}, False, "length"),
        ([(0, 0), (1, 0), (2, 0), (2, 1)], Status.SOLVED, {"steps": 9}, False, "steps"),
        ([(0, 0)], Status.MAX_STEPS, {}, True, "complete planner"),
    ],
)
def test_the_checker_rejects_bad_results(
    fuzz: ModuleType,
    path: list[tuple[int, int]],
    status: Status,
    extra: dict[str, float],
    complete: bool,
    reason: str,
) -> None:
    grid = np.zeros((3, 3), dtype=bool)
    grid[0, 1] = True
    query = fuzz.Query("random", (0, 0), (2, 1), True)

    def why(res: PlanResult, *, complete: bool) -> str | None:
        out: str | None = fuzz.check_result(
            grid, query, res, corner_cutting=False, reachable=True, complete=complete
        )
        return out

    reason_given = why(result(path, status, **extra), complete=complete)
    assert reason_given is not None and reason in reason_given
    assert why(result([(0, 0), (1, 0), (2, 0), (2, 1)]), complete=True) is None


@pytest.mark.parametrize(("target", "count"), [("specs", 40), ("scenes", 40), ("bench", 12)])
def test_hostile_inputs_are_refused_with_a_typed_error_or_work(
    fuzz: ModuleType, target: str, count: int
) -> None:
    report = fuzz.fuzz_inputs(target, 0, count)
    assert report.failures == []
    assert report.cases == count and report.accepted > 0 and report.refused > 0


def test_a_stall_and_a_proof_are_told_apart(fuzz: ModuleType) -> None:
    grid = np.zeros((3, 3), dtype=bool)
    query = fuzz.Query("random", (0, 0), (2, 2), True)

    def why(status: Status, reachable: bool) -> str | None:
        out: str | None = fuzz.check_result(
            grid, query, result([(0, 0)], status), corner_cutting=False, reachable=reachable,
            complete=False,
        )  # fmt: skip
        return out

    assert "stalled" in str(why(Status.NO_PATH, True))
    assert "no_path" in str(why(Status.STALLED, False))
    assert why(Status.STALLED, True) is None and why(Status.NO_PATH, False) is None
