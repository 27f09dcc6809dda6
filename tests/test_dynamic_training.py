"""The 9-action model: training resumes, the loader keeps STOP and refuses 8-output networks."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("torch")

from imipath.data.dynamic import SceneConfig, collect
from imipath.errors import CheckpointError
from imipath.model.registry import load_prior
from imipath.model.stapnet.export import export_checkpoint
from imipath.planners import make_planner
from imipath.training.dynamic import DynamicTrainConfig, train_dynamic


@pytest.fixture(scope="module")
def demos(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("demos") / "d.npz"
    config = SceneConfig(size=12, families=("random_obstacles",), obstacles=(2, 4))
    return collect(out, scenes=12, seed=3, config=config, crossings=2)


def test_training_resumes_and_the_prior_has_nine_actions(demos: Path, tmp_path: Path) -> None:
    run = tmp_path / "run"
    train_dynamic(demos, run, DynamicTrainConfig(epochs=1, batch_size=64))
    first = json.loads((run / "metrics.json").read_text())["history"]
    model = train_dynamic(demos, run, DynamicTrainConfig(epochs=2, batch_size=64))
    history = json.loads((run / "metrics.json").read_text())["history"]
    assert len(first) == 1 and len(history) == 2 and history[0] == first[0]
    prior = load_prior(model, "action")
    onnx = load_prior(export_checkpoint(model), "action")
    obs = np.random.default_rng(0).random((5, 4, 11, 11), dtype=np.float32)
    phi = prior.action_probs(obs)
    assert phi.shape == (5, 9)
    np.testing.assert_allclose(phi.sum(axis=1), 1.0, rtol=1e-5)
    np.testing.assert_allclose(onnx.action_probs(obs), phi, atol=2e-6)
    res = make_planner("dynamic_imipath_astar_local", model=str(model)).plan(
        np.zeros((12, 12), dtype=bool), (0, 0), (11, 11)
    )
    assert res.solved


def test_an_eight_output_network_is_refused() -> None:
    with pytest.raises(CheckpointError, match="9"):
        load_prior("default", "action")
