"""Declared options (imipath.options): one validation mechanism, rendered into the CLI help."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from dataclasses import dataclass

import pytest

from imipath.errors import ConfigError
from imipath.options import Bounds, describe, field_docs, option, validate
from imipath.planners import available_planners, make_planner, options_help, planner_class


@dataclass(frozen=True, kw_only=True)
class _Toy:
    """A toy.

    Attributes:
        weight: factor on h,
            continued on a second line.
        steps: how many.
        mode: ``"a"`` or ``"b"``.
        flag: a switch.
        limit: optional cap.
    """

    weight: float = option(1.0, ge=0)
    steps: int = option(1, ge=1, le=64)
    mode: str = option("a", choices=("a", "b"))
    flag: bool = False
    limit: float | None = option(None, gt=0, lt=1)

    def __post_init__(self) -> None:
        validate(self)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"weight": -1.0}, "weight must be a number >= 0, got -1.0"),
        ({"weight": True}, "weight must be a number >= 0, got True"),
        ({"weight": float("inf")}, "weight must be finite"),
        ({"steps": 0}, "steps must be an integer in [1, 64], got 0"),
        ({"steps": 2.0}, "steps must be an integer in [1, 64], got 2.0"),
        ({"mode": "c"}, "mode must be one of a, b; got 'c'"),
        ({"flag": 1}, "flag must be true or false, got 1"),
        ({"limit": 1.0}, "limit must be a number in (0, 1), got 1.0"),
    ],
)
def test_a_bad_value_names_the_option_its_range_and_the_value(
    kwargs: dict[str, object], message: str
) -> None:
    with pytest.raises(ConfigError) as err:
        _Toy(**kwargs)  # type: ignore[arg-type]
    assert message in str(err.value)


def test_good_values_pass_and_none_only_where_the_type_allows_it() -> None:
    _Toy(weight=0, steps=64, mode="b", flag=True, limit=0.5)
    _Toy(limit=None)
    with pytest.raises(ConfigError, match="steps must be an integer"):
        _Toy(steps=None)  # type: ignore[arg-type]


def test_bounds_text() -> None:
    assert Bounds(ge=0).text() == ">= 0"
    assert Bounds(gt=0, lt=1).text() == "in (0, 1)"
    assert Bounds(ge=1, le=64).text() == "in [1, 64]"
    assert Bounds(le=3).text() == "<= 3"
    assert Bounds(choices=("x", None)).text() == "x|none"
    assert Bounds().text() == ""


def test_help_comes_from_the_docstring_once() -> None:
    docs = field_docs(_Toy)
    assert docs["weight"] == "factor on h, continued on a second line."
    rows = {d.name: d for d in describe(_Toy)}
    assert rows["mode"].help == '"a" or "b".'
    assert rows["limit"].type == "float | None" and rows["limit"].constraint == "in (0, 1)"
    assert rows["steps"].default == 1


def test_every_registered_dataclass_planner_documents_every_option() -> None:
    undocumented = []
    for name in available_planners():
        cls = planner_class(name)
        if not (dataclasses.is_dataclass(cls) and isinstance(cls, type)):
            continue
        undocumented += [f"{name}.{d.name}" for d in describe(cls) if not d.help]
    assert not undocumented


def test_planner_options_are_checked_in_one_place() -> None:
    with pytest.raises(ConfigError, match="rho must be a number in \\[0, 1e\\+06\\]"):
        make_planner("imipath_astar_local@rho=-1")
    with pytest.raises(ConfigError, match="rho must be a number in \\(0, 1\\)"):
        make_planner("pfaco@rho=2")
    with pytest.raises(ConfigError, match="memory must be one of none, seen"):
        make_planner("astar_local@memory=all")


def test_options_help_marks_the_alias_fixed_options() -> None:
    text = options_help("imipath_astar_local_f1@mu=2")
    assert "fusion" in text and "f1 (fixed)" in text
    line = next(x for x in text.splitlines() if x.strip().startswith("mu "))
    assert " 2 " in line and "in [0, 1e+06]" in line


def test_cli_lists_options() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "imipath", "plan", "--planner", "pfaco", "--list-options"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    assert "evaporation rate" in out.stdout and "in (0, 1)" in out.stdout
    bad = subprocess.run(
        [sys.executable, "-m", "imipath", "plan", "--planner", "nope", "--list-options"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert bad.returncode == 2 and "unknown planner" in bad.stderr
