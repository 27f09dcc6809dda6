"""What a new user meets first: the skip policy of CI, the light install, the Gymnasium env."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
pytest_plugins = ["pytester"]


# --- CI fails when a shipped feature's test skips -------------------------------------------


SKIPPING_TESTS = """
import pytest

def test_missing_dependency():
    pytest.importorskip("no_such_package_anywhere")

def test_pogema_comparison():
    pytest.skip("pogema is not installed")

def test_runs():
    assert True
"""


@pytest.mark.parametrize(("ci", "failed", "skipped"), [("true", 1, 1), ("", 0, 2)])
def test_ci_fails_on_a_skip_outside_the_allowed_list(
    pytester: pytest.Pytester, monkeypatch: pytest.MonkeyPatch, ci: str, failed: int, skipped: int
) -> None:
    monkeypatch.setenv("CI", ci)
    pytester.makeconftest((ROOT / "tests" / "conftest.py").read_text())
    pytester.makepyfile(test_skips=SKIPPING_TESTS)
    result = pytester.runpytest("-p", "no:cacheprovider")
    result.assert_outcomes(passed=1, failed=failed, skipped=skipped)
    if failed:
        result.stdout.fnmatch_lines(["*skipped in CI*no_such_package_anywhere*ALLOWED_SKIPS*"])


# --- Gymnasium: the light install and sb3-contrib --------------------------------------------


def test_envs_without_gymnasium_names_the_extra() -> None:
    code = """
import sys
sys.modules["gymnasium"] = None
from imipath.errors import MissingExtraError
for module in ("imipath.envs", "imipath.envs.grid_nav"):
    try:
        __import__(module)
    except MissingExtraError as exc:
        assert 'pip install "imipath[gym]"' in str(exc), exc
    else:
        raise SystemExit(f"{module} imported without gymnasium")
"""
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False
    )
    assert run.returncode == 0, run.stderr


def test_action_masks_match_the_legal_moves() -> None:
    pytest.importorskip("gymnasium")
    from imipath.envs.grid_nav import GridNavEnv

    grid = np.zeros((12, 12), dtype=bool)
    grid[4, 5] = grid[5, 6] = True
    env = GridNavEnv(allow_stop=True)
    _, info = env.reset(options={"grid": grid, "start": (5, 5), "goal": (9, 9)})
    masks = env.action_masks()
    assert masks.dtype == bool and masks.shape == (9,)
    np.testing.assert_array_equal(masks, info["action_mask"].astype(bool))
    assert not masks[0] and not masks[2] and masks[8]  # N and E blocked; STOP always legal
    for action in np.flatnonzero(~masks):
        env.reset(options={"grid": grid, "start": (5, 5), "goal": (9, 9)})
        assert env.step(int(action))[4]["collision"]


def test_maskable_ppo_learns_and_respects_the_masks() -> None:
    gymnasium = pytest.importorskip("gymnasium")
    sb3_contrib = pytest.importorskip("sb3_contrib")
    from imipath.envs.grid_nav import GridNavEnv

    class CountCollisions(gymnasium.Wrapper):  # type: ignore[misc]
        collisions = 0

        def step(self, action):  # type: ignore[no-untyped-def]
            out = super().step(action)
            CountCollisions.collisions += int(out[4]["collision"])
            return out

        def action_masks(self) -> np.ndarray:
            return self.env.unwrapped.action_masks()

    env = CountCollisions(GridNavEnv(size=12, family="forest", max_steps=40))
    model = sb3_contrib.MaskablePPO(
        "MlpPolicy", env, n_steps=64, batch_size=32, n_epochs=1, seed=0, device="cpu"
    )
    model.learn(total_timesteps=256)
    assert model.num_timesteps >= 256
    obs, _ = env.reset(seed=1)
    for _ in range(40):
        action, _ = model.predict(obs, action_masks=env.action_masks())
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    assert CountCollisions.collisions == 0
