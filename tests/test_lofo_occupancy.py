"""scripts/lofo_occupancy.py: the training seed reaches the training and nothing else, and the
table over the seeds reads the seeds' printed outputs and path lengths."""

from __future__ import annotations

import importlib.util
import json
import statistics
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest
from scipy import stats

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def lofo() -> ModuleType:
    spec = importlib.util.spec_from_file_location(
        "lofo_occupancy", ROOT / "scripts/lofo_occupancy.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclass looks its module up
    spec.loader.exec_module(module)
    return module


def test_the_seed_reaches_the_training_config_and_not_the_maps(
    lofo: ModuleType, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    map_seeds: list[int] = []
    configs: list[Any] = []

    def maps(i: int, side: int, *, seed: int, data_dir: Any, families: Any) -> None:
        map_seeds.append(seed)

    def trained(train: Any, cal: Any, run: Path, cfg: Any, *, record: Any) -> str:
        configs.append(cfg)
        return "net"

    def calibrated(net: Any, cal: Any, cfg: Any, work: Path, run: Path, record: Any) -> Any:
        (work / "occupancy.safetensors").parent.mkdir(parents=True, exist_ok=True)
        (work / "occupancy.safetensors").write_text("model")
        return work / "occupancy.safetensors", {}

    monkeypatch.setattr(lofo, "training_instance", maps)
    monkeypatch.setattr(lofo, "samples", lambda path, insts, stride: insts)
    monkeypatch.setattr(lofo, "validation_instance", lambda i: i)
    monkeypatch.setattr(lofo, "train_occnet", trained)
    monkeypatch.setattr(lofo, "calibrate", calibrated)
    lofo.train("mazes", tmp_path / "seed2", 4, 1, seed=2)
    lofo.train("mazes", tmp_path / "seed0", 4, 1)
    assert [c.seed for c in configs] == [2, 0]
    assert map_seeds == [0] * 8  # the training maps do not change with the seed
    lofo.train("mazes", tmp_path / "seed2", 4, 1, seed=2)  # the model is there: no training
    assert len(configs) == 2


BASE = [10.0, 10.0, 10.0, 10.0]
MODEL = {0: [9.0, 10.0, 8.0, 11.0], 1: [9.0, 9.0, 9.0, 9.5]}
TWIN = [10.0, 10.0, 9.0, 10.0]


def _output(root: Path, seed: int, ratio: dict[str, str] | None = None) -> str:
    """A printed output of one seed (with a training log line), its lengths beside its model."""
    model = f"runs/s{seed}/mazes/occupancy.safetensors"
    rows = {
        "astar_local": BASE,
        "occupancy, model without F": MODEL[seed],
        "occupancy, model without F, check=50": MODEL[seed],
        "prior-free twin": TWIN,
        "occupancy, shipped model (saw F)": TWIN,
    }
    lengths = {"family": "mazes", "seed": seed, "lengths": rows}
    (root / model).parent.mkdir(parents=True)
    (root / model).parent.joinpath("lengths.json").write_text(json.dumps(lengths))
    lines = [
        "mazes: model ready in 3 s",
        "",
        f"left out: mazes (4 maps), model {model}",
        "",
        "| planner | SR | paired | APL ratio | Wilcoxon p |",
        "|---|---:|---:|---:|---:|",
    ]
    for label, ln in rows.items():
        mean = statistics.fmean(o / b for b, o in zip(BASE, ln, strict=True))
        r = (ratio or {}).get(label, f"{mean:.3f}")
        lines.append(f"| {label} | 100% | 4 | {r} | 0.{seed}5 (-) |")
    return "\n".join(lines)


def _cells(text: str, label: str) -> dict[str, str]:
    rows = [ln for ln in text.splitlines() if ln.startswith("| ")]
    header = [c.strip() for c in rows[0].strip("|").split("|")]
    hit = next(ln for ln in rows if ln.startswith(f"| {label} |"))
    return dict(zip(header, [c.strip() for c in hit.strip("|").split("|")], strict=True))


def test_the_summary_gives_each_seed_their_mean_range_and_the_pooled_test(
    lofo: ModuleType, tmp_path: Path
) -> None:
    text = lofo.summary([_output(tmp_path, 0), _output(tmp_path, 1)], [0, 1], root=tmp_path)
    assert "left out: mazes (4 maps; training seeds 0, 1)" in text
    row = _cells(text, "occupancy, model without F")
    assert (row["seed 0"], row["seed 1"]) == ("0.950", "0.912")
    assert (row["mean"], row["min-max"]) == ("0.931", "0.912-0.950")
    assert row["p, seed 0 / seed 1"] == "0.05 (-) / 0.15 (-)"
    d = np.array([o - b for s in (0, 1) for b, o in zip(BASE, MODEL[s], strict=True)])
    assert row["pooled pairs"] == "8"
    assert row["pooled p"] == f"{stats.wilcoxon(d).pvalue:.2g} (-)"
    mean = (d[:4] + d[4:]) / 2
    assert row["per-map mean p"] == f"{stats.wilcoxon(mean).pvalue:.2g} (-)"
    twin = _cells(text, "prior-free twin")
    assert (twin["mean"], twin["min-max"], twin["pooled p"]) == ("0.975", "0.975-0.975", "")


def test_the_summary_refuses_lengths_of_another_run(lofo: ModuleType, tmp_path: Path) -> None:
    other = _output(tmp_path, 1, ratio={"occupancy, model without F": "0.913"})
    with pytest.raises(SystemExit, match="not the printed table's run"):
        lofo.summary([_output(tmp_path, 0), other], [0, 1], root=tmp_path)


def test_the_pooled_test_takes_the_seeds_whose_lengths_are_there(
    lofo: ModuleType, tmp_path: Path
) -> None:
    first, second = _output(tmp_path, 0), _output(tmp_path, 1)
    (tmp_path / "runs/s0/mazes/lengths.json").unlink()
    row = _cells(lofo.summary([first, second], [0, 1], root=tmp_path), "occupancy, model without F")
    assert (row["seed 0"], row["seed 1"], row["pooled pairs"]) == ("0.950", "0.912", "4")


def test_the_pages_read_mean_worst_and_best_from_the_summary(
    lofo: ModuleType, tmp_path: Path
) -> None:
    from imipath.evaluation.figures import FIGURES
    from imipath.evaluation.pages import Results

    text = lofo.summary([_output(tmp_path, 0), _output(tmp_path, 1)], [0, 1], root=tmp_path)
    seeds = tmp_path / "docs/occupancy_plots/lofo_occupancy_seeds.md"
    seeds.parent.mkdir(parents=True)
    seeds.write_text(text)
    figure, row = FIGURES["lofo_seeds"], "occupancy,_model_without_F"
    got = [figure(Results(tmp_path), row, column, "mazes") for column in ("mean", "worst", "best")]
    assert got == ["0.931", "0.950", "0.912"]
