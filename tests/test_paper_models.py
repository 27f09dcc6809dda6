"""The two shipped paper models: the paper config, loadable by name, trained on their expert's
own moves from the public datasets' train splits; ``default`` stays the default."""

from __future__ import annotations

import json

import numpy as np
import pytest

from imipath.model import load_model, named_config
from imipath.model.registry import find_model, pretrained_names
from imipath.planners import make_planner
from imipath.prior import DEFAULT_MODEL

PAPER_MODELS = {"paper_astar": "astar", "paper_pfaco": "pfaco"}


@pytest.mark.parametrize("name", list(PAPER_MODELS))
def test_paper_model_loads_by_name(name: str) -> None:
    path = find_model(name, suffixes=(".safetensors",))
    model, meta = load_model(path)
    assert meta.config == named_config("paper")
    assert sum(p.numel() for p in model.parameters()) == 317_024
    assert meta.training["model_config"] == "paper"
    assert meta.training["resolved_target"] == "onehot"
    record = json.loads(path.with_suffix(".json").read_text())
    assert record["data"]["config"]["expert"] == PAPER_MODELS[name]
    assert record["data"]["config"]["source"] == "datasets"
    assert record["weights_sha256"] == meta.weights_sha256
    assert 0.5 < meta.metrics["val_accuracy"] <= 1.0


def test_paper_model_drives_a_planner_and_default_stays_default() -> None:
    assert {"default", *PAPER_MODELS} <= set(pretrained_names())
    assert DEFAULT_MODEL == "default"
    grid = np.zeros((15, 15), dtype=bool)
    grid[3:12, 7] = True
    planner = make_planner("imipath_astar_local", model="paper_astar")
    result = planner.plan(grid, (7, 1), (7, 13), rng=np.random.default_rng(0))
    assert result.solved and result.path[-1] == (7, 13)
