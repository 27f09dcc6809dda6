"""Executors: the same rows under the local pool and Ray, and runs that resume across them."""

from __future__ import annotations

from pathlib import Path

import pytest

from imipath.cli.main import main
from imipath.errors import ConfigError
from imipath.evaluation.builders import load_suite
from imipath.evaluation.runner import read_instances, run_bench
from imipath.parallel import Executor, run_unordered

PLANNERS = ["astar_global", "astar_local", "pfaco_light"]


def _rows(path: Path) -> list[dict[str, str]]:
    return [{**r.to_row(), "time_s": ""} for r in read_instances(path)]


def _parse(text: str) -> list:
    import csv
    import io

    from imipath.evaluation.metrics import InstanceRecord

    return [InstanceRecord.from_row(row) for row in csv.DictReader(io.StringIO(text))]


def _square(x: int) -> int:
    return x * x


def test_executor_options_are_checked() -> None:
    with pytest.raises(ConfigError, match="executor must be one of"):
        Executor(kind="dask")
    with pytest.raises(ConfigError, match="needs the ray executor"):
        Executor(kind="local", address="auto")
    with pytest.raises(ConfigError, match="workers must be a positive integer"):
        list(run_unordered(_square, [1], workers=0))


def test_local_pool_returns_every_item() -> None:
    assert sorted(run_unordered(_square, range(6), workers=2)) == [(i, i * i) for i in range(6)]


def test_ray_gives_the_local_rows_and_resumes_locally(tmp_path: Path) -> None:
    ray = pytest.importorskip("ray")
    suite = load_suite("small").head(4)
    local = tmp_path / "local"
    run_bench(suite, PLANNERS, local, workers=2)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)  # loopback only
    try:
        on_ray = tmp_path / "ray"
        run_bench(suite, PLANNERS, on_ray, workers=2, executor=Executor(kind="ray"))
        assert _rows(on_ray / "instances.csv") == _rows(local / "instances.csv")
        # a Ray run stopped after two instances, then finished by the local pool
        mixed = tmp_path / "mixed"
        run_bench(suite.head(2), PLANNERS, mixed, workers=2, executor=Executor(kind="ray"))
    finally:
        ray.shutdown()
    first = (mixed / "instances.csv").read_text()
    run_bench(suite, PLANNERS, mixed, workers=2)
    rows = read_instances(mixed / "instances.csv")
    assert len(rows) == len(PLANNERS) * 4
    kept = [r.to_row() for r in rows if r.instance < 2]
    assert kept == [r.to_row() for r in _parse(first)]
    assert _rows(mixed / "instances.csv") == _rows(local / "instances.csv")


def test_cli_bench_executor_flags(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["bench", "--suite", "small", "--limit", "2", "--planners", "astar_global",
                 "--out", str(tmp_path / "o"), "--executor", "local", "--ray-address", "auto",
                 "--no-progress"])  # fmt: skip
    assert code == 2 and "needs the ray executor" in capsys.readouterr().err


def test_generate_on_ray_writes_the_local_dataset(tmp_path: Path) -> None:
    ray = pytest.importorskip("ray")
    from imipath.data.generate import GenerateConfig, generate_dataset

    config = GenerateConfig(samples=600, shard_size=200, sizes=(11, 14), val_fraction=0.34)
    local = generate_dataset(tmp_path / "local", config, workers=2)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        on_ray = generate_dataset(
            tmp_path / "ray", config, workers=2, executor=Executor(kind="ray")
        )
    finally:
        ray.shutdown()
    assert on_ray["splits"] == local["splits"]  # every shard's record and sha256
    assert on_ray["fingerprint"] == local["fingerprint"]
