"""The README's Python example runs as written."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_example_runs(capsys: pytest.CaptureFixture[str]) -> None:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "README.md has no python example"
    for code in blocks:
        exec(compile(code, str(README), "exec"), {})
    out = capsys.readouterr().out.splitlines()
    assert [line.split()[:2] for line in out] == [
        ["astar_global", "solved"],
        ["astar_local", "solved"],
        ["imipath_astar_local", "solved"],
    ]


def test_readme_example_map_exists() -> None:
    for path in re.findall(r"--map (examples/\S+)", README.read_text()):
        assert (README.parent / path).is_file(), path
