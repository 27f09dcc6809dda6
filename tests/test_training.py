"""Training: config validation, loss goes down, overfitting, resume equivalence, DAgger, CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from safetensors.torch import load_file

from imipath.cli.main import main
from imipath.data import open_dataset
from imipath.data.generate import GenerateConfig, generate_dataset
from imipath.errors import ConfigError
from imipath.evaluation.suites import EVAL_SEED_TAG
from imipath.model import load_model
from imipath.planners.stapnet import learner_episode
from imipath.training import TrainConfig, train
from imipath.training.dagger import DAGGER_FOLDER, DAGGER_SEED_TAG, rollout_seed
from imipath.training.samples import held_out_maps, load_training_data
from imipath.training.trainer import _lr_at


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """About 400 samples on small maps, with a val split of its own maps."""
    root = tmp_path_factory.mktemp("data")
    generate_dataset(
        root, GenerateConfig(samples=400, sizes=(11, 16), shard_size=200, val_fraction=0.15)
    )
    return root


def _quick(**changes: object) -> TrainConfig:
    base = TrainConfig(
        epochs=2, batch_size=64, val_rollouts=0, num_threads=1, patience=0, augment=False
    )
    return base.replace(**changes)


def test_config_defaults_and_validation(tmp_path: Path) -> None:
    cfg = TrainConfig()
    assert (cfg.lr, cfg.weight_decay, cfg.target) == (1e-3, 1e-4, "auto")
    assert TrainConfig.from_dict(cfg.to_dict()) == cfg
    for bad in (
        {"lr": 0.0},
        {"target": "hard"},
        {"arch": "resnet"},
        {"epochs": 0},
        {"model_overrides": {"heads": 3}},
        {"dagger_sizes": (20, 11)},
        {"augment": "yes"},
    ):
        with pytest.raises(ConfigError):
            TrainConfig(**bad)  # type: ignore[arg-type]
    path = tmp_path / "c.json"
    path.write_text(json.dumps({"epochs": 3, "speed": 2}))
    with pytest.raises(ConfigError, match="speed"):
        TrainConfig.from_json(path)
    path.write_text(json.dumps({"epochs": 3, "target": "onehot"}))
    assert TrainConfig.from_json(path).replace(seed=4) == TrainConfig(
        epochs=3, target="onehot", seed=4
    )


def test_val_split_is_by_map(dataset: Path) -> None:
    data = load_training_data(dataset)
    assert not set(np.unique(data.val.map_ids)) & set(np.unique(data.train.map_ids))
    ids = np.repeat(np.arange(50), 3)
    held = held_out_maps(ids, 0.2, seed=1)
    assert 0 < held.sum() < len(ids)
    for m in range(50):  # all samples of a map fall on the same side
        assert len(set(held[ids == m].tolist())) == 1


def test_loss_decreases_and_overfits(dataset: Path, tmp_path: Path) -> None:
    cfg = _quick(epochs=30, lr=3e-3, lr_schedule="constant", max_train_samples=300, target="onehot")
    result = train(dataset, tmp_path / "run", cfg)
    losses = [h["train_loss"] for h in result.history]
    assert losses[-1] < 0.5 * losses[0]
    assert losses[-1] < 0.3  # memorises its few hundred samples (one-hot: the floor is 0)
    model, meta = load_model(result.model_path)
    train_ds = open_dataset(dataset, "train")
    batch = train_ds[np.arange(300)]
    with torch.no_grad():
        best = model(torch.from_numpy(batch.obs)).argmax(dim=1).numpy()
    assert batch.masks[np.arange(300), best].mean() > 0.6  # the best-validation epoch's model
    assert meta.training["epochs"] == 30
    assert {"val_loss", "val_accuracy", "val_top1", "train_loss"} <= set(meta.metrics)
    assert 0.0 <= meta.metrics["val_accuracy"] <= 1.0
    resolved = json.loads((tmp_path / "run" / "config.json").read_text())
    assert resolved["train_config"] == cfg.to_dict()
    assert resolved["encoding"]["fov"] == 11


def _weights(path: Path) -> dict[str, torch.Tensor]:
    return load_file(path)


def test_resume_equals_uninterrupted(dataset: Path, tmp_path: Path) -> None:
    cfg = _quick(
        epochs=3,
        augment=True,
        model_overrides={"dropout": 0.1},
        dagger_rounds=1,
        dagger_episodes=4,
        dagger_epochs=2,
        dagger_sizes=(11, 14),
    )
    straight = train(dataset, tmp_path / "a", cfg, episode=learner_episode)

    class Stop(Exception):
        pass

    seen: list[tuple[int, int]] = []

    def interrupt(m: object) -> None:
        seen.append((m.stage, m.epoch))  # type: ignore[attr-defined]
        if len(seen) in (2, 4):  # mid stage 0, and mid DAgger stage 1
            raise Stop

    for _ in range(2):
        with pytest.raises(Stop):
            train(dataset, tmp_path / "b", cfg, on_epoch=interrupt, episode=learner_episode)
    resumed = train(dataset, tmp_path / "b", cfg, on_epoch=interrupt, episode=learner_episode)
    assert seen == [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1)]
    a, b = _weights(straight.model_path), _weights(resumed.model_path)
    assert a.keys() == b.keys()
    for name in a:
        assert torch.equal(a[name], b[name]), name
    assert [h["train_loss"] for h in straight.history] == [h["train_loss"] for h in resumed.history]
    assert open_dataset(tmp_path / "b" / DAGGER_FOLDER, "train").manifest["source"] == "dagger"


def test_resume_refuses_another_config(dataset: Path, tmp_path: Path) -> None:
    train(dataset, tmp_path / "r", _quick(epochs=1))
    with pytest.raises(ConfigError, match="another config"):
        train(dataset, tmp_path / "r", _quick(epochs=1, lr=5e-3))
    train(dataset, tmp_path / "r", _quick(epochs=1, lr=5e-3), resume=False)  # restart is fine


def test_dagger_labels_visited_states(dataset: Path, tmp_path: Path) -> None:
    cfg = _quick(epochs=1, dagger_rounds=1, dagger_episodes=6, dagger_epochs=1)
    with pytest.raises(ConfigError, match="DAgger runs the learner in closed loop"):
        train(dataset, tmp_path / "d", cfg)  # the planner is the caller's to pass
    with pytest.raises(ConfigError, match="closed-loop validation runs the learner"):
        train(dataset, tmp_path / "d", _quick(epochs=1, val_rollouts=2))
    result = train(dataset, tmp_path / "d", cfg, episode=learner_episode)
    rounds = result.metrics["dagger"]
    assert len(rounds) == 1 and rounds[0]["samples"] > 0
    ds = open_dataset(tmp_path / "d" / DAGGER_FOLDER, "train")
    assert len(ds) == rounds[0]["samples"]
    batch = ds[np.arange(len(ds))]
    assert batch.masks.any(axis=1).all()  # every state labelled with at least one optimal move
    assert batch.masks[np.arange(len(ds)), batch.moves].all()
    assert (batch.obs[:, 3, 5, 5] >= 1.0).all()  # the agent's own cell in the history channel
    seq = rollout_seed(0, 1, 0)
    assert seq.entropy[0] == DAGGER_SEED_TAG != EVAL_SEED_TAG


def test_cli_train(dataset: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cfg = tmp_path / "cfg.json"
    cfg.write_text(json.dumps({"batch_size": 128, "val_rollouts": 2, "num_threads": 1}))
    out = tmp_path / "cli"
    code = main(
        [
            "train",
            "--data",
            str(dataset),
            "--out",
            str(out),
            "--config",
            str(cfg),
            "--epochs",
            "1",
            "--target",
            "onehot",
            "--no-augment",
            "--no-progress",
        ]
    )
    assert code == 0
    text = capsys.readouterr().out
    assert "stage 0 epoch 1" in text and "closed-loop SR" in text
    for name in ("config.json", "model.safetensors", "state.safetensors", "metrics.json"):
        assert (out / name).is_file()
    resolved = json.loads((out / "config.json").read_text())["train_config"]
    assert (resolved["batch_size"], resolved["target"], resolved["augment"]) == (
        128,
        "onehot",
        False,
    )
    assert main(["train", "--out", str(out)]) == 2  # --data missing
    assert main(["train", "--data", str(tmp_path / "none"), "--out", str(out)]) == 2


def test_stage_selection_prefers_closed_loop_success() -> None:
    from imipath.training.trainer import _select_stage

    stages = [
        {"stage": 0, "rollout_sr": 0.97, "rollout_ratio": 1.4},
        {"stage": 1, "rollout_sr": 0.95, "rollout_ratio": 1.2},
        {"stage": 2, "rollout_sr": 0.97, "rollout_ratio": 1.3},
    ]
    assert _select_stage(stages) == 2  # same success, shorter paths
    assert _select_stage(stages[:2]) == 0
    assert _select_stage([{"stage": 0}, {"stage": 1}]) == 1  # no rollouts: the last stage


def test_time_budget_cuts_the_stage_and_ends_the_schedule(dataset: Path, tmp_path: Path) -> None:
    config = _quick(epochs=50, time_budget_s=1.0, lr_min_ratio=0.1)
    result = train(dataset, tmp_path / "budget", config)
    history = result.history
    assert 1 <= len(history) < 50
    assert sum(h["samples"] for h in history) < 50 * len(load_training_data(dataset).train)
    # the schedule follows whichever of steps and seconds is further along
    assert _lr_at(config, 1.0, 1, 1000, spent=0.0) == pytest.approx(1.0, abs=1e-4)
    assert _lr_at(config, 1.0, 1, 1000, spent=0.5) == pytest.approx(0.55)
    assert _lr_at(config, 1.0, 900, 1000, spent=0.1) < 0.2
    assert _lr_at(config, 1.0, 1, 1000, spent=2.0) == pytest.approx(0.1)
    assert (tmp_path / "budget" / "model.safetensors").is_file()


def test_pfaco_dataset_trains_on_its_own_moves(tmp_path: Path) -> None:
    data = tmp_path / "pfaco"
    generate_dataset(
        data,
        GenerateConfig(samples=150, expert="pfaco", sizes=(11, 13), val_fraction=0.2),
    )
    out = tmp_path / "run"
    with pytest.raises(ConfigError, match="relabel the 'pfaco' demonstrations"):
        train(data, out, _quick(epochs=1, target="soft"))
    result = train(data, out, _quick(epochs=1), resume=False)
    _, meta = load_model(result.model_path)
    assert meta.training["target"] == "auto" and meta.training["resolved_target"] == "onehot"
    opted = _quick(epochs=1, target="soft", soft_any_expert=True)
    _, meta = load_model(train(data, tmp_path / "opt", opted).model_path)
    assert meta.training["resolved_target"] == "soft"
