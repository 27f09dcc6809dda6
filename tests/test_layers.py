"""The import graph of ``src/imipath``: no upward import between subpackages, no cycle.

Every ``import`` / ``from ... import`` is read from the source (function-local and
``TYPE_CHECKING`` imports included), and so is ``importlib.import_module`` with a literal name or
an f-string whose literal prefix names a package (an edge to every module under it), and so is a
string entry point ``"imipath.module:Name"`` (a loader a registry imports on first use). The
layers, lowest first, are :data:`LAYERS`; a module may import its own subpackage and any lower
one, and the top-level modules (``errors``, ``files``, ``extras``, ``options``, ``registry``)
import only each other. No string entry point names a higher layer. The one upward edge is
:data:`LOADER_HOOK`: the prior registry imports the model package (no module of it, no function)
on the first network loader it lacks, and the model package registers its loaders on import, so
nothing below the model imports torch. Inside ``planners`` the families import the engine
(:data:`ENGINE`), never the other way: the engine's registry alone names the families.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "imipath"
LAYERS = (
    "grid", "observe", "search", "prior", "planners", "model", "data", "training", "evaluation",
    "integrations", "viz", "envs", "cli",
)  # fmt: skip
"""Subpackages in import order: each may import those before it, never those after."""
LOADER_HOOK = ("imipath.prior.registry", "imipath.model")
"""The one upward edge: the module that imports the package registering the network loaders, and
that package (the package itself, by ``importlib.import_module``; never a string loader)."""
NO_PLANNERS = ("model", "data", "training")
"""Layers above ``planners`` that use ``search`` and ``prior`` only, never a planner: the experts
run the search-layer engines, and training takes the learner's planner from its caller."""
ENGINE = "imipath.planners.engine"
"""The engine every planner family runs on (the episode step, the online loop, the recovery
rules, results, the registry, the navigator); the other modules of ``planners`` are the families."""
ENGINE_REGISTRY = ("imipath.planners.engine.registry", "imipath.planners.presets")
"""The one engine module that names families, and the one family module it imports: the colony
presets (names and options, no colony code). It names every other family by a string entry point,
imported on first use."""
_ENTRY_POINT = re.compile(rf"^({PACKAGE}(?:\.\w+)+):[\w.]+$")
ENTRY_POINTS = (f"{PACKAGE}.__main__",)
"""Top-level modules that are entry points, allowed to import any layer."""


def module_files(src: Path, package: str) -> dict[str, Path]:
    """Dotted module name -> source file, for every module of ``package`` under ``src``."""
    out = {}
    for path in sorted((src / package).rglob("*.py")):
        parts = path.relative_to(src).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _imported(node: ast.AST, module: str, is_package: bool) -> Iterator[tuple[str, bool]]:
    """``(dotted name, certain)`` for what a node imports: ``from a import b`` gives ``(a, True)``
    and ``(a.b, False)`` (``a.b`` is a module only if such a file exists)."""
    if isinstance(node, ast.Import):
        yield from ((alias.name, True) for alias in node.names)
    elif isinstance(node, ast.ImportFrom):
        base = node.module or ""
        if node.level:
            anchor = module.split(".")
            anchor = anchor[: len(anchor) - node.level + (1 if is_package else 0)]
            base = ".".join([*anchor, base] if base else anchor)
        yield base, True
        yield from ((f"{base}.{alias.name}", False) for alias in node.names)
    elif (
        isinstance(node, ast.Call)
        and isinstance(node.func, ast.Attribute | ast.Name)
        and (node.func.attr if isinstance(node.func, ast.Attribute) else node.func.id)
        == "import_module"
        and node.args
    ):
        arg = node.args[0]
        if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
            yield arg.value, True
        elif isinstance(arg, ast.JoinedStr) and arg.values:
            head = arg.values[0]
            if isinstance(head, ast.Constant) and str(head.value).endswith("."):
                yield str(head.value) + "*", True
    elif isinstance(node, ast.Constant) and isinstance(node.value, str):
        match = _ENTRY_POINT.match(node.value)
        if match:
            yield match.group(1), True


def import_graph(src: Path, package: str) -> dict[str, set[str]]:
    """Module -> what of ``package`` it imports: modules, and names of ``package`` that have no
    file (still checked against the layers); ``pkg.*`` expands to pkg's modules."""
    modules = module_files(src, package)
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        edges: set[str] = set()
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            for target, certain in _imported(node, name, path.name == "__init__.py"):
                if target.endswith(".*"):
                    edges.update(m for m in modules if m.startswith(target[:-1]))
                elif target in modules or (
                    certain and (target == package or target.startswith(f"{package}."))
                ):
                    edges.add(target)
        edges.discard(name)
        graph[name] = edges
    return graph


def layer_of(module: str, package: str) -> str | None:
    """The subpackage of a module (``None`` for a top-level module)."""
    parts = module.split(".")
    if len(parts) >= 2 and parts[1] in LAYERS:
        return parts[1]
    return None


def upward_imports(graph: dict[str, set[str]], package: str) -> list[str]:
    """``a -> b`` against :data:`LAYERS` or out of a top-level module, one per module and layer."""
    bad: dict[tuple[str, str], str] = {}
    for a, targets in graph.items():
        la = layer_of(a, package)
        for b in sorted(targets):
            lb = layer_of(b, package)
            if lb is None:
                continue  # top-level modules are importable from everywhere
            if la is None:
                if a not in ENTRY_POINTS and a != package:
                    bad.setdefault((a, lb), f"{a} -> {b} (a top-level module imports a layer)")
            elif LAYERS.index(lb) > LAYERS.index(la) and (a, b) != LOADER_HOOK:
                bad.setdefault((a, lb), f"{a} -> {b} ({la} may not import {lb})")
    return list(bad.values())


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def _package_graph(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    """The same graph between subpackages (top-level modules left out)."""
    out: dict[str, set[str]] = {}
    for a, targets in graph.items():
        la = layer_of(a, PACKAGE)
        if la is None:
            continue
        out.setdefault(la, set()).update(
            lb for b in targets if (lb := layer_of(b, PACKAGE)) not in (None, la)
        )
    return out


GRAPH = import_graph(SRC, PACKAGE)


def test_the_graph_sees_the_package() -> None:
    assert {layer_of(m, PACKAGE) for m in GRAPH} >= set(LAYERS)
    assert "imipath.prior" in GRAPH["imipath.planners.aco.planners"]


def test_no_upward_import() -> None:
    assert upward_imports(GRAPH, PACKAGE) == []


def test_model_data_and_training_use_search_and_prior_not_planners() -> None:
    users = sorted(
        f"{a} -> {b}"
        for a, targets in GRAPH.items()
        if layer_of(a, PACKAGE) in NO_PLANNERS
        for b in targets
        if layer_of(b, PACKAGE) == "planners"
    )
    assert users == []


def test_string_loaders_are_edges() -> None:
    assert "imipath.model.stapnet.prior" in GRAPH["imipath.model"]
    assert "imipath.planners.astar" in GRAPH["imipath.planners.engine.registry"]


def _in_engine(module: str) -> bool:
    return module == ENGINE or module.startswith(f"{ENGINE}.")


def test_the_engine_imports_no_family() -> None:
    registry, presets = ENGINE_REGISTRY
    modules = module_files(SRC, PACKAGE)
    bad = []
    for a in sorted(m for m in GRAPH if _in_engine(m)):
        path = modules[a]
        tree = ast.parse(path.read_text(), filename=str(path))
        imported = {
            target
            for node in ast.walk(tree)
            if isinstance(node, ast.Import | ast.ImportFrom)
            for target, _ in _imported(node, a, path.name == "__init__.py")
        }
        for b in sorted(GRAPH[a]):
            if layer_of(b, PACKAGE) != "planners" or _in_engine(b):
                continue
            if a == registry and (b == presets or b not in imported):
                continue  # the colony presets, or a family named by its string entry point
            bad.append(f"{a} -> {b}")
    assert bad == []
    assert "imipath.planners.astar" in GRAPH[registry]
    assert [b for b in GRAPH[presets] if b.startswith(f"{PACKAGE}.")] == []


def test_the_prior_layer_names_no_model_loader() -> None:
    a, package = LOADER_HOOK
    up = {b for b in GRAPH[a] if layer_of(b, PACKAGE) == layer_of(package, PACKAGE)}
    assert up == {package}  # the package alone: its loaders register themselves


def _bound_at_import(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    """The graph without the loader hook's late-bound edge (imported on first use only)."""
    return {a: {b for b in targets if (a, b) != LOADER_HOOK} for a, targets in graph.items()}


def test_no_cycle_between_modules_or_subpackages() -> None:
    bound = _bound_at_import(GRAPH)
    assert cycles(bound) == []
    assert cycles(_package_graph(bound)) == []


@pytest.mark.parametrize(
    ("files", "want_up", "want_cycle"),
    [
        ({"grid/a.py": "def f():\n    from imipath.planners import b\n"}, 1, 0),
        ({"cli/a.py": "import imipath.cli.b\n", "cli/b.py": "from . import a\n"}, 0, 1),
        (
            {
                "cli/main.py": "import importlib\nimportlib.import_module(f'imipath.cli.{n}')\n",
                "cli/x.py": "from imipath.cli.main import EXIT\n",
            },
            0,
            1,
        ),
        ({"errors.py": "from imipath.grid import a\n", "grid/a.py": ""}, 1, 0),
        ({"planners/a.py": "if TYPE_CHECKING:\n    from imipath.model.b import B\n"}, 1, 0),
        ({"model/a.py": "from imipath.prior import Prior\n"}, 0, 0),
        ({"grid/a.py": "LOADER = 'imipath.model.b:load'\n", "model/b.py": ""}, 1, 0),
    ],
)
def test_the_checks_catch_what_they_should(
    tmp_path: Path, files: dict[str, str], want_up: int, want_cycle: int
) -> None:
    for rel, text in {"__init__.py": "", **files}.items():
        path = tmp_path / PACKAGE / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        (path.parent / "__init__.py").touch()
        path.write_text(text)
    graph = import_graph(tmp_path, PACKAGE)
    assert len(upward_imports(graph, PACKAGE)) == want_up
    assert len(cycles(graph)) == want_cycle


def test_every_import_of_the_package_names_a_module_that_exists() -> None:
    modules = module_files(SRC, PACKAGE)
    missing = sorted(
        f"{name} imports {target}"
        for name, edges in import_graph(SRC, PACKAGE).items()
        for target in edges
        if target not in modules
    )
    assert missing == []
