"""The extending guide's code runs: docs/extending.md shows examples/extending/ as it is.

The example planner and prior are registered from outside the package (at run time, and through
the entry points of the example plugin package), made by spec, pass the planner contract (path
checker, no peeking, fuzz) and run in ``run_bench`` and ``imipath bench``; the example map format
registers and is read by ``load_map`` and ``imipath plan``.
"""

from __future__ import annotations

import csv
import importlib.util
import os
import re
import subprocess
import sys
import tomllib
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from test_no_peeking import check_no_peeking

import imipath
from imipath.cli.main import main
from imipath.errors import ConfigError
from imipath.grid import formats
from imipath.grid.formats import parse_ascii
from imipath.grid.moves import MOVES
from imipath.grid.paths import check_path
from imipath.planners import make_planner, register
from imipath.planners.engine.registry import PLANNERS
from imipath.prior import PRIORS, resolve
from imipath.prior import registry as prior_registry

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples" / "extending"
GUIDE = ROOT / "docs" / "extending.md"
INCLUDE = re.compile(r"<!-- include: (\S+) -->\n```\w*\n(.*?)```", flags=re.S)

GRID = parse_ascii("""
.........
.#######.
.........
""")


@pytest.fixture
def examples(monkeypatch: pytest.MonkeyPatch) -> Iterator[tuple[ModuleType, ModuleType]]:
    """The example modules, importable; the registries are restored afterwards."""
    monkeypatch.syspath_prepend(str(EXAMPLES))
    for registry in (PLANNERS, PRIORS):
        monkeypatch.setattr(registry, "_entries", dict(registry._entries))
        monkeypatch.setattr(registry, "_plugins_loaded", registry._plugins_loaded)
    prior_registry._named.cache_clear()
    import direction_prior
    import greedy_planner

    register("greedy_local", greedy_planner.GreedyLocal)
    PRIORS.register("goal_direction", direction_prior.GoalDirectionPrior)
    yield greedy_planner, direction_prior
    prior_registry._named.cache_clear()


def test_the_guide_shows_the_example_files() -> None:
    blocks = INCLUDE.findall(GUIDE.read_text(encoding="utf-8"))
    shown = {name for name, _ in blocks}
    assert shown == {f"examples/extending/{p.name}" for p in EXAMPLES.iterdir() if p.is_file()}
    for name, text in blocks:
        assert text == (ROOT / name).read_text(encoding="utf-8"), f"{name} differs from the guide"


def test_the_planner_is_made_by_spec_and_plans(examples: tuple[ModuleType, ModuleType]) -> None:
    planner = make_planner("greedy_local@weight=2")
    assert planner.name == "greedy_local@weight=2"
    result = planner.plan(GRID, (0, 0), (2, 8))
    assert result.planner == "greedy_local@weight=2" and result.solved
    check_path(GRID, result.path, (0, 0), (2, 8))
    # weight 1 is A* inside the window; the whole map fits in it, so the path is optimal
    optimal = make_planner("astar_global").plan(GRID, (0, 0), (2, 8)).length
    assert make_planner("greedy_local@weight=1").plan(GRID, (0, 0), (2, 8)).length == optimal
    with pytest.raises(ConfigError, match="weight must be"):
        make_planner("greedy_local@weight=0.5")
    with pytest.raises(ConfigError, match="its options are"):
        make_planner("greedy_local@wieght=2")


@pytest.mark.parametrize("seed", range(3))
def test_the_planner_does_not_peek(examples: tuple[ModuleType, ModuleType], seed: int) -> None:
    check_no_peeking(make_planner("greedy_local", fov=7), seed)


def test_the_planner_passes_the_fuzz_harness(examples: tuple[ModuleType, ModuleType]) -> None:
    spec = importlib.util.spec_from_file_location("imipath_fuzz", ROOT / "benchmarks" / "fuzz.py")
    assert spec is not None and spec.loader is not None
    fuzz = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = fuzz
    spec.loader.exec_module(fuzz)
    report = fuzz.fuzz(0, 8, sizes=(5, 16), planners=["greedy_local"])
    assert report.failures == [] and report.exceptions == 0 and report.maps == 8


def test_the_prior_points_at_the_goal_cue(examples: tuple[ModuleType, ModuleType]) -> None:
    _, direction_prior = examples
    obs = np.zeros((3, 4, 11, 11), dtype=np.float32)
    obs[0, 2, 5, 10] = 1.0  # cue east of the agent
    obs[1, 2, 0, 0] = 1.0  # cue north-west
    obs[2, 2, 5, 5] = 1.0  # cue on the agent's cell
    phi = direction_prior.GoalDirectionPrior(kappa=4.0).probs(obs)
    assert phi.shape == (3, 8) and phi.dtype == np.float32
    np.testing.assert_allclose(phi.sum(axis=1), 1.0, rtol=1e-6)
    assert tuple(MOVES[phi[0].argmax()]) == (0, 1)
    assert tuple(MOVES[phi[1].argmax()]) == (-1, -1)
    np.testing.assert_allclose(phi[2], 1 / 8, rtol=1e-6)
    assert isinstance(resolve("goal_direction@kappa=4"), direction_prior.GoalDirectionPrior)
    with pytest.raises(ConfigError, match="kappa"):
        resolve("goal_direction@kappa=-1")


@pytest.mark.parametrize(
    "spec",
    [
        "imipath_astar_local@model=goal_direction",
        "imipath_pfaco_light@model=goal_direction",
        "stapnet@model=goal_direction",
    ],
)
def test_the_prior_guides_the_learned_planners(
    examples: tuple[ModuleType, ModuleType], spec: str
) -> None:
    result = make_planner(spec).plan(GRID, (0, 0), (2, 8), rng=np.random.default_rng(0))
    assert result.planner == spec and result.solved
    check_path(GRID, result.path, (0, 0), (2, 8))


@pytest.mark.parametrize("seed", range(2))
def test_the_prior_guided_planner_does_not_peek(
    examples: tuple[ModuleType, ModuleType], seed: int
) -> None:
    planner = make_planner("imipath_astar_local", fov=7, model="goal_direction@fov=7")
    check_no_peeking(planner, seed)


def test_run_bench_with_plugins(
    examples: tuple[ModuleType, ModuleType], monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    import run_bench_with_plugins

    summary = run_bench_with_plugins.main(str(tmp_path), limit=3)
    assert [r.planner for r in summary.rows] == run_bench_with_plugins.PLANNERS
    assert all(r.n == 3 for r in summary.rows)
    with (tmp_path / "instances.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 3 * len(run_bench_with_plugins.PLANNERS)
    assert {r["planner"] for r in rows} == set(run_bench_with_plugins.PLANNERS)


def test_the_plugin_package_reaches_imipath_bench(tmp_path: Path) -> None:
    """The plugin's entry points, installed as pip would (a dist-info folder on the path)."""
    project = tomllib.loads((EXAMPLES / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    dist = tmp_path / "site" / f"{project['name'].replace('-', '_')}-{project['version']}.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text(
        f"Metadata-Version: 2.1\nName: {project['name']}\nVersion: {project['version']}\n"
    )
    (dist / "entry_points.txt").write_text(
        "".join(
            f"[{group}]\n" + "".join(f"{k} = {v}\n" for k, v in eps.items())
            for group, eps in project["entry-points"].items()
        )
    )
    src = Path(imipath.__file__).resolve().parents[1]
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(tmp_path / "site"), str(EXAMPLES), str(src)]),
    }
    planners = "astar_local,greedy_local@weight=2,imipath_astar_local@model=goal_direction"
    out = tmp_path / "bench"
    proc = subprocess.run(
        [sys.executable, "-m", "imipath", "bench", "--suite", "small", "--limit", "3"]
        + ["--planners", planners, "--out", str(out), "--workers", "2", "--no-progress"],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    for name in planners.split(","):
        assert f"| {name} |" in proc.stdout
    with (out / "instances.csv").open(newline="") as fh:
        assert len(list(csv.DictReader(fh))) == 9


def test_more_components_register_a_family_a_suite_and_a_config(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from imipath.evaluation.suites import SUITES
    from imipath.grid.generators import FAMILIES, generate_map
    from imipath.model.stapnet.config import MODEL_CONFIGS, named_config

    monkeypatch.syspath_prepend(str(EXAMPLES))
    for registry in (FAMILIES, SUITES, MODEL_CONFIGS):
        monkeypatch.setattr(registry, "_entries", dict(registry._entries))
    import more_components

    summary = more_components.main(str(tmp_path / "bench"))
    assert [m.sr_pct for m in summary.rows] == [100.0, 100.0]
    grid = generate_map("corridors", 20, rng=np.random.default_rng(0), walls=4)
    assert grid.shape == (20, 20) and grid.sum() == 4 * 19  # four walls, one door each
    assert named_config("tiny").d_model == 16


def test_a_map_format_registers_from_outside(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(formats, "FORMATS", dict(formats.FORMATS))
    monkeypatch.syspath_prepend(str(EXAMPLES))
    monkeypatch.delitem(sys.modules, "csv_format", raising=False)
    import csv_format  # registers "csv"

    assert formats.FORMATS["csv"].read is csv_format.read_csv
    path = formats.save_map(tmp_path / "m.csv", GRID)
    assert formats.detect_format(path) == "csv"
    np.testing.assert_array_equal(formats.load_map(path), GRID)
    assert "csv (.csv)" in formats.map_help()
    assert main(["plan", "--map", str(path), "--start", "0,0", "--goal", "2,8"]) == 0
    assert "solved" in capsys.readouterr().out


def test_a_network_registers_exports_and_guides_a_planner(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    pytest.importorskip("torch")
    pytest.importorskip("onnx")
    from imipath.errors import CheckpointError
    from imipath.model import registry as model_registry

    monkeypatch.setattr(model_registry, "NETWORKS", dict(model_registry.NETWORKS))
    monkeypatch.syspath_prepend(str(EXAMPLES))
    monkeypatch.delitem(sys.modules, "linear_network", raising=False)
    import linear_network

    path = linear_network.export(linear_network.LinearNet(), tmp_path / "linear.onnx")
    for cache in (prior_registry._named, prior_registry.load_network):
        cache.cache_clear()
    prior = resolve(str(path), 11)  # the one resolver, by the kind the file records
    assert isinstance(prior, linear_network.LinearPrior)
    phi = prior.probs(np.zeros((2, 4, 11, 11), dtype=np.float32))
    assert phi.shape == (2, 8) and np.allclose(phi.sum(axis=1), 1.0)
    result = make_planner("imipath_astar_local", model=str(path)).plan(GRID, (0, 0), (2, 8))
    assert result.solved
    check_path(GRID, result.path, (0, 0), (2, 8))
    with pytest.raises(CheckpointError, match="a linear network, not a field prior"):
        resolve(str(path), kind="field")
    model_registry.NETWORKS.pop(linear_network.KIND)
    for cache in (prior_registry._named, prior_registry.load_network):
        cache.cache_clear()
    with pytest.raises(CheckpointError, match="unknown kind 'linear'"):
        resolve(str(path), 11)


def test_the_dense_rows_reach_the_compiled_search_a_tile_at_a_time(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """The guide's dense prior: the search fills a tile only where it expands, the rows it
    reads are the example's formula, and the path is legal."""
    monkeypatch.syspath_prepend(str(EXAMPLES))
    import dense_rows

    from imipath.search.prior_astar import cell_astar

    dense_rows.main()
    assert "found True" in capsys.readouterr().out
    rng = np.random.default_rng(3)
    grid = rng.random((40, 48)) < 0.2
    grid[0, 0] = grid[39, 47] = False
    rows = dense_rows.TowardGoalRows(grid.shape, (39, 47), tile=8)
    found = cell_astar(grid, (0, 0), (39, 47), terms=rows, origin=(0, 0), heuristic="octile",
                       weight=1.0, accumulate=0.0)  # fmt: skip
    assert found.found
    check_path(grid, list(found.path), (0, 0), (39, 47))
    assert 0 < rows.fills < rows.ready.size // 64 and rows.fills == int(rows.ready.sum()) // 64
    r, c = (int(v) for v in np.argwhere(rows.ready)[0])
    cue = np.array([39 - r, 47 - c], dtype=float) / max(np.hypot(39 - r, 47 - c), 1.0)
    np.testing.assert_allclose(rows.rows[r, c], 0.5 * (1.0 - dense_rows.UNIT_MOVES @ cue))
