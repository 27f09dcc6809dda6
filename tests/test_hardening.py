"""Bad and hostile input: one clear line and the right exit code, nothing damaged.

Each test is named after the case it covers; the fuzz profile over every planner is in
``test_fuzz.py``.
"""

from __future__ import annotations

import json
import os
import stat
import struct
import subprocess
import sys
import threading
import zlib
from pathlib import Path

import numpy as np
import pytest

from imipath.cli.main import main
from imipath.errors import CheckpointError, ConfigError, MapFormatError
from imipath.files import atomic_write
from imipath.grid.formats import load_map, parse_ascii, write_ascii, write_movingai_map
from imipath.planners import make_planner

OPEN_MAP = """
.......
.......
.......
"""

SRC = Path(__file__).resolve().parents[1] / "src"


@pytest.fixture()
def open_map(tmp_path: Path) -> Path:
    return write_ascii(tmp_path / "open.txt", parse_ascii(OPEN_MAP))


def run_cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    try:
        code = main(list(argv))
    except SystemExit as exc:  # argparse errors exit from inside parse_args
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def bench_one(out: Path) -> list[str]:
    """``imipath bench`` arguments: A*_Global on the first instance of ``small``, into ``out``."""
    args = "bench --suite small --planners astar_global --limit 1 --no-progress --out"
    return [*args.split(), str(out)]


def one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def plan_args(open_map: Path, *extra: str) -> list[str]:
    return ["plan", "--map", str(open_map), "--start", "0,0", "--goal", "2,6", *extra]


# --- 1: writes follow links and go straight into devices and FIFOs -----------------------------


def test_write_follows_a_symlink(tmp_path: Path) -> None:
    target = tmp_path / "target.txt"
    target.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    with atomic_write(link) as fh:
        fh.write("new")
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text() == "new"


def test_write_into_a_character_device_leaves_it_a_device(tmp_path: Path) -> None:
    link = tmp_path / "null.png"
    link.symlink_to(os.devnull)
    with atomic_write(link, "wb") as fh:
        fh.write(b"png bytes")
    assert link.is_symlink()
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)
    assert not list(Path("/dev").glob(".null.*.tmp"))


def test_write_into_a_fifo_streams_to_its_reader(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()), daemon=True)
    reader.start()
    with atomic_write(fifo, "wb") as fh:
        fh.write(b"streamed")
    reader.join(timeout=10)
    assert got == [b"streamed"]
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_write_onto_a_folder_is_refused_and_leaves_it(tmp_path: Path) -> None:
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / "keep").write_text("x")
    with pytest.raises(IsADirectoryError), atomic_write(folder) as fh:
        fh.write("never")
    assert (folder / "keep").read_text() == "x"


def test_plot_onto_a_device_link_keeps_the_link(
    capsys: pytest.CaptureFixture[str], open_map: Path, tmp_path: Path
) -> None:
    link = tmp_path / "plot.png"
    link.symlink_to(os.devnull)
    code, out, _ = run_cli(capsys, *plan_args(open_map, "--plot", str(link)))
    assert code == 0 and "solved" in out
    assert link.is_symlink()


# --- 2: OSError and broken pipes ---------------------------------------------------------------


def test_solved_plan_whose_plot_fails_prints_its_result(
    capsys: pytest.CaptureFixture[str], open_map: Path, tmp_path: Path
) -> None:
    full = tmp_path / "full.png"
    full.symlink_to("/dev/full")  # every write fails with ENOSPC, like a full disk
    code, out, err = run_cli(capsys, *plan_args(open_map, "--plot", str(full)))
    assert code == 2
    assert out.startswith("astar_global: solved")
    assert (
        one_error_line(err) == f"imipath: error: the plot failed: {full}: No space left on device"
    )


def test_plot_onto_a_folder_is_one_line(
    capsys: pytest.CaptureFixture[str], open_map: Path, tmp_path: Path
) -> None:
    code, out, err = run_cli(capsys, *plan_args(open_map, "--json", "--plot", str(tmp_path)))
    assert code == 2
    assert json.loads(out)["status"] == "solved"
    assert str(tmp_path) in one_error_line(err)


@pytest.mark.parametrize("below", [False, True])
def test_out_onto_a_regular_file_is_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, below: bool
) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("keep")
    code, _, err = run_cli(capsys, *bench_one(blocker / "run" if below else blocker))
    assert code == 2
    assert "imipath: error:" in one_error_line(err)
    assert blocker.read_text() == "keep"


def test_too_long_a_file_name_is_one_line(
    capsys: pytest.CaptureFixture[str], open_map: Path, tmp_path: Path
) -> None:
    code, _, err = run_cli(capsys, *plan_args(open_map, "--plot", str(tmp_path / ("x" * 300))))
    assert code == 2
    assert "too long" in one_error_line(err)


def test_broken_pipe_exits_quietly() -> None:
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader is gone before anything is written, like `| head -0`
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    proc = subprocess.run(
        [sys.executable, "-m", "imipath", "plan", "--list-planners"],
        stdout=write_end,
        stderr=subprocess.PIPE,
        env=env,
        timeout=120,
    )
    os.close(write_end)
    assert proc.returncode == 141
    assert proc.stderr == b""


# --- 3: Ctrl-C inside compiled code ------------------------------------------------------------


def test_interrupt_wrapped_in_system_error_exits_130(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import imipath.cli.bench as bench

    def interrupted(args: object) -> int:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:
            raise SystemError("compiled function returned a result with an exception set") from exc

    monkeypatch.setattr(bench, "run", interrupted)
    code, _, err = run_cli(capsys, "bench", "--list")
    assert code == 130
    assert one_error_line(err) == "imipath: interrupted"


def test_other_system_errors_still_surface(monkeypatch: pytest.MonkeyPatch) -> None:
    import imipath.cli.bench as bench

    def broken(args: object) -> int:
        raise SystemError("a real bug")

    monkeypatch.setattr(bench, "run", broken)
    with pytest.raises(SystemError):
        main(["bench", "--list"])


# --- 4: negative seeds -------------------------------------------------------------------------


@pytest.mark.parametrize("command", ["plan", "scen", "demo", "generate"])
def test_negative_seed_is_one_line(capsys: pytest.CaptureFixture[str], command: str) -> None:
    argv = {"plan": ["plan"], "scen": ["scen", "x.scen"]}.get(command, [command])
    code, _, err = run_cli(capsys, *argv, "--seed", "-1")
    assert code == 2
    assert "--seed: must be at least 0, got -1" in one_error_line(err)


# --- 5: image bombs ----------------------------------------------------------------------------


def png_claiming(width: int, height: int) -> bytes:
    """A tiny PNG whose header claims ``width x height`` pixels."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = zlib.crc32(kind + data) & 0xFFFFFFFF
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)

    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(b"\0" * 10))
        + chunk(b"IEND", b"")
    )


@pytest.mark.parametrize("side", [30000, 10000, 5000])
def test_huge_png_header_is_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, side: int
) -> None:
    png = tmp_path / "bomb.png"
    png.write_bytes(png_claiming(side, side))
    code, _, err = run_cli(capsys, "plan", "--map", str(png), "--start", "0,0", "--goal", "1,1")
    assert code == 2
    assert "pixels" in one_error_line(err)
    with pytest.raises(MapFormatError):
        load_map(png)


# --- 6: --fov bound ----------------------------------------------------------------------------


def test_huge_fov_is_refused_before_allocating(
    capsys: pytest.CaptureFixture[str], open_map: Path
) -> None:
    code, _, err = run_cli(
        capsys, *plan_args(open_map, "--planner", "astar_local", "--fov", "200001")
    )
    assert code == 2
    assert "--fov: must be 3..2047" in one_error_line(err)


# --- 7: file modes -----------------------------------------------------------------------------


def test_new_file_respects_the_umask(tmp_path: Path) -> None:
    old = os.umask(0o027)
    try:
        with atomic_write(tmp_path / "new.txt") as fh:
            fh.write("x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "new.txt").stat().st_mode) == 0o640


def test_replaced_file_keeps_its_mode(tmp_path: Path) -> None:
    path = tmp_path / "kept.txt"
    path.write_text("old")
    path.chmod(0o654)
    with atomic_write(path) as fh:
        fh.write("new")
    assert stat.S_IMODE(path.stat().st_mode) == 0o654
    assert path.read_text() == "new"


# --- 8: non-finite training numbers ------------------------------------------------------------


@pytest.mark.parametrize("flag", ["--lr", "--weight-decay"])
@pytest.mark.parametrize("value", ["nan", "inf"])
def test_train_rejects_non_finite_numbers_and_writes_nothing(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, flag: str, value: str
) -> None:
    run = tmp_path / "run"
    code, _, err = run_cli(
        capsys, "train", "--data", str(tmp_path / "data"), "--out", str(run), flag, value
    )
    assert code == 2
    assert value in one_error_line(err)
    assert not run.exists()


# --- 9: archives and checkpoints with the wrong types ------------------------------------------


def test_npz_of_object_arrays_is_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    single = tmp_path / "single.npz"
    np.savez(single, map=np.array([None, 1], dtype=object))
    mpd = tmp_path / "mpd.npz"
    np.savez(mpd, **{f"arr_{i}": np.array([None], dtype=object) for i in range(12)})
    for path in (single, mpd):
        code, _, err = run_cli(
            capsys, "plan", "--map", str(path), "--start", "0,0", "--goal", "0,1"
        )
        assert code == 2
        assert "cannot read the array" in one_error_line(err)


def shipped_checkpoint() -> bytes:
    return (SRC / "imipath" / "model" / "pretrained" / "default.safetensors").read_bytes()


def with_header(data: bytes, edit: object) -> bytes:
    """``data`` with its safetensors header replaced by ``edit(header)``."""
    (size,) = struct.unpack("<Q", data[:8])
    header = json.loads(data[8 : 8 + size])
    assert callable(edit)
    new = json.dumps(edit(header)).encode()
    return struct.pack("<Q", len(new)) + new + data[8 + size :]


def _set_meta(header: dict, key: str, value: object) -> dict:
    meta = json.loads(header["__metadata__"]["imipath"])
    meta[key] = value
    header["__metadata__"]["imipath"] = json.dumps(meta)
    return header


def _first_tensor(header: dict) -> str:
    return next(k for k in header if k != "__metadata__")


HEADER_EDITS = {
    "metadata_list": lambda h: {**h, "__metadata__": [1, 2]},
    "metadata_value_not_str": lambda h: {**h, "__metadata__": {"imipath": 5}},
    "actions_int": lambda h: _set_meta(h, "actions", 5),
    "encoding_list": lambda h: _set_meta(h, "encoding", [1]),
    "channels_int": lambda h: _set_meta(h, "encoding", {"channels": 3}),
    "model_config_str": lambda h: _set_meta(h, "model_config", "big"),
    "offsets_empty": lambda h: {**h, _first_tensor(h): {**h[_first_tensor(h)], "data_offsets": []}},
    "offsets_reversed": lambda h: {
        **h,
        _first_tensor(h): {**h[_first_tensor(h)], "data_offsets": [8, 4]},
    },
}


@pytest.mark.parametrize("case", sorted(HEADER_EDITS))
def test_checkpoint_header_of_wrong_types_is_a_checkpoint_error(tmp_path: Path, case: str) -> None:
    from imipath.model.stapnet.checkpoint import load_model

    path = tmp_path / f"{case}.safetensors"
    path.write_bytes(with_header(shipped_checkpoint(), HEADER_EDITS[case]))
    with pytest.raises(CheckpointError):
        load_model(path)


# --- 10: bench --restart keeps other runs' configs ---------------------------------------------


def test_bench_restart_refuses_a_training_run_folder(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    run = tmp_path / "run"
    run.mkdir()
    training = json.dumps({"arch": "stapnet", "lr": 0.001})
    (run / "config.json").write_text(training)
    (run / "model.safetensors").write_bytes(b"weights")
    code, _, err = run_cli(capsys, *bench_one(run), "--restart")
    assert code == 2
    assert "not a benchmark run's config" in one_error_line(err)
    assert (run / "config.json").read_text() == training


def test_bench_restart_still_discards_a_bench_run(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert run_cli(capsys, *bench_one(tmp_path / "b"))[0] == 0
    (tmp_path / "b" / "instances.csv").write_text("stale\n")  # --restart discards it
    code, stdout, _ = run_cli(capsys, *bench_one(tmp_path / "b"), "--restart")
    assert code == 0 and "| astar_global |" in stdout
    assert (tmp_path / "b" / "instances.csv").read_text().startswith("suite,")


# --- 11: scen checks each row's map size -------------------------------------------------------


def test_scen_row_of_another_map_size_is_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    write_movingai_map(tmp_path / "m.map", np.zeros((4, 6), dtype=bool))
    (tmp_path / "m.scen").write_text("version 1\n0\tm.map\t5\t4\t0\t0\t3\t3\t4.24264069\n")
    code, _, err = run_cli(capsys, "scen", str(tmp_path / "m.scen"), "--no-progress")
    assert code == 2
    assert "expects a 4x5 map" in one_error_line(err)


# --- 12: argparse ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "argv",
    [["plan", "--bogus"], ["bench", "--workers", "x"], ["nosuch"], ["plan", "--start", "1"], []],
)
def test_argparse_errors_are_one_line(capsys: pytest.CaptureFixture[str], argv: list[str]) -> None:
    code, _, err = run_cli(capsys, *argv)
    assert code == 2
    assert "error:" in one_error_line(err)


@pytest.mark.parametrize(
    "argv",
    [
        ["demo", "--size", "100000"],
        ["generate", "--out", "x", "--samples", "10", "--workers", "0"],
        ["bench", "--limit", "0"],
        ["scen", "x.scen", "--limit", "-1"],
        ["reproduce", "--out", "x", "--workers", "0"],
    ],
)
def test_out_of_range_counts_are_refused_by_the_parser(
    capsys: pytest.CaptureFixture[str], argv: list[str]
) -> None:
    code, _, err = run_cli(capsys, *argv)
    assert code == 2
    assert "must be" in one_error_line(err)


def test_out_of_memory_is_one_line(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import imipath.cli.bench as bench

    def hungry(args: object) -> int:
        raise MemoryError

    monkeypatch.setattr(bench, "run", hungry)
    code, _, err = run_cli(capsys, "bench", "--list")
    assert code == 2
    assert "out of memory" in one_error_line(err)


def test_negative_cell_parses_as_a_value(
    capsys: pytest.CaptureFixture[str], open_map: Path
) -> None:
    code, _, err = run_cli(
        capsys, "plan", "--map", str(open_map), "--start", "-1,0", "--goal", "2,-3"
    )
    assert code == 2
    assert "start (-1, 0) is outside the 3x7 map" in one_error_line(err)


# --- 13: long output names ---------------------------------------------------------------------


@pytest.mark.parametrize("length", [242, 250, 255])
def test_longest_file_names_can_be_written(tmp_path: Path, length: int) -> None:
    path = tmp_path / ("n" * (length - 4) + ".csv")
    with atomic_write(path) as fh:
        fh.write("ok")
    assert path.read_text() == "ok"
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


# --- 14: compiled-code loading stays out of the timed query ------------------------------------


@pytest.mark.parametrize("command", ["plan", "scen"])
def test_first_timed_query_follows_a_warm_up(
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    tmp_path: Path,
    command: str,
) -> None:
    import importlib

    module = importlib.import_module(f"imipath.cli.{command}")
    shapes: list[tuple[int, ...]] = []
    real = module.make_planner

    def recording(name: str, **options: object) -> object:
        planner = real(name, **options)
        plan = planner.plan

        def spy(grid: np.ndarray, *args: object, **kwargs: object) -> object:
            shapes.append(grid.shape)
            return plan(grid, *args, **kwargs)

        object.__setattr__(planner, "plan", spy)
        return planner

    monkeypatch.setattr(module, "make_planner", recording)
    write_movingai_map(tmp_path / "m.map", np.zeros((4, 6), dtype=bool))
    (tmp_path / "m.scen").write_text("version 1\n0\tm.map\t6\t4\t0\t0\t3\t3\t4.24264069\n")
    if command == "plan":
        argv = ["plan", "--map", str(tmp_path / "m.map"), "--start", "0,0", "--goal", "3,3"]
    else:
        argv = ["scen", str(tmp_path / "m.scen"), "--no-progress"]
    assert run_cli(capsys, *argv)[0] == 0
    assert shapes == [(5, 5), (4, 6)]


# --- 15: rng= takes a seed ---------------------------------------------------------------------


@pytest.mark.parametrize("name", ["mmas_light", "pfaco", "imipath_pfaco_light", "ihmaco_light"])
def test_rng_takes_an_integer_seed(name: str) -> None:
    grid = np.zeros((9, 9), dtype=bool)
    grid[2:7, 4] = True
    seeded = make_planner(name).plan(grid, (4, 0), (4, 8), rng=7)  # type: ignore[arg-type]
    generated = make_planner(name).plan(grid, (4, 0), (4, 8), rng=np.random.default_rng(7))
    assert seeded.path == generated.path
    assert seeded.status == generated.status


# --- found by the fuzz harness -----------------------------------------------------------------


@pytest.mark.parametrize("name", ["pfaco_global", "pfaco_global_light", "astar_global", "as"])
def test_start_equal_to_goal_is_solved_in_place(name: str) -> None:
    result = make_planner(name).plan(np.zeros((6, 6), dtype=bool), (4, 5), (4, 5))
    assert result.solved and result.path == ((4, 5),) and result.length == 0.0


def test_bench_workers_start_with_ctrl_c_ignored() -> None:
    import signal

    from imipath.parallel import workers_ignore_ctrl_c

    before = signal.getsignal(signal.SIGINT)
    with workers_ignore_ctrl_c():
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN  # inherited by spawned workers
    assert signal.getsignal(signal.SIGINT) is before


# --- dataset manifests with the wrong types ----------------------------------------------------


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("data") / "ds"
    assert main(["generate", "--out", str(out), "--samples", "40", "--no-progress"]) == 0
    return out


def _shard0(m: dict) -> dict:
    shard: dict = m["splits"]["train"]["shards"][0]
    return shard


MANIFEST_EDITS = {
    "splits_list": lambda m: m.update(splits=[]),
    "split_str": lambda m: m["splits"].update(train="x"),
    "shards_int": lambda m: m["splits"]["train"].update(shards=5),
    "encoding_list": lambda m: m.update(encoding=[]),
    "fov_str": lambda m: m["encoding"].update(fov="x"),
    "file_int": lambda m: _shard0(m).update(file=5),
    "file_outside": lambda m: _shard0(m).update(file="../../etc/passwd"),
    "samples_str": lambda m: _shard0(m).update(samples="57"),
}


@pytest.mark.parametrize("case", sorted(MANIFEST_EDITS))
def test_manifest_of_wrong_types_is_a_dataset_error(
    dataset: Path, tmp_path: Path, case: str
) -> None:
    import shutil

    from imipath.data.dataset import open_dataset
    from imipath.errors import DatasetError

    copy = tmp_path / "ds"
    shutil.copytree(dataset, copy)
    manifest = json.loads((copy / "manifest.json").read_text())
    MANIFEST_EDITS[case](manifest)
    (copy / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(DatasetError):
        open_dataset(copy)
    assert open_dataset(dataset).split == "train"


# --- numbers in options: huge integers, view widths, weights ------------------------------------

HUGE = "9" * 400


@pytest.mark.parametrize(
    "extra",
    [
        ["--planner", f"astar_local@max_steps={HUGE}"],
        ["--planner", "astar_local", "--max-steps", HUGE],
        ["--planner", f"imipath_astar_local@lookahead={HUGE}"],
        ["--planner", f"imipath_astar_local@mu={HUGE}"],
        ["--planner", f"astar_local@max_steps=-{HUGE}"],
    ],
)
def test_huge_integer_option_is_one_line(
    capsys: pytest.CaptureFixture[str], open_map: Path, extra: list[str]
) -> None:
    code, _, err = run_cli(capsys, *plan_args(open_map, *extra))
    assert code == 2
    assert len(one_error_line(err)) < 200


def test_huge_integer_option_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="max_steps"):
        make_planner("astar_local", max_steps=10**400)


def test_spec_fov_has_the_cli_bound(capsys: pytest.CaptureFixture[str], open_map: Path) -> None:
    code, _, err = run_cli(capsys, *plan_args(open_map, "--planner", "dstar_lite@fov=99999"))
    assert code == 2
    assert "3..2047" in one_error_line(err)


def _numeric_options() -> list[tuple[str, str, object]]:
    """(planner, option, extreme value) for every int and float option of every planner."""
    from imipath.planners import available_planners, planner_options

    cases = []
    for name in available_planners():
        for key, value in (planner_options(name) or {}).items():
            if isinstance(value, bool):
                continue
            if key == "max_steps" or isinstance(value, int):
                cases += [(name, key, 10**400), (name, key, 2**63 - 1)]
            elif isinstance(value, float):
                cases += [(name, key, 1e308), (name, key, 10**400)]
    return cases


def test_every_extreme_number_is_refused_or_planned_cleanly() -> None:
    """Each option at an extreme: a ConfigError, or a legal result without a numpy warning."""
    import warnings

    from imipath.grid.paths import check_path
    from imipath.planners.engine.result import PlanResult

    grid = np.zeros((5, 5), dtype=bool)
    planned = 0
    for name, key, value in _numeric_options():
        try:
            planner = make_planner(name, **{key: value})
        except ConfigError:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            result = planner.plan(grid, (0, 0), (4, 4), rng=np.random.default_rng(0))
        assert isinstance(result, PlanResult), (name, key)
        check_path(grid, result.path, (0, 0), (4, 4) if result.solved else None)
        planned += 1
    assert planned > 0  # max_steps = 2**63 - 1 is a legal, finite budget


# --- scene files: nesting, sizes and counts, JSON types ----------------------------------------

SCENES = Path(__file__).resolve().parents[1] / "examples" / "scenes"


def scene_with(tmp_path: Path, **fields: object) -> Path:
    """The crossing scene with ``fields`` replaced, written to ``tmp_path/scene.json``."""
    data = json.loads((SCENES / "crossing.json").read_text())
    data.update(fields)
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(data))
    return path


def test_deeply_nested_scene_is_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from imipath.grid.scene import SceneError, read_scene

    path = scene_with(tmp_path)
    text = path.read_text().replace('"map": [', '"map": ' + "[" * 100_000, 1)
    path.write_text(text)
    with pytest.raises(SceneError, match="not valid JSON"):
        read_scene(path)
    code, _, err = run_cli(capsys, "plan", "--scene", str(path), "--planner", "dynamic_oracle")
    assert code == 2
    assert "not valid JSON" in one_error_line(err)


@pytest.mark.parametrize(
    ("obstacles", "match"),
    [
        ([{"mode": "random_walk", "start": [5, 2], "steps": 10**9, "seed": 0}], "steps in 0.."),
        ([{"mode": "once", "cells": [[5, 2]] * 100_001}], "at most 100000 cells"),
        ([{"mode": "once", "cells": [[5, 2]]}] * 1001, "at most 1000 obstacles"),
    ],
)
def test_scene_sizes_and_counts_are_bounded(tmp_path: Path, obstacles: list, match: str) -> None:
    from imipath.grid.scene import SceneError, read_scene

    with pytest.raises(SceneError, match=match):
        read_scene(scene_with(tmp_path, obstacles=obstacles))


def test_too_large_a_scene_file_is_refused_unread(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import imipath.grid.scene as scene

    monkeypatch.setattr(scene, "MAX_SCENE_BYTES", 100)
    with pytest.raises(scene.SceneError, match="at most 100 bytes"):
        scene.read_scene(scene_with(tmp_path))


@pytest.mark.parametrize(
    "fields",
    [{"version": True}, {"start": [True, 5]}, {"goal": [5, 1e400]}],
    ids=["version-true", "cell-true", "cell-infinite"],
)
def test_scene_json_types_are_strict(tmp_path: Path, fields: dict) -> None:
    from imipath.grid.scene import SceneError, read_scene

    with pytest.raises(SceneError):
        read_scene(scene_with(tmp_path, **fields))


# --- animations and figures: the destination and the format ------------------------------------


def animate_args(open_map: Path, out: Path) -> list[str]:
    return plan_args(open_map, "--planner", "astar_local", "--animate", str(out), "--json")


def test_animation_follows_a_symlink(
    capsys: pytest.CaptureFixture[str], open_map: Path, tmp_path: Path
) -> None:
    target = tmp_path / "real.gif"
    target.write_bytes(b"old")
    link = tmp_path / "run.gif"
    link.symlink_to(target)
    code, _, _ = run_cli(capsys, *animate_args(open_map, link))
    assert code == 0
    assert link.is_symlink() and target.read_bytes()[:6] == b"GIF89a"


def test_animation_streams_into_a_fifo(
    capsys: pytest.CaptureFixture[str], open_map: Path, tmp_path: Path
) -> None:
    fifo = tmp_path / "run.gif"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()), daemon=True)
    reader.start()
    code, _, _ = run_cli(capsys, *animate_args(open_map, fifo))
    reader.join(timeout=30)
    assert code == 0 and stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert got and got[0][:6] == b"GIF89a"


def test_new_animation_respects_the_umask(
    capsys: pytest.CaptureFixture[str], open_map: Path, tmp_path: Path
) -> None:
    old = os.umask(0o022)
    try:
        code, _, _ = run_cli(capsys, *animate_args(open_map, tmp_path / "run.gif"))
    finally:
        os.umask(old)
    assert code == 0
    assert stat.S_IMODE((tmp_path / "run.gif").stat().st_mode) == 0o644
    assert sorted(p.name for p in tmp_path.iterdir()) == ["open.txt", "run.gif"]


def test_animation_shows_its_frames(
    capsys: pytest.CaptureFixture[str], open_map: Path, tmp_path: Path
) -> None:
    code, _, err = run_cli(capsys, *animate_args(open_map, tmp_path / "run.gif"))
    assert code == 0 and "frames" in err
    code, _, err = run_cli(capsys, *animate_args(open_map, tmp_path / "quiet.gif"), "--no-progress")
    assert code == 0 and "frames" not in err


@pytest.mark.parametrize(("name", "magic"), [("fig.jpg", b"\xff\xd8"), ("fig.png", b"\x89PNG")])
def test_plot_is_written_in_the_format_its_name_says(
    capsys: pytest.CaptureFixture[str], open_map: Path, tmp_path: Path, name: str, magic: bytes
) -> None:
    code, _, _ = run_cli(capsys, *plan_args(open_map, "--plot", str(tmp_path / name)))
    assert code == 0
    assert (tmp_path / name).read_bytes().startswith(magic)


def test_plot_of_an_unknown_format_is_refused_before_planning(
    capsys: pytest.CaptureFixture[str], open_map: Path, tmp_path: Path
) -> None:
    code, out, err = run_cli(capsys, *plan_args(open_map, "--plot", str(tmp_path / "fig.bmp")))
    assert code == 2 and out == ""
    assert "figures are .png, .pdf, .svg, .jpg, .jpeg files" in one_error_line(err)
    assert not (tmp_path / "fig.bmp").exists()


# --- bench resume: rows it cannot trust, two runs at once, weak messages ------------------------


@pytest.fixture()
def bench_run(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> Path:
    """A finished one-row bench run folder."""
    assert run_cli(capsys, *bench_one(tmp_path / "run"))[0] == 0
    return tmp_path / "run"


def _rows(text: str) -> tuple[str, str]:
    header, row = text.strip().splitlines()
    return header, row


def _set(row: str, column: str, value: str) -> str:
    from imipath.evaluation.metrics import INSTANCE_COLUMNS

    cells = row.split(",")
    cells[INSTANCE_COLUMNS.index(column)] = value
    return ",".join(cells)


INSTANCES_EDITS = {
    "non-utf8": (lambda h, r: f"{h}\n{r}\n".encode() + b"small,\xff\xfe,x\n", "not UTF-8"),
    "duplicate": (lambda h, r: f"{h}\n{r}\n{r}\n".encode(), "repeats the row of line 2"),
    "length-nan": (lambda h, r: f"{h}\n{_set(r, 'length', 'nan')}\n".encode(), "length nan"),
    "length-negative": (lambda h, r: f"{h}\n{_set(r, 'length', '-5')}\n".encode(), "length -5"),
    "instance-negative": (
        lambda h, r: f"{h}\n{_set(r, 'instance', '-1')}\n".encode(),
        "instance -1 is not a count",
    ),
    "other-suite": (
        lambda h, r: f"{h}\n{r}\n{_set(r, 'suite', 'large')}\n".encode(),
        "of suite 'large'",
    ),
    "other-planner": (
        lambda h, r: f"{h}\n{r}\n{_set(r, 'planner', 'dstar_lite')}\n".encode(),
        "of planner 'dstar_lite'",
    ),
    "empty": (lambda h, r: b"", "is empty"),
    "torn": (lambda h, r: f"{h}\n{r[:20]}\n".encode(), "line 2 is torn: 3 of 11 columns"),
    "nul": (lambda h, r: f"{h}\n{r}\n\0\n".encode(), "line 3 is torn"),
    "no-path-connected": (
        lambda h, r: f"{h}\n{_set(r, 'status', 'no_path')}\n".encode(),
        "no_path, but a path joins its start and goal",
    ),
    "length-unwalkable": (
        lambda h, r: f"{h}\n{_set(r, 'steps', '1')}\n".encode(),
        "cannot be walked in 1 steps",
    ),
}


@pytest.mark.parametrize("case", sorted(INSTANCES_EDITS))
def test_bench_resume_refuses_rows_it_cannot_trust(
    capsys: pytest.CaptureFixture[str], bench_run: Path, case: str
) -> None:
    edit, message = INSTANCES_EDITS[case]
    csv_path = bench_run / "instances.csv"
    csv_path.write_bytes(edit(*_rows(csv_path.read_text())))
    before = {p.name: p.read_bytes() for p in bench_run.iterdir()}
    code, _, err = run_cli(capsys, *bench_one(bench_run))
    assert code == 2
    line = one_error_line(err)
    assert message in line and f"delete {bench_run} or pass a new --out" in line
    assert len(line) < 300
    assert {p.name: p.read_bytes() for p in bench_run.iterdir()} == before


def test_bench_resume_reads_a_byte_order_mark(
    capsys: pytest.CaptureFixture[str], bench_run: Path
) -> None:
    csv_path = bench_run / "instances.csv"
    row = _rows(csv_path.read_text())[1]
    csv_path.write_bytes(b"\xef\xbb\xbf" + csv_path.read_bytes())
    code, _, _ = run_cli(capsys, *bench_one(bench_run))
    assert code == 0
    assert _rows(csv_path.read_text())[1] == row  # resumed: the row kept, not rerun


def test_two_runs_into_one_folder_are_refused(
    capsys: pytest.CaptureFixture[str], bench_run: Path
) -> None:
    import fcntl

    before = (bench_run / "instances.csv").read_bytes()
    fd = os.open(bench_run / ".lock", os.O_RDWR)  # another run's lock: an open file of its own
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        code, _, err = run_cli(capsys, *bench_one(bench_run), "--restart")
    finally:
        os.close(fd)
    assert code == 2
    assert "in use by another run" in one_error_line(err)
    assert (bench_run / "instances.csv").read_bytes() == before
    assert run_cli(capsys, *bench_one(bench_run))[0] == 0  # the lock goes with its holder


def test_out_onto_a_regular_file_says_so(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("keep")
    code, _, err = run_cli(capsys, *bench_one(blocker))
    assert code == 2
    assert f"{blocker} is a file, not a folder" in one_error_line(err)


# --- a scene suite's rows: the runner's rows, resumable ------------------------------------------


def test_scene_suite_rows_are_the_runners_and_resume(tmp_path: Path) -> None:
    from imipath.evaluation.runner import read_instances, run_bench

    out = tmp_path / "dyn"
    planners = ["imipath_astar_local@model=uniform", "dynamic_oracle"]
    summary = run_bench("crossing", planners, out, reference="dynamic_oracle")
    rows = read_instances(out / "instances.csv")
    assert [r.planner for r in rows] == [
        "dynamic_imipath_astar_local@model=uniform",
        "dynamic_oracle",
    ]
    assert rows[0].solved and rows[0].waits >= 1 and rows[1].waits == 1
    assert summary.scenes and "| Collisions | Waits |" in (out / "summary.md").read_text()
    assert np.isnan(summary.rows[0].apl_sd)  # one solved scene: no SD
    before = (out / "instances.csv").read_bytes()
    run_bench("crossing", planners, out, reference="dynamic_oracle")  # resumes: nothing reruns
    assert (out / "instances.csv").read_bytes() == before
    with pytest.raises(ConfigError, match="unknown planner 'dynamic_wastar_cf'"):
        run_bench("crossing", ["dynamic_oracle", "wastar_cf"], tmp_path / "bad")  # no counterpart


# --- ablation run folders: a damaged training state ---------------------------------------------


@pytest.mark.parametrize("cut", [0.5, 0.99])
def test_truncated_training_state_is_a_checkpoint_error(tmp_path: Path, cut: float) -> None:
    torch = pytest.importorskip("torch")
    from imipath.evaluation.ablation import state_info
    from imipath.training.state import STATE_FILE, save_state

    model = torch.nn.Linear(4, 2)
    optimizer = torch.optim.Adam(model.parameters())
    info = {"stage": 0, "epoch": 1}
    save_state(tmp_path / STATE_FILE, model=model, best={}, optimizer=optimizer, info=info)
    assert state_info(tmp_path)["epoch"] == 1
    data = (tmp_path / STATE_FILE).read_bytes()
    (tmp_path / STATE_FILE).write_bytes(data[: int(len(data) * cut)])
    with pytest.raises(CheckpointError, match=f"delete {tmp_path} to train that run again"):
        state_info(tmp_path)


def test_training_state_without_its_epoch_is_a_checkpoint_error(tmp_path: Path) -> None:
    from imipath.evaluation.ablation import state_info
    from imipath.training.state import STATE_FILE

    (tmp_path / STATE_FILE).write_bytes(shipped_checkpoint())  # a model, not a training state
    with pytest.raises(CheckpointError, match="corrupt training state"):
        state_info(tmp_path)


# --- a missing extra: one line naming what to install ------------------------------------------

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def test_benchmark_without_its_extra_names_it(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import importlib.util

    monkeypatch.syspath_prepend(str(BENCHMARKS))
    from requires import require

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "torch" else real(name, *a)
    )
    with pytest.raises(SystemExit) as stop:
        require("viz", "train")
    assert stop.value.code == 2
    line = one_error_line(capsys.readouterr().err)
    assert "torch is not installed" in line and 'pip install "imipath[train]"' in line


@pytest.mark.parametrize("script", sorted(p.name for p in BENCHMARKS.glob("*.py")))
def test_benchmark_scripts_check_their_extras_first(script: str) -> None:
    """A script that imports an optional package checks its extra before the import (an import
    under ``try:`` is optional there)."""
    from imipath.extras import EXTRAS

    optional = {pkg: extra for extra, pkgs in EXTRAS.items() for pkg in pkgs}
    lines = (BENCHMARKS / script).read_text().splitlines()
    for i, line in enumerate(lines):
        words = line.split()
        optional_here = i > 0 and lines[i - 1].strip() == "try:"
        if len(words) >= 2 and words[0] in ("import", "from") and words[1] in optional:
            if optional_here:
                continue
            before = "\n".join(lines[:i])
            assert f'require("{optional[words[1]]}"' in before, (script, line)


def test_missing_torch_hint_names_the_cpu_wheel() -> None:
    from imipath.extras import TORCH_CPU, missing_extra

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    assert TORCH_CPU in readme
    assert f"{TORCH_CPU}, then " in str(missing_extra("train", "torch"))


# --- bench: what its listing and its table say --------------------------------------------------


def test_bench_list_says_whether_the_data_folder_is_there(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, out, _ = run_cli(capsys, "bench", "--list", "--data-dir", str(tmp_path))
    assert code == 0
    assert "paper_large" in out and "data found" in out and "needs ../shared/data" not in out
    code, out, _ = run_cli(capsys, "bench", "--list", "--data-dir", str(tmp_path / "none"))
    assert "data missing" in out and "not found: pass --data-dir DIR" in out


def test_bench_without_a_reference_says_why_apl_p_is_empty(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, out, _ = run_cli(capsys, *bench_one(tmp_path / "a"))
    assert code == 0 and "APL_p is empty" in out and "--reference" in out
    code, out, _ = run_cli(capsys, *bench_one(tmp_path / "b"), "--reference", "astar_global")
    assert code == 0 and "APL_p is empty" not in out
