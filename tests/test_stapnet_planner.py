"""The ``stapnet`` planner, the network prior and the shipped model."""

from __future__ import annotations

import hashlib
import json
import pickle
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import torch

from imipath.cli.main import main
from imipath.errors import CheckpointError
from imipath.evaluation.builders import load_suite
from imipath.grid.formats import write_ascii
from imipath.grid.moves import NUM_MOVES
from imipath.grid.paths import check_path
from imipath.model import CheckpointMeta, build_model, named_config, save_model
from imipath.model.registry import pretrained_names
from imipath.model.stapnet.onnx import OnnxPrior
from imipath.model.stapnet.prior import NetworkPrior
from imipath.observe.encode import ObservationEncoder, encoding_spec
from imipath.planners import make_planner
from imipath.planners.engine.online import run_episode
from imipath.planners.engine.result import Status
from imipath.planners.stapnet import STAPNetLocalPlanner, STAPNetPlanner
from imipath.prior import Prior, UniformPrior, resolve

PRETRAINED = resources.files("imipath.model") / "pretrained"


def _checkpoint(path: Path, fov: int = 11) -> Path:
    torch.manual_seed(0)
    model = build_model("stapnet", named_config("default", fov=fov))
    save_model(path, model, CheckpointMeta(encoding=encoding_spec(fov=fov)))
    return path


def test_default_model_is_shipped_with_its_record() -> None:
    assert "default" in pretrained_names()
    ckpt = PRETRAINED / "default.safetensors"
    record = json.loads((PRETRAINED / "default.json").read_text())
    assert hashlib.sha256(ckpt.read_bytes()).hexdigest() == record["sha256"]
    assert len(ckpt.read_bytes()) < 2_000_000
    assert "scripts/train_pretrained.sh" in record["command"]
    prior = resolve(None)
    assert isinstance(prior, OnnxPrior) and isinstance(prior, Prior)  # no torch needed
    assert prior.encoder == ObservationEncoder(fov=11, gamma=0.9, projection="polar")
    assert prior.meta.training["target"] == record["train_config"]["target"]
    phi = prior.probs(np.zeros((3, 4, 11, 11), dtype=np.float32))
    assert phi.shape == (3, NUM_MOVES)
    np.testing.assert_allclose(phi.sum(axis=1), 1.0, rtol=1e-5)


@pytest.mark.parametrize("suite", ["small", "large"])
def test_paths_are_valid_and_mostly_solved(suite: str) -> None:
    planner = make_planner("stapnet")
    solved = 0
    for inst in load_suite(suite).head(10).instances:
        result = planner.plan(inst.grid, inst.start, inst.goal)
        check_path(inst.grid, result.path, start=inst.start)
        assert result.explored == result.replans == result.steps
        assert result.status in (Status.SOLVED, Status.MAX_STEPS, Status.NO_PATH)
        if result.solved:
            assert result.path[-1] == inst.goal
            solved += 1
    assert solved >= 8  # the shipped model solves most instances


def test_blocked_moves_are_masked() -> None:
    """A prior that always prefers North must never walk into the wall north of the agent."""

    class North:
        encoder = ObservationEncoder()

        def probs(self, obs: np.ndarray) -> np.ndarray:
            phi = np.full((len(obs), NUM_MOVES), 0.01, dtype=np.float32)
            phi[:, 0] = 0.93
            return phi

    grid = np.zeros((12, 12), dtype=bool)
    grid[4, :] = True  # a wall across the map
    grid[4, 11] = False
    result = run_episode(grid, (6, 0), (0, 0), STAPNetLocalPlanner(North()), name="stapnet")
    check_path(grid, result.path)
    assert result.status != Status.COLLISION
    assert result.path[1] == (5, 0)  # North, the prior's choice, while it is free
    assert result.path[2] != (4, 0) and not any(grid[c] for c in result.path)  # then masked


def test_loaded_once_and_pickles_without_the_network() -> None:
    planner = STAPNetPlanner()
    prior = planner.prior()
    assert planner.make_local().prior is prior is planner.prior()
    clone = pickle.loads(pickle.dumps(planner))
    assert "_prior" not in clone.__dict__ and clone == planner
    inst = load_suite("fov").instances[0]
    a = planner.plan(inst.grid, inst.start, inst.goal)
    b = clone.plan(inst.grid, inst.start, inst.goal)
    assert a.path == b.path and a.status == b.status
    assert json.dumps(planner.options())  # recorded in PlanResult.info


def test_other_models_and_fov(tmp_path: Path) -> None:
    ckpt = _checkpoint(tmp_path / "m.safetensors", fov=7)
    planner = STAPNetPlanner(model=str(ckpt), fov=7)
    assert planner.prior().encoder.fov == 7
    inst = load_suite("small").instances[1]
    check_path(inst.grid, planner.plan(inst.grid, inst.start, inst.goal).path)
    # A 5x5 view with the 11x11 network: the network sees the known cells, unknown free.
    narrow = STAPNetPlanner(fov=5)
    check_path(inst.grid, narrow.plan(inst.grid, inst.start, inst.goal).path)
    uniform = STAPNetPlanner(model=UniformPrior())  # type: ignore[arg-type]
    check_path(inst.grid, uniform.plan(inst.grid, inst.start, inst.goal, rng=None).path)


def test_bad_checkpoints_are_checkpoint_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.safetensors"
    bad.write_bytes(b"\x10\x00\x00\x00\x00\x00\x00\x00not a header")
    with pytest.raises(CheckpointError):
        STAPNetPlanner(model=str(bad))
    with pytest.raises(CheckpointError, match="not found"):
        NetworkPrior.load(tmp_path / "missing.safetensors")
    with pytest.raises(CheckpointError, match="no shipped move prior"):
        NetworkPrior.load("nonexistent_name")
    good = _checkpoint(tmp_path / "good.safetensors")
    data = bytearray(good.read_bytes())
    data[-5] ^= 0xFF  # flip a weight byte: checksum mismatch
    flipped = tmp_path / "flipped.safetensors"
    flipped.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match="checksum"):
        NetworkPrior.load(flipped)


def test_cli_model_option_exits_2_on_a_bad_checkpoint(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    inst = load_suite("small").instances[0]
    map_path = tmp_path / "map.txt"
    write_ascii(map_path, inst.grid)
    query = [
        "--start",
        f"{inst.start[0]},{inst.start[1]}",
        "--goal",
        f"{inst.goal[0]},{inst.goal[1]}",
    ]
    bad = tmp_path / "bad.safetensors"
    bad.write_bytes(b"garbage")
    code = main(
        ["plan", "--map", str(map_path), *query, "--planner", "stapnet", "--model", str(bad)]
    )
    assert code == 2
    assert "checkpoint" in capsys.readouterr().err
    wrong = _checkpoint(tmp_path / "fov7.safetensors", fov=7)
    code = main(
        [
            "plan",
            "--map",
            str(map_path),
            *query,
            "--planner",
            "stapnet",
            "--model",
            str(wrong),
            "--json",
        ]
    )
    assert code in (0, 3)  # a 7x7 network on the 11x11 view runs (cropped), it is no error
    out = tmp_path / "bench"
    code = main(
        [
            "bench",
            "--suite",
            "small",
            "--planners",
            "stapnet",
            "--out",
            str(out),
            "--limit",
            "1",
            "--model",
            str(bad),
            "--no-progress",
        ]
    )
    assert code == 2
