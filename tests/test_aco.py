"""The ant-colony family: valid paths, determinism, success, fusion, expert, registry."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy import ndimage

from imipath.data.experts import ColonyExpert
from imipath.errors import ConfigError
from imipath.grid.moves import MOVES, NUM_MOVES
from imipath.grid.paths import check_path, path_length
from imipath.observe.encode import ObservationEncoder
from imipath.planners import available_planners, make_planner
from imipath.planners.aco import (
    VARIANTS,
    ACOGlobal,
    ACOOnline,
    planner_name,
    run_colony,
    variant_rules,
    window_phi,
)
from imipath.planners.aco.fusion import LazyWindowPhi
from imipath.planners.engine.online import LocalContext, run_episode
from imipath.prior import UniformPrior
from imipath.search.colony import initial_pheromone

MAZE = np.array(
    [list(row) for row in ["..........", ".####.###.", ".#......#.", ".#.####.#.", "...#..#...",
                           "##.#..#.##", "...#.##...", ".#.#....#.", ".#.######.", ".........."]]
) == "#"  # fmt: skip


class TowardGoalPrior:
    """A fake network: puts 0.93 on the move that points at the goal cue of ``M_G``."""

    def __init__(self, fov: int = 11) -> None:
        self.encoder = ObservationEncoder(fov=fov)
        self.calls = 0

    def probs(self, obs: np.ndarray) -> np.ndarray:
        self.calls += 1
        fov = obs.shape[-1]
        c = (fov - 1) // 2
        out = np.full((obs.shape[0], NUM_MOVES), 0.01, dtype=np.float32)
        for b in range(obs.shape[0]):
            gi, gj = np.unravel_index(int(np.argmax(obs[b, 2])), (fov, fov))
            d = np.array([np.sign(gi - c), np.sign(gj - c)])
            hits = np.flatnonzero((d == MOVES).all(axis=1))
            out[b, hits[0] if len(hits) else 0] = 0.93
        return out


def _component_pair(grid: np.ndarray, rng: np.random.Generator):
    labels, n = ndimage.label(~grid)
    if n == 0:
        return None
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    cells = np.argwhere(labels == sizes.argmax())
    if len(cells) < 2:
        return None
    a, b = rng.choice(len(cells), size=2, replace=False)
    return tuple(int(v) for v in cells[a]), tuple(int(v) for v in cells[b])


@pytest.mark.parametrize("variant", VARIANTS)
def test_colony_paths_are_valid_and_seeded(variant: str) -> None:
    rules = variant_rules(variant)
    start, goal = (0, 0), (9, 9)
    first = run_colony(
        MAZE, start, goal, rules, ants=15, iterations=10, rng=np.random.default_rng(3)
    )
    assert first.found
    check_path(MAZE, first.path, start, goal)
    assert len(set(first.path)) == len(first.path), "tabu: an ant's path is simple"
    assert first.length == pytest.approx(path_length(first.path))
    assert first.ant_steps >= 15 * 10 * (len(first.path) - 1) // 2
    again = run_colony(
        MAZE, start, goal, rules, ants=15, iterations=10, rng=np.random.default_rng(3)
    )
    assert again == first


def test_colony_reports_no_path() -> None:
    grid = np.zeros((5, 5), dtype=bool)
    grid[:, 2] = True
    res = run_colony(grid, (0, 0), (4, 4), variant_rules("pfaco"), ants=5, iterations=3,
                     rng=np.random.default_rng(0))  # fmt: skip
    assert not res.found and res.path == () and res.length == np.inf and res.ant_steps > 0


def test_pfaco_initial_pheromone_is_targeted() -> None:
    tau = initial_pheromone(variant_rules("pfaco"), (11, 11), (5, 0), (5, 10))
    wp = 13
    cell = (5 + 1) * wp + 5 + 1
    east, west = 2, 6
    # Toward the goal doubles (a = 2); on the segment both ratio terms are 1.
    assert tau[cell, east] == pytest.approx(4.0)
    assert tau[cell, west] == pytest.approx(2.0)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), density=st.floats(0.0, 0.4))
def test_every_variant_online_on_fuzzed_maps(seed: int, density: float) -> None:
    rng = np.random.default_rng(seed)
    grid = rng.random((14, 14)) < density
    pair = _component_pair(grid, rng)
    if pair is None:
        return
    start, goal = pair
    for variant in VARIANTS:
        res = make_planner(f"{variant}_light", fov=7).plan(grid, start, goal, rng=rng)
        check_path(grid, res.path, start, goal if res.solved else None)
        assert res.explored > 0 and res.info["options"]["variant"] == variant
        glob = run_colony(grid, start, goal, variant_rules(variant), ants=4, iterations=2, rng=rng)
        assert glob.found  # one component: tabu + backtracking always gets there
        check_path(grid, glob.path, start, goal)


def test_online_episode_is_deterministic_and_records_info() -> None:
    planner = make_planner("pfaco_light")
    a = planner.plan(MAZE, (0, 0), (9, 9), rng=np.random.default_rng(7))
    b = planner.plan(MAZE, (0, 0), (9, 9), rng=np.random.default_rng(7))
    assert a.solved and a.path == b.path and a.explored == b.explored > 0
    assert a.info["heuristic"] == "step" and a.info["rho"] == 0.2
    assert a.info["options"]["ants"] == 15 and a.info["options"]["iterations"] == 10
    goal = make_planner("pfaco_light", heuristic="goal").plan(
        MAZE, (0, 0), (9, 9), rng=np.random.default_rng(7)
    )
    assert goal.info["heuristic"] == "goal" and goal.explored != a.explored


@pytest.mark.parametrize("suite_name", ["small", "large"])
@pytest.mark.parametrize("name", ["pfaco_light", "imipath_pfaco_light"])
def test_pfaco_solves_suite_subset(suite_name: str, name: str) -> None:
    from imipath.evaluation.builders import load_suite

    planner = make_planner(name, model="uniform")
    for inst in load_suite(suite_name).head(20).instances:
        res = planner.plan(inst.grid, inst.start, inst.goal, rng=inst.rng())
        assert res.solved, f"{name} failed on {suite_name}[{inst.index}]: {res.status}"
        check_path(inst.grid, res.path, inst.start, inst.goal)


def test_uniform_prior_fusion_equals_the_classical_variant() -> None:
    rng = np.random.default_rng
    for fused in ("imipath_pfaco_light", "imipath_pfaco_v1_light"):
        plain = make_planner("pfaco_light").plan(MAZE, (0, 0), (9, 9), rng=rng(1))
        same = make_planner(fused, model="uniform").plan(MAZE, (0, 0), (9, 9), rng=rng(1))
        assert same.path == plain.path and same.planner == f"{fused}@model=uniform"


def _episode(prior, fusion: str, grid=MAZE, start=(0, 0), goal=(9, 9), seed=1, memory="none",
             **options):  # fmt: skip
    from imipath.planners.aco import ACOLocalPlanner

    local = ACOLocalPlanner(variant_rules("pfaco"), ants=15, iterations=10, fusion=fusion,
                            prior=prior, **options)  # fmt: skip
    return run_episode(grid, start, goal, local, name="x", fov=7, memory=memory,
                       rng=np.random.default_rng(seed))  # fmt: skip


def test_a_prior_steers_the_colony() -> None:
    grid = np.zeros((9, 9), dtype=bool)
    south = np.full((9, 9, NUM_MOVES), 0.01)
    south[:, :, 4] = 0.93  # a prior that insists on moving south
    rules = variant_rules("pfaco")
    runs = {
        fusion: run_colony(
            grid,
            (0, 0),
            (0, 8),
            rules,
            ants=15,
            iterations=10,
            rng=np.random.default_rng(0),
            phi=south,
            fusion=fusion,
        )  # fmt: skip
        for fusion in ("none", "v2", "v1")
    }
    assert runs["none"].length == pytest.approx(8.0)  # the straight line
    assert any(r[0] > 0 for r in runs["v2"].path), "v2: phi biases every step"
    assert runs["v1"].ant_steps != runs["none"].ant_steps, "v1: phi changes the initial tau"
    for res in runs.values():
        check_path(grid, res.path, (0, 0), (0, 8))


class _UpFront(LazyWindowPhi):
    """Every wanted cell evaluated at creation, in one call (the paper's batched rule)."""

    def __init__(self, *args, **kwargs) -> None:  # type: ignore[no-untyped-def]
        super().__init__(*args, **kwargs)
        self.known[:] = True
        self.values = window_phi(self._ctx, self._prior, radius=kwargs.get("radius"),
                                 target=kwargs.get("target"))  # fmt: skip


@pytest.mark.parametrize("fusion", ["v2", "v1"])
def test_the_lazy_window_prior_gives_the_batched_result(
    fusion: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    from imipath.planners.aco import planners

    class Counted(LazyWindowPhi):
        evaluated_total = 0

        def _evaluate(self, region: np.ndarray) -> None:
            before = self.evaluated
            super()._evaluate(region)
            Counted.evaluated_total += self.evaluated - before

    grid = np.zeros((25, 25), dtype=bool)
    grid[5:20, 12] = True
    runs = {}
    for name, source in (("lazy", Counted), ("up front", _UpFront)):
        monkeypatch.setattr(planners, "LazyWindowPhi", source)
        prior = TowardGoalPrior(fov=11)
        runs[name] = (make_planner("imipath_pfaco" + ("_v1" if fusion == "v1" else "") + "_light",
                                   model=prior, escape="unvisited")
                      .plan(grid, (12, 2), (12, 22), rng=np.random.default_rng(5)))  # fmt: skip
    lazy, up_front = runs["lazy"], runs["up front"]
    assert lazy.solved and lazy.path == up_front.path and lazy.explored == up_front.explored
    assert 0 < Counted.evaluated_total < 60 * lazy.replans  # far fewer than the ~110 wanted


def test_lazy_window_phi_fills_what_the_colony_reads() -> None:
    ctx = _context(fov=7)
    prior = TowardGoalPrior(fov=7)
    dst = ctx.to_window(ctx.g_local)
    eager = window_phi(ctx, prior, target=dst)
    lazy = LazyWindowPhi(ctx, prior, target=dst)
    assert lazy.known[ctx.center] and lazy.calls == 1 and not lazy.known[ctx.reachable].all()
    rules = variant_rules("pfaco")
    colony = {"ants": 10, "iterations": 5, "fusion": "v2"}
    a = run_colony(ctx.window, ctx.center, dst, rules, rng=np.random.default_rng(2), phi=eager,
                   **colony)  # type: ignore[arg-type]  # fmt: skip
    b = run_colony(ctx.window, ctx.center, dst, rules, rng=np.random.default_rng(2), phi=lazy,
                   **colony)  # type: ignore[arg-type]  # fmt: skip
    assert a == b
    np.testing.assert_array_equal(lazy.values[lazy.known], eager[lazy.known])
    assert lazy.evaluated <= int(ctx.reachable.sum()) - 1  # never the colony's goal


def test_window_phi_observation_of_a_cell() -> None:
    from imipath.observe.window import Knowledge, WindowView
    from imipath.planners.engine.online import window_reachable

    class Recorder(TowardGoalPrior):
        def probs(self, obs: np.ndarray) -> np.ndarray:
            self.seen = obs.copy()
            return super().probs(obs)

    grid, pos, start, goal = MAZE, (2, 2), (0, 0), (9, 9)
    view = WindowView(grid, 7)
    knowledge = Knowledge(grid.shape, 7)
    window = view.crop(pos)
    knowledge.observe(window, pos)
    reach = window_reachable(window)
    traj = ((0, 0), (1, 0), (2, 1), (2, 2))
    ctx = LocalContext(position=pos, start=start, goal=goal, step=3, window=window,
                       origin=(pos[0] - 3, pos[1] - 3), knowledge=knowledge, trajectory=traj,
                       corner_cutting=False)  # fmt: skip
    assert (ctx.reachable == reach).all()
    prior = Recorder(fov=7)
    phi = window_phi(ctx, prior)
    cells = np.argwhere(reach)
    assert prior.seen.shape == (len(cells), 4, 7, 7)
    b = next(k for k, (i, j) in enumerate(cells) if (i, j) == (3, 4))  # map cell (2, 3)
    want = prior.encoder.encode(knowledge.window_at((2, 3)), (2, 3), start, goal, traj + ((2, 3),))
    np.testing.assert_array_equal(prior.seen[b], want)
    assert phi.shape == (7, 7, 8)
    np.testing.assert_allclose(phi[~reach], 1 / 8)
    np.testing.assert_allclose(phi[reach].sum(axis=1), 1.0, rtol=1e-5)
    assert np.allclose(window_phi(ctx, UniformPrior(ObservationEncoder(fov=7))), 1 / 8)
    with pytest.raises(ConfigError, match="fov"):
        window_phi(ctx, TowardGoalPrior(fov=11))


def _context(pos=(2, 2), traj=((0, 0), (1, 0), (2, 1), (2, 2)), fov=7) -> LocalContext:
    from imipath.observe.window import Knowledge, WindowView
    from imipath.planners.engine.online import local_goal, window_reachable

    window = WindowView(MAZE, fov).crop(pos)
    knowledge = Knowledge(MAZE.shape, fov)
    knowledge.observe(window, pos)
    reach = window_reachable(window)
    r = (fov - 1) // 2
    ctx = LocalContext(position=pos, start=(0, 0), goal=(9, 9), step=len(traj) - 1,
                       window=window, origin=(pos[0] - r, pos[1] - r), knowledge=knowledge,
                       trajectory=traj, corner_cutting=False)  # fmt: skip
    assert ctx.g_local == local_goal(window, pos, (9, 9), reachable=reach)  # computed on use
    return ctx


def test_prior_radius_limits_the_evaluated_cells() -> None:
    from imipath.planners.aco import agent_phi

    class Counter(TowardGoalPrior):
        def probs(self, obs: np.ndarray) -> np.ndarray:
            self.batch = obs.shape[0]
            return super().probs(obs)

    ctx = _context()
    prior = Counter(fov=7)
    full = window_phi(ctx, prior)
    near = window_phi(ctx, prior, radius=1)
    assert prior.batch == int(ctx.reachable[2:5, 2:5].sum())
    np.testing.assert_allclose(near[2:5, 2:5], full[2:5, 2:5])
    outside = np.ones((7, 7), dtype=bool)
    outside[2:5, 2:5] = False
    np.testing.assert_allclose(near[outside], 1 / 8)
    goal = window_phi(ctx, prior, target=(3, 4))  # the colony's goal: ants never choose there
    assert prior.batch == int(ctx.reachable.sum()) - 1
    np.testing.assert_allclose(goal[3, 4], 1 / 8)
    np.testing.assert_allclose(np.delete(goal.reshape(49, 8), 3 * 7 + 4, axis=0),
                               np.delete(full.reshape(49, 8), 3 * 7 + 4, axis=0))  # fmt: skip
    own = window_phi(ctx, prior, radius=0)
    assert prior.batch == 1
    np.testing.assert_allclose(own[3, 3], full[3, 3])
    np.testing.assert_allclose(agent_phi(ctx, prior), full[3, 3])
    own[3, 3] = 1 / 8
    np.testing.assert_allclose(own, 1 / 8)
    for bad in (-1, 1.5, True):
        with pytest.raises(ConfigError, match="prior_radius"):
            ACOOnline(prior_radius=bad)  # type: ignore[arg-type]


def test_prior_escape_follows_the_prior_out_of_a_trap() -> None:
    from imipath.planners.aco import ACOLocalPlanner, ACOOnline

    grid = np.zeros((16, 16), dtype=bool)
    grid[4:12, 10] = True  # a cup open to the west, the goal behind its bottom
    grid[4, 5:11] = grid[11, 5:11] = True
    start, goal = (8, 7), (8, 14)
    prior = TowardGoalPrior(fov=7)
    moves = _episode(prior, "v2", grid, start, goal, 3, escape="prior", prior_radius=0)
    assert moves.solved
    check_path(grid, moves.path, start, goal)
    assert prior.calls == moves.replans  # one observation per replan, colony or prior move
    plain = _episode(None, "none", grid, start, goal, 3, escape="unvisited")
    assert plain.solved and plain.path != moves.path
    local = ACOOnline(budget="light", fusion="v2", model=prior, escape="prior").make_local()
    assert isinstance(local, ACOLocalPlanner) and local.escape == "prior"


@pytest.mark.parametrize("fusion", ["v2", "v1"])
def test_fused_colony_does_not_peek(fusion: str) -> None:
    rng = np.random.default_rng(5)
    grid = rng.random((20, 20)) < 0.2
    start, goal = _component_pair(grid, rng)
    for memory in ("none", "seen"):
        escape = "prior" if memory == "none" else "unvisited"
        first = _episode(TowardGoalPrior(7), fusion, grid, start, goal, 2, memory, escape=escape)
        seen = np.zeros(grid.shape, dtype=bool)
        for r, c in first.path:
            seen[max(r - 3, 0) : r + 4, max(c - 3, 0) : c + 4] = True
        other = grid ^ (~seen & (rng.random(grid.shape) < 0.5))
        other[start] = other[goal] = False
        second = _episode(TowardGoalPrior(7), fusion, other, start, goal, 2, memory,
                          escape=escape)  # fmt: skip
        assert (second.path, second.explored) == (first.path, first.explored)


def test_pfaco_expert_trajectories_feed_the_data_package() -> None:
    from imipath.data.demonstrations import demonstration_samples
    from imipath.data.experts import available_experts, make_expert

    assert "pfaco" in available_experts()
    expert = make_expert("pfaco")
    assert isinstance(expert, ColonyExpert) and expert.name == "pfaco"
    traj = expert.trajectory(MAZE, (0, 0), (9, 9), rng=np.random.default_rng(0))
    assert traj is not None
    check_path(MAZE, traj, (0, 0), (9, 9))
    assert traj == expert.trajectory(MAZE, (0, 0), (9, 9), rng=np.random.default_rng(0))
    samples = demonstration_samples(MAZE, traj, encoder=ObservationEncoder())
    assert len(samples) == len(traj) - 1
    glob = make_planner("pfaco_global").plan(MAZE, (0, 0), (9, 9), rng=np.random.default_rng(0))
    assert glob.solved and list(glob.path) == traj and glob.explored > 0


@pytest.mark.parametrize(("spec", "corner_cutting"), [("as", False), ("pfaco", True)])
def test_a_colony_expert_walks_the_global_planners_path(spec: str, corner_cutting: bool) -> None:
    from imipath.data.experts import make_expert

    expert = make_expert(spec, corner_cutting=corner_cutting)
    assert isinstance(expert, ColonyExpert) and expert.corner_cutting is corner_cutting
    traj = expert.trajectory(MAZE, (0, 0), (9, 9), rng=np.random.default_rng(5))
    planner = ACOGlobal(variant=expert.variant, corner_cutting=corner_cutting)
    glob = planner.plan(MAZE, (0, 0), (9, 9), rng=np.random.default_rng(5))
    assert traj is not None and glob.solved and list(glob.path) == traj


def test_registry_names_and_options() -> None:
    names = set(available_planners())
    for variant in VARIANTS:
        for budget, light in (("full", ""), ("light", "_light")):
            for fusion, name in (("none", f"{variant}{light}"), ("v2", f"imipath_{variant}{light}"),
                                 ("v1", f"imipath_{variant}_v1{light}")):  # fmt: skip
                assert name in names
                planner = make_planner(name, model="uniform", fov=9, max_steps=50)
                assert isinstance(planner, ACOOnline)
                assert (planner.variant, planner.budget, planner.fusion) == (
                    variant,
                    budget,
                    fusion,
                )
                assert name == planner_name(variant, budget, fusion)
                assert planner.name == f"{name}@model=uniform@fov=9@max_steps=50"
    aliases = (("imipath_pfaco_window", None), ("imipath_pfaco_v1_window_light", None),
               ("imipath_pfaco_agent", 0), ("imipath_pfaco_v1_agent_light", 0))  # fmt: skip
    for name, radius in aliases:
        planner = make_planner(name, model="uniform")
        assert isinstance(planner, ACOOnline) and planner.prior_radius == radius
    assert dataclasses.asdict(ACOOnline())["model"] is None
    for bad in ({"variant": "acs"}, {"budget": "huge"}, {"fusion": "v3"}, {"heuristic": "x"},
                {"escape": "jump"}):  # fmt: skip
        with pytest.raises(ConfigError):
            ACOOnline(**bad)  # type: ignore[arg-type]
    with pytest.raises(ConfigError):
        variant_rules("acs")


def test_eta_is_the_step_length_by_default() -> None:
    from imipath.search.colony import heuristic_field
    from imipath.search.colony_rules import DEFAULT_HEURISTIC

    assert DEFAULT_HEURISTIC == "step"
    rules = variant_rules("pfaco")
    eta_beta, static = heuristic_field(rules, (5, 5), (4, 4), "step")
    np.testing.assert_allclose(eta_beta, 1.0)
    diag = np.abs(MOVES).sum(axis=1) == 2
    np.testing.assert_allclose(static[:, ~diag], 1.0)
    np.testing.assert_allclose(static[:, diag], (1 / np.sqrt(2)) ** 3)
    goal_eta, goal_static = heuristic_field(rules, (5, 5), (4, 4), "goal")
    np.testing.assert_allclose(goal_static, 1.0)
    assert goal_eta.max() == pytest.approx(1.0) and goal_eta.min() < 0.01
    for variant in VARIANTS:
        assert ACOOnline(variant=variant).heuristic == "step"
    open_grid = np.zeros((9, 9), dtype=bool)
    runs = {
        mode: run_colony(
            open_grid,
            (0, 0),
            (8, 8),
            rules,
            ants=10,
            iterations=5,
            rng=np.random.default_rng(0),
            heuristic=mode,
        )  # fmt: skip
        for mode in ("step", "goal")
    }
    assert runs["step"] == run_colony(open_grid, (0, 0), (8, 8), rules, ants=10, iterations=5,
                                      rng=np.random.default_rng(0))  # fmt: skip
    assert runs["step"].ant_steps != runs["goal"].ant_steps


def test_supplement_parameters() -> None:
    from imipath.search.colony_rules import RULES

    for variant in ("as", "eas", "mmas"):
        rules = RULES[variant]
        assert (rules.alpha, rules.beta, rules.q, rules.rho) == (0.1, 3.0, 20.0, None)
    mmas2020 = RULES["mmas2020"]
    assert (mmas2020.alpha, mmas2020.beta, mmas2020.q, mmas2020.rho) == (0.1, 3.0, 20.0, 0.1)
    pfaco = RULES["pfaco"]  # the authors' expertACO.py
    assert (pfaco.alpha, pfaco.beta, pfaco.q, pfaco.rho, pfaco.elite) == (1.0, 3.0, 2.0, 0.2, 25)
    ihmaco = RULES["ihmaco"]
    assert (ihmaco.alpha, ihmaco.beta, ihmaco.q, ihmaco.rho, ihmaco.rho_end) == (
        1.0, 7.0, 2.5, 0.1, 0.4)  # fmt: skip


def test_rho_is_drawn_once_per_episode(monkeypatch: pytest.MonkeyPatch) -> None:
    import imipath.planners.aco.planners as module

    used: list[float | None] = []
    real = module.run_colony

    def spy(*args, **kwargs):  # type: ignore[no-untyped-def]
        used.append(args[3].rho)
        return real(*args, **kwargs)

    monkeypatch.setattr(module, "run_colony", spy)
    planner = make_planner("as_light", fov=7)
    first = planner.plan(MAZE, (0, 0), (9, 9), rng=np.random.default_rng(11))
    assert first.replans > 3 and len(used) >= 3 and len(set(used)) == 1
    assert used[0] == first.info["rho"] and 0.1 <= first.info["rho"] < 0.4
    again = planner.plan(MAZE, (0, 0), (9, 9), rng=np.random.default_rng(11))
    assert (again.path, again.info["rho"]) == (first.path, first.info["rho"])
    rhos = {
        planner.plan(MAZE, (0, 0), (9, 9), rng=np.random.default_rng(seed)).info["rho"]
        for seed in range(8)
    }
    assert len(rhos) == 8 and all(0.1 <= r < 0.4 for r in rhos)
    fixed = make_planner("as_light", fov=7, rho=0.25).plan(
        MAZE, (0, 0), (9, 9), rng=np.random.default_rng(11)
    )
    assert fixed.info["rho"] == 0.25
    assert make_planner("pfaco_light").plan(MAZE, (0, 0), (9, 9)).info["rho"] == 0.2
    for bad in (0.0, 1.0, "x"):
        with pytest.raises(ConfigError, match="rho"):
            make_planner("as", rho=bad)


def test_deposits_per_iteration() -> None:
    grid = np.zeros((1, 2), dtype=bool)  # every ant reaches the goal in one step
    ants, iterations = 3, 4
    want = {"as": ants, "eas": ants + 1, "mmas": 1, "mmas2020": 1, "ihmaco": ants,
            "pfaco": ants + 50}  # fmt: skip
    for variant, per_iteration in want.items():
        res = run_colony(grid, (0, 0), (0, 1), variant_rules(variant), ants=ants,
                         iterations=iterations, rng=np.random.default_rng(0))  # fmt: skip
        assert res.deposits == iterations * per_iteration, variant


def test_pfaco_elite_list_keeps_the_best_paths() -> None:
    from imipath.search.colony import _elite_insert

    n = 6
    paths = np.zeros((3, n), dtype=np.int64)
    lengths = np.zeros(3, dtype=np.int64)
    cost = np.full(3, np.inf)
    score = np.full(3, np.inf)
    used = 0
    for c in (5.0, 5.0, 7.0, 4.0, 9.0, 3.0):
        best = np.arange(n, dtype=np.int64) + int(c)
        used = _elite_insert(paths, lengths, cost, score, used, best, 3, c, 1)
    assert used == 3
    assert sorted(cost.tolist()) == [3.0, 4.0, 5.0]  # a full list drops its longest entry
    np.testing.assert_allclose(score, cost + 1)
    k = int(np.argmin(cost))
    assert paths[k, :3].tolist() == [3, 4, 5] and lengths[k] == 3


def test_window_prior_separates_hybrid_v1_and_v2() -> None:
    v2 = _episode(TowardGoalPrior(fov=7), "v2")
    v1 = _episode(TowardGoalPrior(fov=7), "v1")
    assert v1.solved and v2.solved
    assert (v1.path, v1.explored) != (v2.path, v2.explored)
    plain = _episode(None, "none")
    for fusion in ("v2", "v1"):
        uniform = _episode(UniformPrior(ObservationEncoder(fov=7)), fusion)
        assert (uniform.path, uniform.explored) == (plain.path, plain.explored)
    assert ACOOnline().prior_radius is None  # the paper's rule by default


def test_window_observations_equal_the_encoder() -> None:
    from imipath.planners.aco.fusion import window_observations

    for pos, traj in (((2, 2), ((0, 0), (1, 0), (2, 1), (2, 2))), ((4, 4), ((4, 4),))):
        ctx = _context(pos, traj)
        cells = np.argwhere(ctx.reachable)
        for projection in ("polar", "clamp"):
            encoder = ObservationEncoder(fov=7, gamma=0.8, projection=projection)
            obs = window_observations(ctx, encoder, cells)
            for b, (i, j) in enumerate(cells):
                cell = ctx.to_map((int(i), int(j)))
                hist = traj if cell == pos else traj + (cell,)
                want = encoder.encode(ctx.knowledge.window_at(cell), cell, ctx.start, ctx.goal,
                                      hist)  # fmt: skip
                np.testing.assert_array_equal(obs[b], want)


def test_like_for_like_default_escape() -> None:
    from imipath.planners.aco.planners import SHARED_ESCAPE
    from imipath.planners.engine.recovery import SeenRecovery

    assert SHARED_ESCAPE == "seen"
    for variant in VARIANTS:
        for light in ("", "_light"):
            plain = make_planner(f"{variant}{light}")
            fused = make_planner(f"imipath_{variant}{light}")
            assert isinstance(plain, ACOOnline) and isinstance(fused, ACOOnline)
            lp, lf = plain.make_local(), fused.make_local()
            assert lp.escape == lf.escape == SHARED_ESCAPE
            assert isinstance(lp.recovery, SeenRecovery) and isinstance(lf.recovery, SeenRecovery)
    prior = make_planner("imipath_pfaco", escape="prior")
    assert isinstance(prior, ACOOnline) and prior.make_local().escape == "prior"
    assert prior.make_local().recovery is None
    assert make_planner("pfaco", escape="unvisited").make_local().recovery is None  # type: ignore[attr-defined]


WALL = np.zeros((25, 25), dtype=bool)
WALL[3:22, 12] = True  # wider than the 11x11 view, across the goal direction


@pytest.mark.parametrize("variant", ["as_light", "pfaco_light", "imipath_pfaco_light"])
def test_the_seen_recovery_walks_a_colony_around_a_wall_wider_than_the_view(variant: str) -> None:
    start, goal = (12, 2), (12, 22)
    planner = (
        make_planner(variant, model="uniform") if "imipath" in variant else make_planner(variant)
    )
    res = planner.plan(WALL, start, goal, rng=np.random.default_rng(3))
    assert res.solved
    check_path(WALL, res.path, start, goal)
    optimum = make_planner("astar_global").plan(WALL, start, goal).length
    assert res.length < 1.45 * optimum  # A*_Local: 1.18; a wander: 2x and more
    literal = make_planner(variant.replace("imipath_", ""), escape="none")
    assert not literal.plan(WALL, start, goal, rng=np.random.default_rng(3)).solved


def test_an_active_recovery_runs_no_colony(monkeypatch: pytest.MonkeyPatch) -> None:
    from imipath.planners.aco import planners

    colonies = []
    real = planners.run_colony
    monkeypatch.setattr(planners, "run_colony", lambda *a, **k: colonies.append(1) or real(*a, **k))
    start, goal = (12, 2), (12, 22)
    local = ACOOnline(budget="light", fusion="v2", model=TowardGoalPrior()).make_local()
    res = run_episode(WALL, start, goal, local, rng=np.random.default_rng(0), name="x")
    assert res.solved and local.recovery is not None and local.recovery.entries >= 1
    assert 0 < len(colonies) < res.steps  # the recovery's steps run no colony
