"""The shipped models' training maps rebuilt from their records (imipath.evaluation.provenance),
and the content index that says whether a map lies inside them, rotated or reflected or not."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from imipath.data.augment import transform_array
from imipath.data.holdout import ContentIndex, WindowIndex
from imipath.errors import ConfigError
from imipath.evaluation.provenance import MODELS, model_maps

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from recovery_validation import generated  # noqa: E402


def test_a_rotated_or_reflected_training_map_is_inside(shared_data: Path) -> None:
    """The ``default`` model trained with the 8 rotations and reflections of its maps: each
    transform of a training map, or of a window of one, lies inside its training data."""
    maps = model_maps("default", "train", shared_data, limit=12)
    assert len(maps) == 12 and len({m.shape for m in maps}) > 1  # sides 11..40
    index = ContentIndex(maps)
    for g in range(8):
        assert index.holds(transform_array(maps[3], g))
        assert index.holds(transform_array(maps[7][1:10, 2:11], g))
    assert index.holds(np.random.default_rng(0).random((9, 9)) < 0.3) is False


def test_the_field_priors_epoch_choice_maps_lie_inside_its_training_maps(
    shared_data: Path,
) -> None:
    """Two of the 50 maps the shipped ``plus`` epoch was chosen on (benchmarks/prior_levers.py)
    are windows of its generated 32x32 training maps: map 32 as it stands, map 2 transposed
    (reflected across the main diagonal; docs/data.md)."""
    train = model_maps("plus", "train", shared_data, limit=577)
    picks = [grid for grid, _, _ in generated(30, 50)]
    index = ContentIndex(train)
    assert [k for k, grid in enumerate(picks) if index.holds(grid)] == [2, 32]
    plain = WindowIndex(train, 30)
    assert plain.find(picks[2]) is None and plain.find(transform_array(picks[2], 7)) is not None


def test_every_model_has_a_record_and_bad_names_are_refused(shared_data: Path) -> None:
    assert len(model_maps("paper_astar", "val", shared_data)) == 801  # its record's val maps
    assert model_maps("dynamic", "val", shared_data) == []  # held-out scenes of its own set
    for model in MODELS:
        assert len(model_maps(model, "train", shared_data, limit=1)) == 1, model
    with pytest.raises(ConfigError):
        model_maps("nope", "train", shared_data)
    with pytest.raises(ConfigError):
        model_maps("plus", "test", shared_data)
