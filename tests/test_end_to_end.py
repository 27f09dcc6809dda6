"""generate -> train -> bench, end to end on a tiny budget, through the command line."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from imipath.cli.main import main
from imipath.data import open_dataset
from imipath.evaluation import load_suite, run_bench, shared_options
from imipath.model import load_model


def test_generate_train_bench(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    data, run, bench = tmp_path / "data", tmp_path / "run", tmp_path / "bench"
    assert (
        main(
            [
                "generate",
                "--out",
                str(data),
                "--samples",
                "300",
                "--sizes",
                "11:16",
                "--shard-size",
                "150",
                "--val-fraction",
                "0.2",
                "--no-progress",
            ]
        )
        == 0
    )
    assert len(open_dataset(data, "train")) == 240
    assert (
        main(
            [
                "train",
                "--data",
                str(data),
                "--out",
                str(run),
                "--epochs",
                "2",
                "--batch-size",
                "64",
                "--num-threads",
                "1",
                "--val-rollouts",
                "3",
                "--dagger-rounds",
                "1",
                "--dagger-episodes",
                "3",
                "--dagger-epochs",
                "1",
                "--dagger-sizes",
                "11:14",
                "--no-progress",
            ]
        )
        == 0
    )
    printed = capsys.readouterr().out
    assert "dagger round 1" in printed
    model_path = run / "model.safetensors"
    model, meta = load_model(model_path)
    assert meta.encoding["fov"] == 11 and meta.training["dagger_rounds"] == 1
    assert 0.0 <= meta.metrics["val_accuracy"] <= 1.0
    assert meta.metrics["val_loss"] > 0.0
    assert 0.0 <= meta.metrics["rollout_sr"] <= 1.0
    history = json.loads((run / "metrics.json").read_text())["history"]
    assert [(h["stage"], h["epoch"]) for h in history] == [(0, 0), (0, 1), (1, 0)]

    planners = ["stapnet", "astar_local"]
    summary = run_bench(
        load_suite("small").head(5),
        planners,
        bench,
        planner_options=shared_options(planners, model=str(model_path)),
    )
    for name in ("instances.csv", "summary.csv", "summary.md", "config.json"):
        assert (bench / name).is_file()
    with open(bench / "instances.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 10
    assert {r["planner"] for r in rows} == set(planners)
    table = summary.to_markdown()
    assert "stapnet" in table and "astar_local" in table
    config = json.loads((bench / "config.json").read_text())
    assert str(model_path) in json.dumps(config)
