"""Package metadata: the light runtime, the extras, the licence and the citation agree."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

from imipath.extras import EXTRAS, PURPOSE

ROOT = Path(__file__).resolve().parents[1]
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
PAPER_TITLE = " ".join(
    (
        "Learning Spatiotemporal Decision Priors",
        "for Efficient Path Planning under Partial Observability",
    )
)


def _names(requirements: list[str]) -> set[str]:
    return {re.split(r"[<>=!~\[ ;]", r, maxsplit=1)[0].lower() for r in requirements}


def test_runtime_needs_no_torch_or_matplotlib() -> None:
    runtime = _names(PROJECT["dependencies"])
    assert {"numpy", "scipy", "numba", "onnxruntime"} <= runtime
    assert not runtime & {"torch", "matplotlib", "onnx", "safetensors"}


def test_extras_install_what_the_code_asks_for() -> None:
    extras = PROJECT["optional-dependencies"]
    assert {"train", "viz", "test", "dev"} <= set(extras)
    for extra, packages in EXTRAS.items():
        assert set(packages) <= _names(extras[extra]), extra
        assert extra in PURPOSE
    (self_extra,) = [r for r in extras["test"] if r.startswith("imipath[")]
    assert {"train", "viz"} <= set(self_extra.removeprefix("imipath[").removesuffix("]").split(","))
    assert {"ruff", "mypy"} <= _names(extras["dev"])


def test_shipped_files_are_package_data() -> None:
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    patterns = data["package-data"]["imipath"]
    assert {"**/*.safetensors", "**/*.onnx", "**/*.json", "**/*.npz"} <= set(patterns)


def test_licence_and_citation() -> None:
    assert PROJECT["license"] == {"text": "MIT"}
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    assert "License :: OSI Approved :: MIT License" in PROJECT["classifiers"]
    citation = (ROOT / "CITATION.cff").read_text()
    assert "cff-version: 1.2.0" in citation and "license: MIT" in citation
    assert f'title: "{PAPER_TITLE}"' in citation
    assert f"version: {PROJECT['version']}" in citation
    assert citation.count("family-names:") == 10  # the paper's ten authors


@pytest.mark.slow
def test_the_wheel_ships_every_package_file_and_runs_installed(tmp_path: Path) -> None:
    """``python -m build`` gives a wheel with every non-Python file of the package (the models,
    the suites, the paper's numbers); installed alone, it plans with the shipped prior."""
    pytest.importorskip("build")
    tree = tmp_path / "tree"
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        (tree / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / name, tree / name)
    shutil.copytree(
        ROOT / "src", tree / "src", ignore=shutil.ignore_patterns("__pycache__", "*.egg-info")
    )
    build = [sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir", str(tmp_path)]
    run = subprocess.run(build, cwd=tree, capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stderr[-2000:]
    (wheel,) = tmp_path.glob("imipath-*.whl")
    with zipfile.ZipFile(wheel) as zf:
        shipped = {n for n in zf.namelist() if not n.endswith(".py") and ".dist-info/" not in n}
    package = ROOT / "src"
    expected = {
        p.relative_to(package).as_posix()
        for p in (package / "imipath").rglob("*")
        if p.is_file() and p.suffix != ".py" and "__pycache__" not in p.parts
    }
    assert shipped == expected
    assert {
        "imipath/model/pretrained/default.onnx",
        "imipath/model/pretrained/field/plus.onnx",
    } <= shipped
    site = tmp_path / "site"
    install = [
        sys.executable,
        "-m",
        "pip",
        "install",
        "--no-deps",
        "--no-index",
        "--target",
        str(site),
        str(wheel),
    ]
    run = subprocess.run(install, capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stderr[-2000:]
    code = (
        "import imipath, numpy as np; from imipath.planners import make_planner; "
        "r = make_planner('imipath_astar_local').plan(np.zeros((12, 12), bool), (0, 0), (11, 11)); "
        "print(imipath.__file__, r.status.value)"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"} | {"PYTHONPATH": str(site)}
    run = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        check=False,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    where, status = run.stdout.split()
    assert Path(where).is_relative_to(site) and status == "solved"
