"""Ablation studies: the win-ratio rule, the t interval, a tiny study end to end, its resume
after an interruption, the figure, and the command's bad arguments."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy import stats

from imipath.cli.main import main
from imipath.errors import ConfigError, DatasetError
from imipath.evaluation import ablation
from imipath.evaluation.ablation import Outcome, Protocol, is_win, t_interval, win_ratio
from imipath.evaluation.ablation_report import page_markdown

pytest.importorskip("torch")

SQRT2 = math.sqrt(2.0)


# --- the AS expert (the expert study's weakest) ---------------------------------------------------


def test_as_expert_demonstrates_legal_paths_no_shorter_than_optimal() -> None:
    from imipath.data.experts import available_experts, make_expert
    from imipath.grid.paths import check_path, path_length
    from imipath.search.dijkstra import distance_field

    assert "as" in available_experts() and make_expert("as").variant == "as"
    grid = np.zeros((12, 12), dtype=bool)
    grid[6, :9] = True  # a wall with a gap on the right
    start, goal = (0, 0), (11, 0)
    expert = make_expert("as")
    path = expert.trajectory(grid, start, goal, rng=np.random.default_rng(0))
    assert path is not None
    check_path(grid, path, start, goal)
    assert path_length(path) >= float(distance_field(grid, goal)[start]) - 1e-9
    assert path == expert.trajectory(grid, start, goal, rng=np.random.default_rng(0))


# --- the WR rule -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("policy", "reference", "win"),
    [
        (Outcome(True, 12.0), Outcome(False, 0.0), True),  # only the policy reaches the goal
        (Outcome(True, 10.0), Outcome(True, 12.0), True),  # shorter
        (Outcome(True, 12.0), Outcome(True, 12.0), True),  # tie: a win
        (Outcome(True, 1.0 + 2 * SQRT2), Outcome(True, SQRT2 + 1.0 + SQRT2), True),  # float tie
        (Outcome(True, 12.5), Outcome(True, 12.0), False),  # longer
        (Outcome(False, 3.0), Outcome(True, 12.0), False),  # policy fails
        (Outcome(False, 0.0), Outcome(False, 0.0), False),  # both fail
    ],
)
def test_is_win(policy: Outcome, reference: Outcome, win: bool) -> None:
    assert is_win(policy, reference) is win


def test_win_ratio_counts_the_wins() -> None:
    reference = [Outcome(True, 5.0), Outcome(False, 0.0), Outcome(True, 7.0), Outcome(True, 4.0)]
    policy = [Outcome(True, 5.0), Outcome(True, 30.0), Outcome(True, 7.5), Outcome(False, 0.0)]
    assert win_ratio(policy, reference) == 0.5  # tie + reference failure; longer + failure
    with pytest.raises(ConfigError):
        win_ratio(policy[:3], reference)
    with pytest.raises(ConfigError):
        win_ratio([], [])


# --- the confidence interval -------------------------------------------------------------------


@pytest.mark.parametrize("values", [[0.2, 0.35, 0.31], [0.5, 0.52, 0.49, 0.61, 0.55], [0.0, 1.0]])
def test_t_interval_matches_scipy(values: list[float]) -> None:
    mean, low, high = t_interval(values)
    x = np.asarray(values)
    lo, hi = stats.t.interval(0.95, len(x) - 1, loc=x.mean(), scale=stats.sem(x))
    assert mean == pytest.approx(x.mean())
    assert (low, high) == pytest.approx((lo, hi), rel=1e-12)


def test_t_interval_edge_cases() -> None:
    mean, low, high = t_interval([0.4])
    assert mean == 0.4 and math.isnan(low) and math.isnan(high)
    assert t_interval([0.3, 0.3, 0.3]) == pytest.approx((0.3, 0.3, 0.3))
    with pytest.raises(ConfigError):
        t_interval([])


def test_summary_rows_use_the_interval() -> None:
    points = [{"setting": "a", "epoch": 1, "wr": w} for w in (0.1, 0.2, 0.4)] + [
        {"setting": "b", "epoch": 1, "wr": 0.7}
    ]
    rows = {r["setting"]: r for r in ablation.summarize_points(points)}
    assert rows["a"]["seeds"] == 3
    assert (rows["a"]["ci_low"], rows["a"]["ci_high"]) == pytest.approx(
        t_interval([0.1, 0.2, 0.4])[1:]
    )
    assert rows["b"]["seeds"] == 1 and math.isnan(rows["b"]["ci_low"])


# --- a tiny study: same code path as the full ones -----------------------------------------------

TINY = Protocol(
    instances=4,
    epochs=2,
    seeds=2,
    demo_scale=10**6,  # every data-scale count becomes 10 demonstrations: 2 runs in all
    sizes=(11, 14),
    val_samples=100,
    batch_size=64,
    fov_instances=3,
)


def test_settings_of_every_study() -> None:
    full = Protocol()
    scale = ablation.study_settings("data-scale", full)
    assert [s.demonstrations for s in scale] == [10_000, 20_000, 100_000, 200_000, 300_000]
    assert full.unit == "sample" and scale[0].label == "1e4 demos"
    arch = ablation.study_settings("architecture", full)
    assert [s.arch for s in arch] == ["mlp", "policy_head", "cnn", "fcn", "stapnet", "stapnet"]
    assert arch[-1].planner == ablation.IMIPATH and arch[-1].run_name == arch[-2].run_name
    experts = ablation.study_settings("expert", full)
    assert [s.expert for s in experts] == ["as", "pfaco", "astar"]
    assert experts[-1].run_name == scale[2].run_name  # one run serves three studies
    with pytest.raises(ConfigError):
        ablation.study_settings("nope", full)
    from imipath.training.config import resolve_target

    for s in experts:  # every run learns its expert's own moves, A*_Global's included
        config = ablation.train_config(s, 0, full, 1000, 1)
        assert resolve_target(config, s.expert) == "onehot" and not config.augment
        assert config.patience == 0 and config.epochs == full.epochs


def test_validation_queries_are_fixed_and_not_training_maps(tmp_path: Path) -> None:
    a = ablation.validation_queries(TINY)
    b = ablation.validation_queries(TINY)
    assert len(a) == TINY.instances
    for (ga, sa, ta), (gb, sb, tb) in zip(a, b, strict=True):
        assert np.array_equal(ga, gb) and sa == sb and ta == tb


def _points(out: Path) -> list[tuple[str, int, int, float]]:
    rows = ablation.read_csv(out / "data-scale" / "curves.csv")
    return [(r["setting"], int(r["seed"]), int(r["epoch"]), float(r["wr"])) for r in rows]


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A tiny data-scale study run without interruption."""
    out = tmp_path_factory.mktemp("ablation") / "whole"
    ablation.run_study("data-scale", out, TINY)
    return out


def test_tiny_study_writes_every_curve_point(finished: Path) -> None:
    points = _points(finished)
    assert len(points) == 5 * TINY.seeds * TINY.epochs
    assert all(0.0 <= p[3] <= 1.0 for p in points)
    run = ablation.run_dir(finished, ablation.study_settings("data-scale", TINY)[0], 0)
    assert sorted(p.name for p in (run / "epochs").iterdir()) == [
        "epoch-000.safetensors",
        "epoch-001.safetensors",
    ]
    summary = ablation.read_csv(finished / "data-scale" / "summary.csv")
    assert {r["seeds"] for r in summary} == {"2"}


def test_curve_point_counts_by_hand(finished: Path, tmp_path: Path) -> None:
    """Against the reference's 4 paths (all reached), one run's epoch 2 is rewritten as: an
    equal path, one a cell shorter, one a cell longer, a failure. By hand: WR 2/4 (the tie
    is a win), and wins / ties / losses 1 / 1 / 2."""
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(finished, out)
    reference = json.loads((out / "validation.json").read_text())["outcomes"]
    assert all(solved for solved, _ in reference)
    (r0, _), (r1, _), (r2, _) = ((n, s) for s, n in reference[:3])
    setting = ablation.study_settings("data-scale", TINY)[0]
    path = ablation.run_dir(out, setting, 0) / "outcomes.json"
    stored = json.loads(path.read_text())
    stored["stapnet"]["1"] = [[True, r0], [True, r1 - 1.0], [True, r2 + 1.0], [False, 3.0]]
    path.write_text(json.dumps(stored))
    ablation.collect(out, "data-scale", TINY)
    row = next(
        r
        for r in ablation.read_csv(out / "data-scale" / "curves.csv")
        if r["setting"] == setting.label and r["seed"] == "0" and r["epoch"] == "2"
    )
    assert float(row["wr"]) == 0.5
    assert [row[k] for k in ("wins", "ties", "losses", "solved")] == ["1", "1", "2", "3"]


def test_demonstrations_are_the_first_training_samples(finished: Path) -> None:
    from imipath.data import open_dataset

    data = ablation.data_dir(finished, "astar", 10)
    assert len(open_dataset(data, "train")) == 10  # the paper's unit: one sample each
    assert ablation.samples_for_demonstrations(data, 10, "sample") == 10
    with pytest.raises(DatasetError):
        ablation.samples_for_demonstrations(data, 11, "sample")


def test_demonstrations_counted_as_trajectories(tmp_path: Path) -> None:
    from imipath.data import open_dataset
    from imipath.training.samples import from_dataset

    protocol = replace(TINY, unit="trajectory")
    assert ablation.study_settings("data-scale", protocol)[0].label.startswith("1e4 trajectories")
    data = ablation.prepare_data(tmp_path, "astar", 10, protocol)
    n = ablation.samples_for_demonstrations(data, 10, "trajectory")
    ds = open_dataset(data, "train")
    assert n > 10 and len(ds) >= n
    ids = from_dataset(ds, limit=n).map_ids
    assert np.array_equal(np.unique(ids), np.sort(ds.maps[:10, 0]))
    with pytest.raises(DatasetError):
        ablation.samples_for_demonstrations(data, len(ds.maps) + 1, "trajectory")
    with pytest.raises(ConfigError):
        replace(TINY, unit="map")


def test_datasets_of_one_expert_are_nested(finished: Path, tmp_path: Path) -> None:
    from imipath.data import open_dataset
    from imipath.training.samples import from_dataset

    small = ablation.data_dir(finished, "astar", 10)
    large = ablation.prepare_data(tmp_path, "astar", 30, TINY)
    a, b = open_dataset(small, "train"), open_dataset(large, "train")
    assert len(b) == 30
    sa, sb = from_dataset(a, limit=10), from_dataset(b, limit=10)
    assert np.array_equal(sa.bits, sb.bits) and np.array_equal(sa.moves, sb.moves)
    assert np.array_equal(open_dataset(small, "val").maps, open_dataset(large, "val").maps)


def test_an_interrupted_study_resumes_where_it_stopped(
    finished: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "killed"
    real_save = ablation.runs._save_epoch
    calls = {"n": 0}

    def kill_on_third_epoch(*args: object, **kwargs: object) -> None:
        calls["n"] += 1
        if calls["n"] == 3:  # second run, first epoch: the state is saved, the copy is not
            raise KeyboardInterrupt
        real_save(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(ablation.runs, "_save_epoch", kill_on_third_epoch)
    with pytest.raises(KeyboardInterrupt):
        ablation.run_study("data-scale", out, TINY)
    monkeypatch.setattr(ablation.runs, "_save_epoch", real_save)
    first = ablation.run_dir(out, ablation.study_settings("data-scale", TINY)[0], 0)
    second = ablation.run_dir(out, ablation.study_settings("data-scale", TINY)[0], 1)
    assert not (second / "epochs").exists()
    page = page_markdown(out, TINY, {})
    assert "Partial results" in page and "1 of 2 runs complete" in page
    done = (first / "metrics.json").stat().st_mtime_ns

    trained: list[str] = []
    import imipath.training.trainer as trainer

    real_train = trainer.train

    def counting_train(data: Path, run: Path, *args: Any, **kwargs: Any) -> Any:
        trained.append(str(run))
        return real_train(data, run, *args, **kwargs)

    monkeypatch.setattr(trainer, "train", counting_train)
    ablation.run_study("data-scale", out, TINY)
    assert trained == [str(second)]  # the finished run is not trained again
    assert (first / "metrics.json").stat().st_mtime_ns == done
    assert _points(out) == _points(finished)  # same weights, same outcomes, same WR
    assert "Partial results" not in page_markdown(out, TINY, {})


@pytest.mark.slow  # spawning two workers with torch costs more than the study itself
def test_a_process_pool_gives_the_same_curves(finished: Path, tmp_path: Path) -> None:
    result = ablation.run_study("data-scale", tmp_path / "pool", TINY, workers=2)
    assert len(result.points) == 5 * TINY.seeds * TINY.epochs
    assert _points(tmp_path / "pool") == _points(finished)


def test_another_protocol_in_the_same_folder_is_refused(finished: Path) -> None:
    with pytest.raises(ConfigError, match="another protocol"):
        ablation.run_study("data-scale", finished, Protocol(instances=5))


def test_figure_png_and_pdf(finished: Path, tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    from imipath.viz.ablation import plot_win_ratio

    rows = ablation.read_csv(finished / "data-scale" / "summary.csv")
    paths = plot_win_ratio(rows, title="data scale", out=tmp_path / "fig")
    assert [p.name for p in paths] == ["fig.png", "fig.pdf"]
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert paths[1].read_bytes()[:5] == b"%PDF-"


def test_report_redraws_and_publishes_without_training(finished: Path, tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    target = tmp_path / "docs" / "ablations.md"
    argv = ["ablate", "--study", "data-scale", "--out", str(finished), "--report"]
    assert main([*argv, "--publish", str(target)]) == 0
    page = target.read_text()
    assert "![data-scale](ablations_plots/data-scale.png)" in page
    assert (tmp_path / "docs" / "ablations_plots" / "data-scale.pdf").is_file()
    curves = tmp_path / "docs" / "ablations_plots" / "data-scale_curves.csv"
    assert curves.read_text() == (finished / "data-scale" / "curves.csv").read_text()
    summary = curves.with_name("data-scale_summary.csv")
    assert summary.read_text() == (finished / "data-scale" / "summary.csv").read_text()
    assert "| 2 | " in page and "Mean WR [95% CI] per epoch" in page
    assert f"<!-- generated: ablation.epochs {summary} -->\nMean WR" in page  # imipath docs
    assert "| 1e4 demos / 1000000 | 2 | 2 |" in page and "W / T / L vs A*_Local" in page
    instances = curves.with_name("data-scale_instances.csv")
    rows = ablation.read_csv(instances)
    assert instances.read_text() == (finished / "data-scale" / "instances.csv").read_text()
    assert len(rows) == TINY.instances * (2 + 5 * TINY.seeds)  # reference, twin, every run
    assert {r["planner"] for r in rows if r["seed"] == ""} == {"astar_local", ablation.TWIN}
    assert "Verdict: **" in page and "sign test p = " in page
    assert "Partial results" not in page
    assert (finished / "ablations.md").read_text().count(
        "![data-scale](data-scale/figure.png)"
    ) == 1


# --- the command -------------------------------------------------------------------------------


def test_the_command_knows_every_study() -> None:
    from imipath.cli import ablate

    assert ablate.STUDY_NAMES == ablation.STUDIES


def test_bad_arguments_exit_with_code_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = str(tmp_path / "o")
    assert_exit_2 = [
        ["ablate", "--out", out],  # --study missing
        ["ablate", "--study", "nope", "--out", out],
        ["ablate", "--study", "expert"],  # --out missing
        ["ablate", "--study", "expert", "--out", out, "--seeds", "0"],
        ["ablate", "--study", "expert", "--out", out, "--epochs", "x"],
        ["ablate", "--study", "expert", "--out", out, "--executor", "dask"],
        ["ablate", "--study", "expert", "--out", out, "--unit", "map"],
    ]
    for argv in assert_exit_2:
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2, argv
    (tmp_path / "o").mkdir()
    (tmp_path / "o" / "protocol.json").write_text('{"instances": 7}')
    assert main(["ablate", "--study", "expert", "--out", out, "--quick"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("imipath: error:") and "another protocol" in err[-1]


def test_paired_counts_and_sign_test_by_hand() -> None:
    """9 wins (6 shorter, 3 where only ``a`` reaches the goal), 5 ties (3 equal paths, 2 both
    failed), 1 loss: the two-sided sign test on 9 of 10 is 2 * (1 + 10) / 2**10."""
    a = [Outcome(True, 10.0)] * 6 + [Outcome(True, 30.0)] * 3
    b = [Outcome(True, 11.0)] * 6 + [Outcome(False, 0.0)] * 3
    a += [Outcome(True, 1.0 + 2 * SQRT2)] * 3 + [Outcome(False, 0.0)] * 2 + [Outcome(True, 9.0)]
    b += [Outcome(True, SQRT2 + 1.0 + SQRT2)] * 3 + [Outcome(False, 5.0)] * 2 + [Outcome(True, 8.0)]
    got = ablation.paired(a, b)
    assert (got.wins, got.ties, got.losses) == (9, 5, 1)
    assert got.p == pytest.approx(22 / 1024, rel=1e-12) and got.significant() == 1
    back = ablation.paired(b, a)
    assert (back.wins, back.losses, back.significant()) == (1, 9, -1)
    assert ablation.paired(a[:3], a[:3]).p == 1.0  # only ties: nothing to test
    assert ablation.paired(a[:2] + a[-1:], b[:2] + b[-1:]).significant() == 0  # 2 vs 1
    with pytest.raises(ConfigError):
        ablation.paired(a, b[:3])


def _outcomes(wins: int, ties: int, losses: int) -> tuple[list[Outcome], list[Outcome]]:
    """Outcomes of ``a`` and ``b`` on ``wins + ties + losses`` instances with those counts."""
    a = [Outcome(True, 5.0)] * wins + [Outcome(True, 6.0)] * ties + [Outcome(True, 7.0)] * losses
    return a, [Outcome(True, 6.0)] * len(a)


def test_reading_decides_by_the_paired_test() -> None:
    """WR bands cannot decide a verdict any more: two settings with equal WR but 30 wins and
    no loss on the same instances are apart; 12 wins and 8 losses are not."""
    from imipath.evaluation.ablation_report import reading_lines

    protocol = Protocol(seeds=1)
    labels = [s.label for s in ablation.study_settings("data-scale", protocol)]
    base = [Outcome(True, 6.0)] * 40
    better, _ = _outcomes(30, 10, 0)
    mixed, _ = _outcomes(12, 20, 8)
    outs = {labels[0]: base, labels[1]: base, labels[2]: base, labels[3]: better}
    outs[labels[4]] = [  # 3e5 against 2e5: 12 shorter, 8 longer
        Outcome(True, b.length + (-1.0 if i < 12 else 1.0 if i >= 32 else 0.0))
        for i, b in enumerate(better)
    ]
    grow = {k: {"0": v} for k, v in outs.items()}
    text = "\n".join(reading_lines("data-scale", grow, protocol))
    assert "Verdict: **agrees**" in text and "W/T/L 30/10/0" in text and "W/T/L 12/20/8" in text
    grow[labels[4]] = {"0": [Outcome(True, 1.0)] * 40}  # still growing past 2e5
    assert "Verdict: **disagrees**" in "\n".join(reading_lines("data-scale", grow, protocol))
    grow[labels[3]] = {"0": mixed}  # 2e5 against 1e4: 12 wins, 8 losses, not significant
    grow[labels[4]] = {"0": mixed}
    assert "Verdict: **not shown**" in "\n".join(reading_lines("data-scale", grow, protocol))
    experts = [s.label for s in ablation.study_settings("expert", protocol)]
    good = {experts[0]: base, experts[1]: better, experts[2]: better}
    ordered = {k: {"0": v} for k, v in good.items()}
    assert "**agrees**" in "\n".join(reading_lines("expert", ordered, protocol))
    ordered[experts[0]] = {"0": [Outcome(True, 1.0)] * 40}
    assert "**disagrees**" in "\n".join(reading_lines("expert", ordered, protocol))


def test_reading_pools_seeds_and_tests_the_twin() -> None:
    """The ImiPath curve against its twin (one untrained rollout, paired with every seed): 2
    seeds of 16 wins, 72 ties, 12 losses pool to 32/144/24, which is no significant gain."""
    from imipath.evaluation.ablation.study import TWIN_LABEL
    from imipath.evaluation.ablation_report import pooled, reading_lines

    protocol = Protocol(seeds=2)
    settings = ablation.study_settings("architecture", protocol)
    imipath, twin = _outcomes(16, 72, 12)
    outs = {s.label: {"0": twin, "1": twin} for s in settings}
    outs[settings[-1].label] = {"0": imipath, "1": imipath}
    outs[TWIN_LABEL] = {"": twin}
    got = pooled(settings[-1].label, TWIN_LABEL, outs)
    assert (got.wins, got.ties, got.losses) == (32, 144, 24) and got.significant() == 0
    text = "\n".join(reading_lines("architecture", outs, protocol))
    assert "above its prior-free twin" in text and "W/T/L 32/144/24" in text


def test_cpu_time_is_summed_over_calls_and_shown(finished: Path, tmp_path: Path) -> None:
    import shutil

    from imipath.evaluation.ablation_report import CPU_FILE, record_cpu

    out = tmp_path / "copy"
    shutil.copytree(finished, out)
    record_cpu(out / "data-scale", 1800.0)
    record_cpu(out / "data-scale", 1800.0)
    assert json.loads((out / "data-scale" / CPU_FILE).read_text()) == {"cpu_s": 3600.0, "calls": 2}
    page = page_markdown(out, TINY, {})
    assert "2 call(s)): 1.00 CPU-hours" in page
    assert "Total CPU time of the 1 studies here: 1.00 CPU-hours" in page
