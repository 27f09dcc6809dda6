"""ImiPath+: the field prior's features and labels, FieldNet files, training, and the plus
planners against their prior-free twins and the path checker."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from imipath.errors import CheckpointError
from imipath.grid.paths import check_path
from imipath.prior.field import field_features, optimal_move_masks
from imipath.search.dijkstra import distance_field, optimal_moves


def _random_map(rng: np.random.Generator, shape: tuple[int, int] = (17, 23)) -> np.ndarray:
    return rng.random(shape) < 0.3


@pytest.mark.parametrize("corner_cutting", [False, True])
def test_optimal_move_masks_match_the_dijkstra_oracle(corner_cutting: bool) -> None:
    rng = np.random.default_rng(0)
    for _ in range(10):
        grid = _random_map(rng)
        free = np.argwhere(~grid)
        goal = (int(free[0][0]), int(free[0][1]))
        masks = optimal_move_masks(grid, goal, corner_cutting=corner_cutting)
        field = distance_field(grid, goal, corner_cutting=corner_cutting)
        for r, c in free.tolist():
            want = optimal_moves(grid, field, (r, c), corner_cutting=corner_cutting)
            assert np.array_equal(masks[r, c], want)
        assert not masks[grid].any()


def test_features_read_the_seen_map_only() -> None:
    rng = np.random.default_rng(1)
    grid = _random_map(rng)
    other = grid.copy()
    known = np.zeros(grid.shape, dtype=bool)
    known[:8, :8] = True
    other[~known] = ~grid[~known]  # change every cell the agent has not seen
    goal = (0, 0)
    grid[goal] = other[goal] = False
    a = field_features(grid & known, known, goal)
    b = field_features(other & known, known, goal)
    assert np.array_equal(a, b)
    assert a.shape == (5, *grid.shape) and a[0].all() and a[4][goal] == 1
    # unknown cells are free in the optimistic cost-to-go
    assert a[3][~known].min() > 0 or np.isclose(a[3][~known], 0).sum() < known.size


def test_seen_maps_are_unions_of_windows() -> None:
    from imipath.data.fields import seen_maps

    grid = np.zeros((20, 20), dtype=bool)
    seen = seen_maps(grid, [(0, 0), (0, 1), (10, 10)], 11)
    assert seen[0][:6, :6].all() and seen[0].sum() == 36
    assert seen[1].sum() == 42
    assert seen[2][5:16, 5:16].all() and seen[2][:6, :7].all()


def test_packed_masks_round_trip() -> None:
    from imipath.data.fields import pack_masks, unpack_masks

    rng = np.random.default_rng(2)
    masks = rng.random((3, 4, 8)) < 0.4
    assert np.array_equal(unpack_masks(pack_masks(masks)), masks)


torch = pytest.importorskip("torch")


def test_fieldnet_file_round_trip_and_bad_files(tmp_path: Path) -> None:
    from imipath.model.fieldnet import FieldNet, FieldNetConfig, load_fieldnet, save_fieldnet

    net = FieldNet(FieldNetConfig(width=8, dilations=(1, 2)))
    path = tmp_path / "f.safetensors"
    save_fieldnet(path, net, {"note": "test"})
    loaded, meta = load_fieldnet(path)
    x = torch.rand(1, 5, 9, 13)
    with torch.no_grad():
        assert torch.allclose(net.eval()(x), loaded(x))
    assert meta.training == {"note": "test"} and meta.config["width"] == 8
    bad = tmp_path / "bad.safetensors"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError):
        load_fieldnet(bad)
    with pytest.raises(CheckpointError):
        load_fieldnet(tmp_path / "missing.safetensors")


def _samples(episodes: int, seed: int) -> object:
    from imipath.data.fields import FieldSamples, episode_samples, training_instance
    from imipath.planners.registry import make_planner

    planner = make_planner("astar_local")
    feats: list[np.ndarray] = []
    masks: list[np.ndarray] = []
    for i in range(episodes):
        inst = training_instance(i, 14, seed=seed, data_dir=None)
        if inst is None:
            continue
        f, m = episode_samples(inst, lambda x: planner.plan(x.grid, x.start, x.goal).path)
        feats += f
        masks += m
    return FieldSamples(features=np.stack(feats), masks=np.stack(masks))


def test_training_lowers_the_loss_and_resumes(tmp_path: Path) -> None:
    from imipath.model.fieldnet import FieldNetConfig, load_fieldnet
    from imipath.training.fieldnet import FieldTrainConfig, evaluate, train_fieldnet

    train, val = _samples(12, 0), _samples(4, 1)
    small = FieldNetConfig(width=8, dilations=(1, 2, 1))
    config = FieldTrainConfig(epochs=3, batch_size=8, lr=5e-3, num_threads=1)
    first = train_fieldnet(
        train,
        val,
        tmp_path,
        FieldTrainConfig(**{**config.__dict__, "epochs": 1}),
        small,
        log=lambda s: None,
    )
    history = train_fieldnet(train, val, tmp_path, config, small, log=lambda s: None)
    assert first == history
    net, meta = load_fieldnet(history)
    rows = meta.training["history"]
    assert [r["epoch"] for r in rows][: len(rows)] == list(range(1, len(rows) + 1))
    assert rows[-1]["train_loss"] < rows[0]["train_loss"]
    assert 0.0 <= evaluate(net, val)["agreement"] <= 1.0


@pytest.fixture(scope="module")
def instances() -> list[tuple[np.ndarray, tuple[int, int], tuple[int, int]]]:
    from imipath.grid.sampling import generate_instance

    out = []
    for i, family in enumerate(("rooms", "mazes", "single_bugtrap", "forest")):
        inst = generate_instance(family, 20, rng=np.random.default_rng(i), min_distance=7)
        out.append((inst.grid, inst.start, inst.goal))
    return out


def test_uniform_plus_is_its_prior_free_twin(instances: list) -> None:
    """With a uniform field every relative term is 0: the plus rule's searches are plain A*,
    and with the paper's local goal the planner is A*_Local itself."""
    from imipath.planners.registry import make_planner

    pairs = [
        (
            "imipath_astar_local_plus@model=uniform",
            "imipath_astar_local@model=uniform@local_goal=exit@rho=1@recovery_prior=true",
        ),
        ("imipath_astar_local_plus@model=uniform@local_goal=paper", "astar_local"),
    ]
    for plus_spec, twin_spec in pairs:
        plus, twin = make_planner(plus_spec), make_planner(twin_spec)
        for grid, start, goal in instances:
            a, b = plus.plan(grid, start, goal), twin.plan(grid, start, goal)
            assert a.path == b.path, (plus_spec, twin_spec)


def test_shipped_plus_planner_walks_legal_paths(instances: list) -> None:
    from imipath.planners.registry import make_planner

    plus = make_planner("imipath_astar_local_plus")
    for grid, start, goal in instances:
        result = plus.plan(grid, start, goal)
        assert result.solved
        check_path(grid, result.path, start, goal)
        assert 1 <= result.info["prior"]["network_calls"] <= result.steps + 1


def test_uniform_pfaco_plus_is_pfaco(instances: list) -> None:
    """A uniform field leaves PFACO's colony as it is (Hybrid v2 with phi = 1/8), and the
    recovery's search with a zero term is an optimal A* on the seen map."""
    from imipath.planners.registry import make_planner

    plus, pfaco = make_planner("imipath_pfaco_plus@model=uniform"), make_planner("pfaco")
    for grid, start, goal in instances:
        a = plus.plan(grid, start, goal, rng=np.random.default_rng(0))
        b = pfaco.plan(grid, start, goal, rng=np.random.default_rng(0))
        assert a.length == pytest.approx(b.length) and a.status == b.status


def test_shipped_pfaco_plus_walks_legal_paths(instances: list) -> None:
    from imipath.planners.registry import make_planner

    plus = make_planner("imipath_pfaco_plus")
    for grid, start, goal in instances:
        result = plus.plan(grid, start, goal, rng=np.random.default_rng(1))
        assert result.solved
        check_path(grid, result.path, start, goal)


def test_shipped_field_prior_export_matches_its_checkpoint() -> None:
    import hashlib
    import json

    from imipath.model.field_onnx import FieldOnnxPrior, field_folder
    from imipath.model.fieldnet import FieldNetPrior
    from imipath.prior import resolve

    ckpt = field_folder() / "plus.safetensors"
    exported = resolve("plus", kind="field")
    assert isinstance(exported, FieldOnnxPrior) and resolve("default", kind="field") is exported
    rng = np.random.default_rng(3)
    features = field_features(rng.random((30, 27)) < 0.3, rng.random((30, 27)) < 0.5, (4, 5))
    want = FieldNetPrior.load(ckpt).field(features)
    got = exported.field(features)
    assert got.shape == (30, 27, 8)
    np.testing.assert_allclose(got, want, atol=2e-6)
    np.testing.assert_allclose(got.sum(axis=-1), 1.0, rtol=1e-5)
    record = json.loads(ckpt.with_suffix(".json").read_text())
    assert record["sha256"] == hashlib.sha256(ckpt.read_bytes()).hexdigest()


def test_relative_term_is_zero_at_the_favourite_and_for_a_uniform_prior() -> None:
    from imipath.planners.imipath_plus import relative_term

    term = relative_term(0.5, 1e-3)
    phi = np.array([[0.5, 0.3, 0.2, 0, 0, 0, 0, 0], [1 / 8] * 8])
    rows = term(phi)
    assert rows[0, 0] == 0.0 and (rows >= 0).all() and np.allclose(rows[1], 0.0)
    assert rows[0, 1] == pytest.approx(-0.5 * np.log(0.301 / 0.501))


def test_seen_field_refreshes_on_a_new_obstacle_only() -> None:
    from imipath.planners.imipath_plus import SeenField
    from imipath.prior.field import UniformFieldPrior

    free, wall = np.zeros((3, 3), dtype=bool), np.zeros((3, 3), dtype=bool)
    wall[0, 2] = True
    for refresh, calls in (("obstacle", [1, 1, 1, 2]), ("seen", [1, 1, 2, 3])):
        field = SeenField(UniformFieldPrior(), (8, 8), (7, 7), refresh)
        got = []
        for window, origin in ((free, (0, 0)), (free, (0, 0)), (free, (0, 1)), (wall, (0, 2))):
            field.observe(window, origin)  # the same window again: nothing new
            got.append(field.calls)
        assert got == calls, refresh
        assert field.known[:3, :5].all() and field.blocked[0, 4]
