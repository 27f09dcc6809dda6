"""The Gymnasium environment ``imipath/GridNav-v0``."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import imipath.envs  # noqa: E402
from imipath.envs.grid_nav import GridNavEnv  # noqa: E402
from imipath.errors import ConfigError, EpisodeError, QueryError  # noqa: E402
from imipath.grid.moves import MOVE_COST  # noqa: E402
from imipath.observe.encode import ObservationEncoder  # noqa: E402
from imipath.observe.window import crop_window  # noqa: E402
from imipath.search.dijkstra import distance_field  # noqa: E402


@pytest.mark.parametrize("allow_stop", [False, True])
def test_check_env_is_clean(allow_stop: bool) -> None:
    env = gymnasium.make(imipath.envs.ENV_ID, allow_stop=allow_stop, render_mode="rgb_array")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught] == []
    assert env.action_space.n == 8 + allow_stop


def test_registered_and_module_syntax() -> None:
    assert imipath.envs.ENV_ID in gymnasium.registry
    env = gymnasium.make("imipath.envs:imipath/GridNav-v0", size=16)
    assert isinstance(env.unwrapped, GridNavEnv)
    imipath.envs.register_envs()  # a second call is harmless


def test_seeding_is_reproducible() -> None:
    def rollout(seed: int) -> list[tuple[bytes, float]]:
        env = GridNavEnv(size=20)
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        out = [(obs.tobytes(), 0.0)]
        for _ in range(15):
            obs, reward, term, trunc, _ = env.step(env.action_space.sample())
            out.append((obs.tobytes(), float(reward)))
            if term or trunc:
                break
        return out

    assert rollout(5) == rollout(5)
    assert rollout(5) != rollout(6)


def test_observation_rewards_and_end() -> None:
    grid = np.zeros((12, 12), dtype=bool)
    grid[5, 6] = True
    env = GridNavEnv(fov=5, step_cost=0.1, goal_reward=2.0, collision_penalty=0.5, max_steps=4)
    obs, info = env.reset(options={"grid": grid, "start": (5, 5), "goal": (5, 8)})
    expected = ObservationEncoder(fov=5).encode(
        crop_window(grid, (5, 5), 5), (5, 5), (5, 5), (5, 8), [(5, 5)]
    )
    np.testing.assert_array_equal(obs, expected)
    assert info["action_mask"].tolist() == [1, 0, 0, 0, 1, 1, 1, 1]  # E blocked, NE/SE corner
    obs, reward, term, trunc, info = env.step(2)  # E into the wall
    assert (reward, term, trunc, info["collision"], info["position"]) == (
        -0.5,
        False,
        False,
        True,
        (5, 5),
    )
    _, reward, *_ = env.step(1 + 2)  # SE: a corner cut, forbidden
    assert reward == -0.5
    _, reward, term, trunc, _ = env.step(4)  # S
    assert reward == pytest.approx(-0.1 * MOVE_COST[4]) and not term
    _, _, term, trunc, _ = env.step(2)  # E: the budget of 4 actions is spent
    assert (term, trunc) == (False, True)
    env.reset(options={"grid": np.zeros((12, 12), dtype=bool), "start": (0, 0), "goal": (0, 1)})
    _, reward, term, trunc, _ = env.step(2)
    assert term and not trunc and reward == pytest.approx(2.0 - 0.1)


def test_a_four_connected_world_forbids_the_diagonals() -> None:
    """At ``connectivity=4`` the diagonal actions are masked and collide; a drawn instance is
    solvable by straight moves (free components are 4-connected either way)."""
    env = GridNavEnv(size=16, connectivity=4)
    _, info = env.reset(
        options={"grid": np.zeros((12, 12), dtype=bool), "start": (5, 5), "goal": (6, 6)}
    )
    assert info["action_mask"].tolist() == [1, 0, 1, 0, 1, 0, 1, 0]
    _, reward, _, _, info = env.step(3)  # SE, a diagonal: illegal here
    assert info["collision"] and info["position"] == (5, 5) and reward == -env.collision_penalty
    _, _, _, _, info = env.step(4)  # S
    _, _, term, _, _ = env.step(2)  # E: the goal in two straight moves
    assert term
    _, info = env.reset(seed=3)
    grid, start, goal = env.grid, env.start, env.goal
    assert np.isfinite(distance_field(grid, goal, connectivity=4)[start])
    with pytest.raises(ConfigError, match="connectivity"):
        GridNavEnv(connectivity=6)
    made = gymnasium.make(imipath.envs.ENV_ID, size=16, connectivity=4)
    assert made.unwrapped.connectivity == 4


def test_suite_instance_and_render() -> None:
    env = GridNavEnv(render_mode="rgb_array", cell_px=3)
    _, info = env.reset(options={"suite": "small", "index": 2})
    img = env.render()
    assert img is not None and img.dtype == np.uint8
    assert img.shape == (env.grid.shape[0] * 3, env.grid.shape[1] * 3, 3)
    r, c = info["position"]
    assert tuple(img[3 * r + 1, 3 * c + 1]) == (214, 39, 40)


def test_bad_options_are_typed_errors() -> None:
    env = GridNavEnv(size=16)
    with pytest.raises(ConfigError, match="reset options"):
        env.reset(options={"map": 1})
    with pytest.raises(ConfigError, match="instances"):
        env.reset(options={"suite": "small", "index": 1000})
    with pytest.raises(QueryError):
        env.reset(options={"grid": np.ones((12, 12), dtype=bool), "start": (0, 0), "goal": (1, 1)})
    env.reset(seed=0)
    with pytest.raises(ConfigError, match="action"):
        env.step(8)
    with pytest.raises(ConfigError, match="family"):
        GridNavEnv(family="nope")
    with pytest.raises(ConfigError, match="size"):
        GridNavEnv(size=5)


@pytest.mark.parametrize("action", [None, float("nan"), 3.5, "1", True, np.bool_(True), 10**400])
def test_actions_that_are_not_integers_are_config_errors(action: object) -> None:
    env = GridNavEnv(size=16)
    env.reset(seed=0)
    with pytest.raises(ConfigError, match="action must be an integer"):
        env.step(action)  # type: ignore[arg-type]


def test_integer_actions_of_every_kind_are_taken() -> None:
    env = GridNavEnv(size=16)
    env.reset(seed=0)
    for action in (4, np.int64(4), np.array(4), np.uint8(4)):
        assert env.step(action)[4]["steps"] >= 1  # type: ignore[arg-type]


def test_step_before_reset_is_an_episode_error() -> None:
    with pytest.raises(EpisodeError, match="reset"):
        GridNavEnv(size=16).step(0)


def test_step_after_the_goal_or_the_budget_is_an_episode_error() -> None:
    free = np.zeros((12, 12), dtype=bool)
    env = GridNavEnv(max_steps=3)
    env.reset(options={"grid": free, "start": (0, 0), "goal": (0, 1)})
    assert env.step(2)[2]  # terminated
    with pytest.raises(EpisodeError):
        env.step(2)
    env.reset(options={"grid": free, "start": (0, 0), "goal": (0, 11)})
    assert [env.step(4)[3] for _ in range(3)] == [False, False, True]  # truncated
    with pytest.raises(EpisodeError):
        env.step(4)


@pytest.mark.parametrize(
    "options",
    [{"size": 10**6}, {"size": 50_000}, {"cell_px": 10**5}, {"max_steps": 2**64}, {"fov": 99999},
     {"step_cost": "x"}, {"gamma": float("nan")}],
)  # fmt: skip
def test_sizes_are_bounded_before_anything_is_drawn(options: dict) -> None:
    with pytest.raises(ConfigError):
        GridNavEnv(**options)


def test_stapnet_in_the_env_walks_the_stapnet_planner_path() -> None:
    from imipath.planners import make_planner

    planner = make_planner("stapnet", max_steps=60)
    prior = planner.prior()  # type: ignore[attr-defined]
    env = GridNavEnv(max_steps=60)
    for seed in range(3):
        obs, info = env.reset(seed=seed)
        expected = planner.plan(env.grid, env.start, env.goal).path
        done = False
        while not done:
            phi = prior.probs(obs[None])[0]
            action = int(np.argmax(np.where(info["action_mask"] == 1, phi, -np.inf)))
            obs, _, term, trunc, info = env.step(action)
            done = term or trunc
        assert tuple(env.trajectory) == expected


def test_entry_point_group_names_register_envs() -> None:
    import tomllib
    from importlib import import_module
    from pathlib import Path

    pyproject = Path(__file__).resolve().parents[1] / "pyproject.toml"
    group = tomllib.loads(pyproject.read_text())["project"]["entry-points"]["gymnasium.envs"]
    module, _, attr = group["imipath"].partition(":")
    assert getattr(import_module(module), attr) is imipath.envs.register_envs
