"""The registry and option specs: parsing, making, aliases, stamped names, plugins."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from importlib import metadata

import pytest

from imipath.cli.main import main
from imipath.errors import ConfigError
from imipath.grid.formats import parse_ascii
from imipath.planners import available_planners, make_planner, planner_options, register
from imipath.planners.astar import AStarGlobal
from imipath.planners.astar_local import AStarLocal
from imipath.planners.engine import registry as planner_registry
from imipath.registry import Registry, format_spec, parse_spec, parse_value

GRID = parse_ascii(
    """
    .........
    .#######.
    .........
    """
)


@pytest.mark.parametrize(
    ("text", "value"),
    [("3", 3), ("-2", -2), ("0.5", 0.5), ("1e-6", 1e-6), ("true", True), ("False", False),
     ("none", None), ("None", None), ("unvisited", "unvisited"), ("nan", "nan"), ("", "")],
)  # fmt: skip
def test_parse_value(text: str, value: object) -> None:
    assert parse_value(text) == value and type(parse_value(text)) is type(value)


def test_parse_spec_good() -> None:
    assert parse_spec("astar_local") == ("astar_local", {})
    name, opts = parse_spec("imipath_astar_local@rho=1@mu=0.25@escape=unvisited@max_steps=none")
    assert name == "imipath_astar_local"
    assert opts == {"rho": 1, "mu": 0.25, "escape": "unvisited", "max_steps": None}
    assert list(opts) == ["rho", "mu", "escape", "max_steps"]  # the order given
    assert (
        format_spec(name, opts)
        == "imipath_astar_local@rho=1@mu=0.25@escape=unvisited@max_steps=none"
    )


@pytest.mark.parametrize(
    "spec", ["", "@rho=1", "astar_local@escape", "astar_local@=1", "astar_local@rho=1@rho=2",
             "astar_local@2x=1"],
)  # fmt: skip
def test_parse_spec_bad(spec: str) -> None:
    with pytest.raises(ConfigError):
        parse_spec(spec)


def test_string_options_keep_their_text() -> None:
    planner = make_planner("astar_local@escape=none")
    assert isinstance(planner, AStarLocal) and planner.escape == "none"
    assert planner.name == "astar_local@escape=none"
    window = make_planner("imipath_pfaco@prior_radius=none")
    assert window.prior_radius is None  # type: ignore[attr-defined]


def test_unknown_option_names_the_valid_ones() -> None:
    with pytest.raises(ConfigError, match=r"no option speed; its options are: .*escape.*fov"):
        make_planner("astar_local@speed=2")
    with pytest.raises(ConfigError, match="escape must be one of"):
        make_planner("astar_local@escape=teleport")
    with pytest.raises(
        ConfigError, match="unknown planner 'astar_locale'; did you mean astar_local"
    ):
        make_planner("astar_locale@escape=none")
    with pytest.raises(ConfigError, match="did you mean imipath_pfaco_light"):
        make_planner("imipath_pfaco_ligth")


def test_alias_fixes_its_options() -> None:
    assert planner_options("imipath_astar_local_f1")["fusion"] == "f1"  # type: ignore[index]
    with pytest.raises(ConfigError, match="fixes fusion"):
        make_planner("imipath_astar_local_f1@fusion=f2")
    assert make_planner("imipath_astar_local_f1@rho=1").name == "imipath_astar_local_f1@rho=1"


def test_spec_and_keyword_options_agree_or_fail() -> None:
    assert make_planner("astar_local@fov=9", fov=9).fov == 9  # type: ignore[attr-defined]
    with pytest.raises(ConfigError, match="give each option once"):
        make_planner("astar_local@fov=9", fov=7)


def test_every_registered_name_reports_itself() -> None:
    for name in available_planners():
        planner = make_planner(name)
        assert planner.name == name, name


def test_name_is_the_spec_in_results() -> None:
    spec = "astar_local@escape=unvisited"
    res = make_planner(spec).plan(GRID, (0, 0), (2, 8))
    assert res.planner == spec
    # keyword options that differ from the defaults are appended; defaults are not
    assert make_planner("astar_local", fov=11, escape="unvisited").name == spec
    assert make_planner("astar_global", corner_cutting=False).name == "astar_global"


class PlainPlanner:
    """A planner that is not a dataclass: any class with ``name`` and ``plan`` works."""

    def __init__(self, *, weight: float = 1.0) -> None:
        self.weight = weight

    @property
    def name(self) -> str:
        return f"plain(weight={self.weight})"

    def plan(self, grid, start, goal, *, rng=None):  # noqa: ANN001, ANN201
        return AStarGlobal().plan(grid, start, goal, rng=rng)


@dataclass(frozen=True, kw_only=True)
class Scaled:
    size: int = 3


def test_register_callables_strings_and_non_dataclasses(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(planner_registry, "PLANNERS", Registry("planner"))
    register("plain", PlainPlanner)
    register("plain_heavy", PlainPlanner, weight=3.0)
    register("by_path", "imipath.planners.astar:AStarGlobal")
    planner = planner_registry.make_planner("plain@weight=2.5")
    assert isinstance(planner, PlainPlanner) and planner.weight == 2.5
    assert planner.name == "plain(weight=2.5)"  # its own property wins
    assert planner_registry.make_planner("plain_heavy").weight == 3.0  # type: ignore[attr-defined]
    with pytest.raises(ConfigError, match="no option size"):
        planner_registry.make_planner("plain@size=1")
    assert isinstance(planner_registry.make_planner("by_path"), AStarGlobal)
    with pytest.raises(ConfigError, match="cannot register"):
        register("bad@name", PlainPlanner)
    register("broken", "imipath.planners.astar:NoSuchPlanner")
    with pytest.raises(ConfigError, match="cannot load entry point"):
        planner_registry.make_planner("broken")


def test_plugins_register_through_entry_points(monkeypatch: pytest.MonkeyPatch) -> None:
    eps = [metadata.EntryPoint("plugin_astar", "imipath.planners.astar:AStarGlobal", "x")]
    monkeypatch.setattr("imipath.registry._entry_points", lambda group: eps)
    reg: Registry[object] = Registry("planner", group="imipath.planners")
    assert reg.names() == ["plugin_astar"]
    assert isinstance(reg.make("plugin_astar"), AStarGlobal)
    assert reg.make("plugin_astar@corner_cutting=true").name == "plugin_astar@corner_cutting=true"  # type: ignore[attr-defined]


def test_cli_plan_takes_a_spec(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:  # noqa: ANN001
    map_path = tmp_path / "m.txt"
    map_path.write_text(".........\n.#######.\n.........\n")
    spec = "astar_local@escape=unvisited"
    code = main(["plan", "--map", str(map_path), "--start", "0,0", "--goal", "2,8",
                 "--planner", spec, "--json"])  # fmt: skip
    assert code == 0
    assert json.loads(capsys.readouterr().out)["planner"] == spec
    code = main(["plan", "--map", str(map_path), "--start", "0,0", "--goal", "2,8",
                 "--planner", "astar_local@speed=3"])  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "its options are" in err[0]


def test_cli_bench_carries_specs(tmp_path) -> None:  # noqa: ANN001
    out = tmp_path / "run"
    specs = "astar_local@escape=unvisited,astar_local@escape=none"
    code = main(["bench", "--suite", "small", "--limit", "3", "--planners", specs,
                 "--reference", "astar_local@escape=unvisited", "--out", str(out),
                 "--no-progress"])  # fmt: skip
    assert code == 0
    with open(out / "instances.csv") as fh:
        planners = {row["planner"] for row in csv.DictReader(fh)}
    assert planners == set(specs.split(","))


def test_colony_names_are_the_named_presets() -> None:
    from imipath.planners.engine.registry import PLANNERS
    from imipath.planners.presets import COLONY_PRESETS

    colonies = {n for n in available_planners() if PLANNERS.entry(n).entry_point in {
        p.entry_point for p in COLONY_PRESETS.values()}}  # fmt: skip
    assert colonies == set(COLONY_PRESETS)
    for name in ("pfaco_light", "imipath_pfaco_v1_agent_light", "pfaco_global"):
        preset = COLONY_PRESETS[name]
        assert dict(PLANNERS.entry(name).options) == preset.options
        assert make_planner(name).name == name
    assert COLONY_PRESETS["imipath_mmas2020_v1_light"].options == {
        "variant": "mmas2020", "budget": "light", "fusion": "v1"}  # fmt: skip
    with pytest.raises(ConfigError, match="did you mean pfaco_light"):
        make_planner("pfaco_lite")
