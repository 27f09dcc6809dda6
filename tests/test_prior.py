"""Priors by name: the PRIORS registry, the network loader, check_model."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest

from imipath.errors import CheckpointError, ConfigError
from imipath.grid.formats import parse_ascii
from imipath.observe.encode import ObservationEncoder
from imipath.planners import make_planner
from imipath.prior import PRIORS, UniformPrior, check_model, is_registered_prior, resolve


@dataclass(frozen=True)
class EastPrior:
    """A test prior that always prefers one move."""

    move: int = 2
    encoder: ObservationEncoder = field(default_factory=ObservationEncoder)

    def probs(self, obs: np.ndarray) -> np.ndarray:
        phi = np.full((obs.shape[0], 8), 0.01, dtype=np.float32)
        phi[:, self.move] = 0.93
        return phi


def test_registered_priors_are_made_by_spec_and_shared() -> None:
    PRIORS.register("test_east", EastPrior)
    try:
        assert is_registered_prior("test_east@move=3")
        prior = resolve("test_east@move=3")
        assert isinstance(prior, EastPrior) and prior.move == 3
        assert resolve("test_east@move=3") is prior  # loaded once per process
        check_model("test_east")
        grid = parse_ascii(".....\n.....\n.....")
        result = make_planner("imipath_astar_local", model="test_east").plan(grid, (0, 0), (2, 4))
        assert result.solved
    finally:
        PRIORS._entries.pop("test_east")


def test_uniform_and_string_entry_points() -> None:
    assert isinstance(resolve("uniform"), UniformPrior)
    PRIORS.register("test_by_path", "imipath.prior:UniformPrior")
    try:
        assert isinstance(resolve("test_by_path"), UniformPrior)
    finally:
        PRIORS._entries.pop("test_by_path")
    PRIORS.register("test_broken", "no_such_package.priors:Nothing")
    try:
        with pytest.raises(ConfigError, match="cannot load entry point"):
            resolve("test_broken")
    finally:
        PRIORS._entries.pop("test_broken")


def test_other_names_go_to_the_network_loader() -> None:
    with pytest.raises(CheckpointError, match="no shipped move prior named 'no_such_model'"):
        resolve("no_such_model")
    check_model("no_such_model")  # a bare name is checked when loaded
    with pytest.raises(ConfigError, match="neither"):
        check_model("runs/missing.onnx")
