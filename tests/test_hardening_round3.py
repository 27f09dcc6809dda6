"""Bad input and faults, round 3: deletions outside a run, resumes across changed models,
folders of other runs, locks, SIGTERM, huge scenes and sample counts, strict flags, broken
networks, empty paths, and metadata that used to raise a traceback.

The cases are listed in docs/robustness.md.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from test_hardening import run_cli

import imipath
from imipath.cli.main import main
from imipath.errors import CheckpointError, ConfigError
from imipath.grid.formats import parse_ascii, write_ascii

SRC = Path(imipath.__file__).resolve().parents[1]
"""The source the tests import (and run in their subprocesses)."""
PRETRAINED = SRC / "imipath" / "model" / "pretrained"
OPEN_MAP = "\n".join(["." * 9] * 9)


def one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


@contextlib.contextmanager
def held_by_another_run(folder: Path) -> Iterator[None]:
    """Hold ``folder``'s lock as another run would (an open file description of its own)."""
    folder.mkdir(parents=True, exist_ok=True)
    fd = os.open(folder / ".lock", os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        yield
    finally:
        os.close(fd)


def subprocess_env(**extra: str) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(SRC), "OMP_NUM_THREADS": "1", **extra}


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("data") / "ds"
    assert main(["generate", "--out", str(out), "--samples", "40", "--no-progress"]) == 0
    return out


def train_args(data: Path, out: Path, *extra: str) -> list[str]:
    quick = "--epochs 1 --batch-size 64 --val-rollouts 0 --num-threads 1 --no-progress"
    return ["train", "--data", str(data), "--out", str(out), *quick.split(), *extra]


@pytest.fixture()
def open_map(tmp_path: Path) -> Path:
    return write_ascii(tmp_path / "open.txt", parse_ascii(OPEN_MAP))


# --- 1: train --restart deletes only inside its run folder ------------------------------------


@pytest.mark.parametrize("kind", ["absolute", "parent", "linked_folder"])
def test_train_restart_deletes_nothing_outside_the_run(
    capsys: pytest.CaptureFixture[str], dataset: Path, tmp_path: Path, kind: str
) -> None:
    pytest.importorskip("torch")
    victim = tmp_path / "outside" / "victim.npz"
    victim.parent.mkdir()
    victim.write_text("keep")
    run = tmp_path / "deep" / "run"
    dagger = run / "dagger"
    run.mkdir(parents=True)
    if kind == "linked_folder":  # RUN/dagger is a link to a folder outside the run
        dagger.symlink_to(victim.parent)
        (victim.parent / "manifest.json").write_text("{}")
        name = victim.name
    else:
        dagger.mkdir()
        name = str(victim) if kind == "absolute" else "../../../outside/victim.npz"
    manifest = {"splits": {"train": {"shards": [{"file": name}]}}}
    (dagger / "manifest.json").write_text(json.dumps(manifest))
    assert run_cli(capsys, *train_args(dataset, run, "--restart"))[0] == 0
    assert victim.read_text() == "keep"
    if kind == "linked_folder":
        assert (victim.parent / "manifest.json").is_file()


def test_remove_inside_keeps_what_lies_outside(tmp_path: Path) -> None:
    from imipath.files import remove_inside

    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "mine").write_text("x")
    (tmp_path / "theirs").write_text("keep")
    remove_inside(tmp_path / "run", ["mine", "../theirs", str(tmp_path / "theirs"), ".", ""])
    assert not (tmp_path / "run" / "mine").exists()
    assert (tmp_path / "theirs").read_text() == "keep" and (tmp_path / "run").is_dir()


# --- 2: a bench resume refuses a model file that changed -------------------------------------


def test_bench_resume_refuses_a_replaced_model(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    model = tmp_path / "m.onnx"
    shutil.copyfile(PRETRAINED / "default.onnx", model)
    argv = [
        "bench",
        "--suite",
        "small",
        "--limit",
        "1",
        "--no-progress",
        "--out",
        str(tmp_path / "b"),
    ]
    argv += ["--planners", f"imipath_astar_local@model={model}"]
    assert run_cli(capsys, *argv)[0] == 0
    assert run_cli(capsys, *argv)[0] == 0  # the same model resumes
    before = (tmp_path / "b" / "instances.csv").read_bytes()
    shutil.copyfile(PRETRAINED / "paper_astar.onnx", model)
    code, _, err = run_cli(capsys, *argv)
    assert code == 2
    line = one_error_line(err)
    assert f"{model} changed" in line and "--restart" in line and "another --out" in line
    assert (tmp_path / "b" / "instances.csv").read_bytes() == before
    assert run_cli(capsys, *argv, "--restart")[0] == 0


# --- 3 and 11: train refuses folders that are not training runs -------------------------------


def test_train_restart_refuses_a_bench_folder(
    capsys: pytest.CaptureFixture[str], dataset: Path, tmp_path: Path
) -> None:
    bench = tmp_path / "bench"
    bench.mkdir()
    config = json.dumps({"suite": {"name": "small"}, "planners": [["astar_global", {}]]})
    (bench / "config.json").write_text(config)
    (bench / "instances.csv").write_text("suite,instance\n")
    code, _, err = run_cli(capsys, *train_args(dataset, bench, "--restart"))
    assert code == 2
    assert "not a training run's config" in one_error_line(err)
    assert (bench / "config.json").read_text() == config
    assert sorted(p.name for p in bench.iterdir()) == [".lock", "config.json", "instances.csv"]


@pytest.mark.parametrize("content", [b"[1]", b"{bad", b"\xff"])
def test_training_folder_of_a_broken_config_is_one_line(
    capsys: pytest.CaptureFixture[str], dataset: Path, tmp_path: Path, content: bytes
) -> None:
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.json").write_bytes(content)
    code, _, err = run_cli(capsys, *train_args(dataset, run))
    assert code == 2
    assert "config.json" in one_error_line(err)
    assert (run / "config.json").read_bytes() == content


@pytest.mark.parametrize("overrides", ['{"fov": 13}', '{"num_actions": 9}'])
def test_model_overrides_that_do_not_fit_the_dataset_are_one_line(
    capsys: pytest.CaptureFixture[str], dataset: Path, tmp_path: Path, overrides: str
) -> None:
    pytest.importorskip("torch")
    argv = train_args(dataset, tmp_path / "run", "--model-overrides", overrides)
    code, _, err = run_cli(capsys, *argv)
    assert code == 2
    assert "model overrides" in one_error_line(err)
    assert not (tmp_path / "run" / "state.safetensors").exists()


# --- 4: every command that writes a folder holds its lock ------------------------------------


def test_generate_refuses_a_folder_in_use(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "ds"
    with held_by_another_run(out):
        code, _, err = run_cli(
            capsys, "generate", "--out", str(out), "--samples", "20", "--no-progress"
        )
    assert code == 2
    assert "in use by another run" in one_error_line(err)
    assert sorted(p.name for p in out.iterdir()) == [".lock"]


def test_train_refuses_a_folder_in_use(
    capsys: pytest.CaptureFixture[str], dataset: Path, tmp_path: Path
) -> None:
    out = tmp_path / "run"
    with held_by_another_run(out):
        code, _, err = run_cli(capsys, *train_args(dataset, out))
    assert code == 2
    assert "in use by another run" in one_error_line(err)
    assert sorted(p.name for p in out.iterdir()) == [".lock"]


def test_ablate_report_refuses_a_folder_in_use(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from imipath.evaluation.ablation import quick_protocol

    out = tmp_path / "abl"
    out.mkdir()
    (out / "protocol.json").write_text(json.dumps(quick_protocol().to_dict()))
    with held_by_another_run(out):
        code, _, err = run_cli(capsys, "ablate", "--study", "expert", "--out", str(out), "--report")
    assert code == 2
    assert "in use by another run" in one_error_line(err)
    assert not (out / "ablations.md").exists()


def test_reproduce_refuses_a_folder_in_use(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    pytest.importorskip("matplotlib")
    out = tmp_path / "rep"
    argv = ["reproduce", "--out", str(out), "--quick", "--tables", "classical", "--suites", "small"]
    with held_by_another_run(out):
        code, _, err = run_cli(capsys, *argv, "--no-progress")
    assert code == 2
    assert "in use by another run" in one_error_line(err)
    assert sorted(p.name for p in out.iterdir()) == [".lock"]


def test_the_lock_is_reentrant_within_a_run(tmp_path: Path) -> None:
    from imipath.files import folder_lock

    # entered twice by this process, and held against other open files meanwhile
    with folder_lock(tmp_path / "f"), folder_lock(tmp_path / "f"), pytest.raises(BlockingIOError):
        fd = os.open(tmp_path / "f" / ".lock", os.O_RDWR)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        finally:
            os.close(fd)
    with held_by_another_run(tmp_path / "f"):  # released at the end of the outer block
        pass


# --- 5: SIGTERM is handled like Ctrl-C --------------------------------------------------------

TERMINATE_IN_PLAN = """
import os, signal, sys
import imipath.grid.formats as formats
from imipath.cli.main import main

def load_map(*args, **kwargs):
    os.kill(os.getpid(), signal.SIGTERM)
    raise AssertionError("SIGTERM was not raised here")

formats.load_map = load_map
sys.exit(main(["plan", "--map", "m.txt", "--start", "0,0", "--goal", "1,1"]))
"""


def test_sigterm_exits_143_with_one_line(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-c", TERMINATE_IN_PLAN],
        cwd=tmp_path,
        env=subprocess_env(),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 143
    assert one_error_line(done.stderr) == "imipath: terminated"


TERMINATE_IN_ANIMATION = """
import os, signal, sys
import imipath.cli.plan as plan
from imipath.cli.main import main

def frame_progress(args):
    def update(done, total):
        os.kill(os.getpid(), signal.SIGTERM)
    return update

plan.frame_progress = frame_progress
sys.exit(main(["plan", "--map", sys.argv[1], "--start", "0,0", "--goal", "8,8",
               "--planner", "astar_local", "--animate", "run.gif"]))
"""


@pytest.mark.slow
def test_sigterm_during_an_animation_removes_its_temporary_folder(
    tmp_path: Path, open_map: Path
) -> None:
    pytest.importorskip("matplotlib")
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    done = subprocess.run(
        [sys.executable, "-c", TERMINATE_IN_ANIMATION, str(open_map)],
        cwd=tmp_path,
        env=subprocess_env(TMPDIR=str(tmp), MPLBACKEND="Agg"),
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert done.returncode == 143, done.stderr
    assert done.stderr.strip().splitlines()[-1] == "imipath: terminated"
    assert [p.name for p in tmp.iterdir() if p.name.startswith("imipath-animation-")] == []
    assert not (tmp_path / "run.gif").exists()


def _children(pid: int) -> set[int]:
    kids = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError, IndexError, ValueError):
            if int(stat.read_text().rsplit(")", 1)[1].split()[1]) == pid:
                kids.add(int(stat.parent.name))
    return kids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.slow
def test_sigterm_stops_the_bench_workers_and_keeps_the_rows(tmp_path: Path) -> None:
    out = tmp_path / "b"
    argv = "bench --suite small --planners astar_local,astar_global --workers 2 --no-progress"
    proc = subprocess.Popen(
        [sys.executable, "-m", "imipath.cli.main", *argv.split(), "--out", str(out)],
        env=subprocess_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 120
        workers: set[int] = set()
        while len(workers) < 2 and time.monotonic() < deadline and proc.poll() is None:
            workers = {k for k in _children(proc.pid) if "spawn" in _cmdline(k)}
            time.sleep(0.2)
        assert len(workers) == 2, "the workers did not start"
        time.sleep(1.0)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143
    assert err.strip().splitlines()[-1] == "imipath: terminated", err
    assert (out / "instances.csv").read_text().startswith("suite,")
    time.sleep(1.0)
    assert not [k for k in workers if _alive(k)]


def _cmdline(pid: int) -> str:
    with contextlib.suppress(OSError):
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    return ""


# --- 6: the cells of a scene are bounded ------------------------------------------------------


def test_scene_of_too_many_cells_is_refused_before_its_walks_are_drawn() -> None:
    from imipath.grid.scene import MAX_SCENE_CELLS, SceneError, scene_from_dict

    walks = [{"mode": "random_walk", "start": [4, 4], "steps": 60_000, "seed": i} for i in range(2)]
    data = {
        "format": "imipath-scene",
        "version": 1,
        "map": ["." * 9] * 9,
        "start": [0, 0],
        "goal": [0, 5],
        "obstacles": walks,
    }
    t0 = time.perf_counter()
    with pytest.raises(SceneError, match=f"at most {MAX_SCENE_CELLS:,} trajectory cells"):
        scene_from_dict(data)
    assert time.perf_counter() - t0 < 1.0


# --- 7: generate refuses a request it cannot hold, before writing -----------------------------


@pytest.mark.parametrize(
    ("samples", "shard_size"), [(10**12, 20000), (10**9 + 1, 10**6), (10**6, 1)]
)
def test_generate_bounds_the_request(samples: int, shard_size: int) -> None:
    from imipath.data.generate import GenerateConfig

    with pytest.raises(ConfigError, match="at most|shards"):
        GenerateConfig(samples=samples, shard_size=shard_size)


def test_generate_of_too_many_samples_writes_nothing(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "ds"
    code, _, err = run_cli(capsys, "generate", "--out", str(out), "--samples", str(10**12))
    assert code == 2
    assert "samples must be at most 1,000,000,000" in one_error_line(err)
    assert not out.exists()


# --- 8: GridNav flags are booleans ------------------------------------------------------------


@pytest.mark.parametrize("flag", ["corner_cutting", "allow_stop"])
@pytest.mark.parametrize("value", ["false", 0, 1, None])
def test_grid_nav_flags_must_be_booleans(flag: str, value: object) -> None:
    from imipath.envs.grid_nav import GridNavEnv

    with pytest.raises(ConfigError, match=f"{flag} must be true or false"):
        GridNavEnv(**{flag: value})
    assert getattr(GridNavEnv(**{flag: np.bool_(True)}), flag) is True


# --- 9 and 11: broken networks and metadata ---------------------------------------------------


def fake_onnx(path: Path, bias: list[float], source: str | None = None) -> Path:
    """An imipath-labelled ONNX prior whose logits are ``bias`` for every observation."""
    onnx = pytest.importorskip("onnx")
    import onnxruntime
    from onnx import TensorProto, helper, numpy_helper

    meta = dict(
        onnxruntime.InferenceSession(str(PRETRAINED / "default.onnx"))
        .get_modelmeta()
        .custom_metadata_map
    )
    meta.pop("imipath_source_sha256")
    if source is None:
        meta.pop("imipath_source")
    else:
        meta["imipath_source"] = source
    weights = numpy_helper.from_array(np.zeros((4 * 11 * 11, 8), np.float32), "w")
    offset = numpy_helper.from_array(np.array(bias, np.float32), "b")
    graph = helper.make_graph(
        [
            helper.make_node("Flatten", ["obs"], ["flat"]),
            helper.make_node("Gemm", ["flat", "w", "b"], ["logits"]),
        ],
        "fake",
        [helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["batch", 4, 11, 11])],
        [helper.make_tensor_value_info("logits", TensorProto.FLOAT, ["batch", 8])],
        initializer=[weights, offset],
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    helper.set_model_props(model, meta)
    onnx.save(model, str(path))
    return path


@pytest.mark.filterwarnings("error")  # +inf used to give a numpy RuntimeWarning
@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_network_of_non_finite_logits_is_refused(
    capsys: pytest.CaptureFixture[str], open_map: Path, tmp_path: Path, bad: float
) -> None:
    model = fake_onnx(tmp_path / "bad.onnx", [bad] + [0.0] * 7)
    argv = ["plan", "--map", str(open_map), "--start", "0,0", "--goal", "8,8"]
    code, _, err = run_cli(capsys, *argv, "--planner", "imipath_astar_local", "--model", str(model))
    assert code == 2
    assert "non-finite logits" in one_error_line(err) and str(model) in err


def test_library_raises_a_checkpoint_error_for_non_finite_logits(tmp_path: Path) -> None:
    from imipath.model.stapnet.onnx import OnnxPrior

    prior = OnnxPrior.load(fake_onnx(tmp_path / "bad.onnx", [float("nan")] * 8))
    with pytest.raises(CheckpointError, match="non-finite"):
        prior.probs(np.zeros((2, 4, 11, 11), np.float32))


@pytest.mark.parametrize("source", ["../../etc/passwd", "/etc/hostname", ".", "..", "a/b"])
def test_onnx_source_metadata_that_is_not_a_file_name_is_one_line(
    capsys: pytest.CaptureFixture[str], open_map: Path, tmp_path: Path, source: str
) -> None:
    model = fake_onnx(tmp_path / "m.onnx", [0.0] * 8, source=source)
    argv = ["plan", "--map", str(open_map), "--start", "0,0", "--goal", "8,8"]
    code, _, err = run_cli(capsys, *argv, "--planner", "imipath_astar_local", "--model", str(model))
    assert code == 2
    assert "imipath_source" in one_error_line(err)


# --- 10: empty paths and empty list items -----------------------------------------------------

EMPTY = [
    ("bench", ["--suite", "small", "--planners", "astar_global", "--out", ""]),
    ("bench", ["--suite", "small", "--planners", "astar_global,,astar_local", "--out", "b"]),
    ("bench", ["--suite", "small", "--planners", "", "--out", "b"]),
    ("generate", ["--samples", "20", "--out", ""]),
    ("generate", ["--samples", "20", "--out", "d", "--families", "forest,"]),
    ("train", ["--data", "d", "--out", ""]),
    ("train", ["--data", "", "--out", "r"]),
    ("reproduce", ["--out", "r", "--suites", ""]),
    ("reproduce", ["--out", "r", "--publish", ""]),
    ("reproduce", ["--out", "", "--quick"]),
    ("ablate", ["--study", "expert", "--out", ""]),
    ("plan", ["--map", "m.txt", "--start", "0,0", "--goal", "1,1", "--plot", ""]),
    ("plan", ["--map", "m.txt", "--start", "0,0", "--goal", "1,1", "--animate", " "]),
    ("scen", ["--map", "m.txt", "--scen", "s.scen", "--out", ""]),
]


@pytest.mark.parametrize(("command", "argv"), EMPTY)
def test_empty_paths_and_list_items_are_refused(
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    tmp_path: Path,
    command: str,
    argv: list[str],
) -> None:
    monkeypatch.chdir(tmp_path)
    write_ascii(tmp_path / "m.txt", parse_ascii(OPEN_MAP))
    code, _, err = run_cli(capsys, command, *argv)
    assert code == 2
    assert "empty" in one_error_line(err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.txt"]


def test_library_refuses_an_empty_out_folder(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from imipath.data.generate import GenerateConfig, generate_dataset
    from imipath.evaluation.runner import run_bench

    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError, match="empty path"):
        generate_dataset("", GenerateConfig(samples=10))
    with pytest.raises(ConfigError, match="empty path"):
        run_bench("small", ["astar_global"], "")
    assert list(tmp_path.iterdir()) == []


# --- smaller cases -----------------------------------------------------------------------------


def test_ablate_report_of_an_empty_protocol_is_refused(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    (tmp_path / "protocol.json").write_text("{}")
    code, _, err = run_cli(
        capsys, "ablate", "--study", "expert", "--out", str(tmp_path), "--report"
    )
    assert code == 2
    assert "not an ablation protocol" in one_error_line(err)


@pytest.mark.parametrize(
    ("row", "value"), [({"steps": "0", "length": "0.0"}, 0), ({"steps": "1", "length": "1.0"}, 1)]
)
def test_bench_resume_refuses_a_solved_row_shorter_than_its_query(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, row: dict, value: float
) -> None:
    import csv

    out = tmp_path / "b"
    argv = ["bench", "--suite", "small", "--planners", "astar_global", "--limit", "1"]
    argv += ["--no-progress", "--out", str(out)]
    assert run_cli(capsys, *argv)[0] == 0
    path = out / "instances.csv"
    rows = list(csv.DictReader(path.open()))
    assert rows[0]["status"] == "solved" and float(rows[0]["length"]) > 1
    rows[0].update(row)
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    code, _, err = run_cli(capsys, *argv)
    assert code == 2
    line = one_error_line(err)
    assert "line 2: solved in" in line and f"length {value:g}" in line and "--restart" in line


def test_a_bar_in_a_model_path_keeps_the_summary_columns(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    model = tmp_path / "a|b.onnx"
    shutil.copyfile(PRETRAINED / "default.onnx", model)
    argv = ["bench", "--suite", "small", "--limit", "1", "--no-progress", "--planners"]
    spec = f"imipath_astar_local@model={model}"
    assert run_cli(capsys, *argv, f"astar_global,{spec}", "--out", str(tmp_path / "b"))[0] == 0
    rows = [ln for ln in (tmp_path / "b" / "summary.md").read_text().splitlines() if ln[:1] == "|"]
    columns = {len(ln.replace("\\|", "").split("|")) for ln in rows}
    assert len(rows) == 4 and len(columns) == 1, rows


@pytest.mark.parametrize("name", ["astar_local", "astar_global", "dynamic_oracle"])
@pytest.mark.parametrize("rng", ["x", 1.5, -1, True])
def test_rng_that_is_no_generator_or_seed_is_a_config_error(name: str, rng: object) -> None:
    from imipath.planners import make_planner

    planner = make_planner(name)
    grid = np.zeros((5, 5), dtype=bool)
    with pytest.raises(ConfigError, match="rng must be"):
        planner.plan(grid, (0, 0), (4, 4), rng=rng)  # type: ignore[arg-type]
    for good in (None, 3, np.random.SeedSequence(1), np.random.default_rng(2)):
        assert planner.plan(grid, (0, 0), (4, 4), rng=good).solved  # type: ignore[arg-type]


def test_a_full_disk_names_the_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import errno

    import imipath.files as files
    from imipath.cli.exit_codes import describe_os_error

    def full(fd: int) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(files.os, "fsync", full)
    target = tmp_path / "out.csv"
    with pytest.raises(OSError) as info, files.atomic_write(target) as fh:
        fh.write("x")
    assert describe_os_error(info.value) == f"{target}: No space left on device"
    assert list(tmp_path.iterdir()) == []


def test_a_read_only_folder_names_the_file_not_its_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import errno
    import tempfile

    import imipath.files as files
    from imipath.cli.exit_codes import describe_os_error

    def read_only(*, dir: str, prefix: str, suffix: str) -> tuple[int, str]:  # noqa: A002
        name = os.path.join(dir, prefix + "k2j4x9" + suffix)
        raise OSError(errno.EROFS, os.strerror(errno.EROFS), name)

    monkeypatch.setattr(tempfile, "mkstemp", read_only)
    target = tmp_path / "out.csv"
    with pytest.raises(OSError) as info, files.atomic_write(target) as fh:
        fh.write("x")
    assert describe_os_error(info.value) == f"{target}: Read-only file system"


def test_a_ray_runtime_that_does_not_start_is_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import imipath.parallel as parallel

    class NoRay:  # what Ray does under ``ulimit -v``: a bare Exception after its startup wait
        shut = False

        def is_initialized(self) -> bool:
            return False

        def init(self, **kwargs: object) -> None:
            raise Exception(  # noqa: TRY002
                "The current node timed out during startup. This could happen because ..."
            )

        def shutdown(self) -> None:
            NoRay.shut = True

    monkeypatch.setattr(parallel, "_import_ray", NoRay)
    argv = ["bench", "--suite", "small", "--planners", "astar_global", "--limit", "2"]
    argv += ["--executor", "ray", "--workers", "2", "--no-progress", "--out", str(tmp_path / "r")]
    code, _, err = run_cli(capsys, *argv)
    assert code == 2 and NoRay.shut
    assert one_error_line(err) == (
        "imipath: error: could not start a local Ray runtime (The current node timed out during "
        "startup); check the memory limit (ulimit -v) and free memory, or use --executor local"
    )


def test_npy_format_on_a_text_file_says_so(open_map: Path) -> None:
    from imipath.errors import MapFormatError
    from imipath.grid.formats import load_map

    with pytest.raises(MapFormatError, match="not a .npy file") as info:
        load_map(open_map, format="npy")
    assert "pickle" not in str(info.value)


@pytest.mark.parametrize("text", ["..\x00..\n....\n....", "....\n..\x00..\n...."])
def test_nul_byte_in_an_ascii_map_is_named_where_it_is(text: str) -> None:
    from imipath.errors import MapFormatError

    line = 1 + text.split("\x00")[0].count("\n")
    with pytest.raises(MapFormatError, match=rf"<string>:{line}: unknown character '\\x00'"):
        parse_ascii(text)


def test_navigator_of_a_global_planner_says_it_needs_an_online_one() -> None:
    from imipath.planners.engine.navigator import Navigator

    with pytest.raises(ConfigError, match="needs an online planner"):
        Navigator("astar_global", (11, 11), fov=11)


def test_grid_nav_render_of_too_many_pixels_is_a_config_error() -> None:
    from imipath.envs.grid_nav import GridNavEnv

    env = GridNavEnv(render_mode="rgb_array", cell_px=64)
    grid = np.zeros((1024, 1024), dtype=bool)
    env.reset(options={"grid": grid, "start": (0, 0), "goal": (1023, 1023)})
    with pytest.raises(ConfigError, match="use cell_px 4 or less"):
        env.render()
    env.cell_px = 4
    frame = env.render()
    assert frame is not None and frame.shape == (4096, 4096, 3)
