"""Package metadata: the light runtime, the extras, the licence and the citation agree."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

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
