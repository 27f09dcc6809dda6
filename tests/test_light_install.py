"""The light install: planning and the shipped prior without torch or matplotlib.

Each check runs in a fresh interpreter where the optional packages cannot be imported
(``sys.modules[name] = None`` makes ``import name`` fail as if it were not installed).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
OPTIONAL = ("torch", "safetensors", "onnx", "matplotlib")
HEAVY = ("torch", "matplotlib", "onnx", "onnxruntime", "safetensors")
PLAN = [
    "plan",
    "--map",
    str(ROOT / "examples/maps/bugtrap_forest_32.txt"),
    "--start",
    "6,23",
    "--goal",
    "28,5",
]


def _python(code: str, *, block: bool = True) -> subprocess.CompletedProcess[str]:
    prelude = "import sys\n"
    if block:
        prelude += f"for _n in {OPTIONAL!r}:\n    sys.modules[_n] = None\n"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    return subprocess.run(
        [sys.executable, "-c", prelude + code],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=False,
    )


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return _python(f"from imipath.cli.main import main\nsys.exit(main({list(args)!r}))")


@pytest.mark.parametrize(
    "planner",
    ["imipath_astar_local", "stapnet", "imipath_pfaco_light", "imipath_astar_local_plus"],
)
def test_learned_planners_run_without_torch(planner: str) -> None:
    run = _cli(*PLAN, "--planner", planner, "--json")
    assert run.returncode in (0, 3), run.stderr
    result = json.loads(run.stdout)
    assert result["planner"].startswith(planner.removesuffix("_light"))
    if planner in ("imipath_astar_local", "imipath_astar_local_plus"):
        assert run.returncode == 0 and result["status"] == "solved"


def test_what_needs_an_extra_says_which(tmp_path: Path) -> None:
    train = _cli("train", "--data", str(tmp_path / "d"), "--out", str(tmp_path / "r"))
    assert train.returncode == 2
    assert 'pip install "imipath[train]"' in train.stderr
    assert len(train.stderr.strip().splitlines()) == 1
    plot = _cli(*PLAN, "--planner", "astar_local", "--plot", str(tmp_path / "p.png"))
    assert plot.returncode == 2 and plot.stdout == ""  # refused before planning
    assert 'pip install "imipath[viz]"' in plot.stderr
    demo = _cli("demo", "--out", str(tmp_path / "demo.png"))
    assert demo.returncode == 2 and demo.stdout == ""
    assert 'pip install "imipath[viz]"' in demo.stderr
    ckpt = tmp_path / "m.safetensors"
    ckpt.write_bytes(b"x")
    code = f"""
from imipath.errors import MissingExtraError
from imipath.prior import resolve
import imipath.model, imipath.training.config
try:
    resolve({str(ckpt)!r})
except MissingExtraError as exc:
    assert "imipath[train]" in str(exc)
else:
    raise SystemExit("no MissingExtraError")
try:
    from imipath.model import PolicyNet
except MissingExtraError as exc:
    assert isinstance(exc, ImportError)
else:
    raise SystemExit("no MissingExtraError")
"""
    run = _python(code)
    assert run.returncode == 0, run.stderr


def test_cli_start_imports_nothing_heavy() -> None:
    code = f"""
from imipath.cli.main import build_parser
build_parser()
heavy = sorted(n for n in {HEAVY!r} if n in sys.modules)
assert not heavy, heavy
from imipath.planners import make_planner
from imipath.grid.formats import load_map
grid = load_map({str(ROOT / "examples/maps/bugtrap_forest_32.txt")!r})
assert make_planner("imipath_astar_local").plan(grid, (6, 23), (28, 5)).status.value == "solved"
assert "torch" not in sys.modules and "matplotlib" not in sys.modules
"""
    run = _python(code, block=False)
    assert run.returncode == 0, run.stderr


def test_lazy_packages_export_what_they_list() -> None:
    import imipath.model
    import imipath.training

    for package in (imipath.model, imipath.training):
        assert package.__all__ == sorted(package._EXPORTS)
        for name in package.__all__:
            assert getattr(package, name) is not None
