"""A map family, a suite of it and a model config, added from outside the package.

Usage: ``python examples/extending/more_components.py OUT_DIR``.
"""

import sys

import numpy as np

from imipath.evaluation.builders import make_suite
from imipath.evaluation.report import Summary
from imipath.evaluation.runner import run_bench
from imipath.evaluation.suites import SUITES, Suite, SuiteInstance, SuiteSpec
from imipath.grid.generators import FAMILIES, as_shape
from imipath.grid.sampling import generate_instance
from imipath.model.stapnet.config import MODEL_CONFIGS, preset


def corridors(
    shape: int | tuple[int, int], *, rng: np.random.Generator, walls: int = 3
) -> np.ndarray:
    """Vertical walls, each with one door at a random height: ``(H, W)`` bool, True = blocked."""
    h, w = as_shape(shape)
    grid = np.zeros((h, w), dtype=bool)
    for col in np.linspace(2, w - 3, walls).astype(int):
        grid[:, col] = True
        grid[rng.integers(h), col] = False
    return grid


def corridor_suite(spec: SuiteSpec, data_dir: object) -> Suite:
    """Ten instances of ``corridors``, each drawn from the suite's own seed for that index."""
    instances = []
    for i in range(10):
        draw, seed = spec.instance_seeds(i)
        rng = np.random.default_rng(draw)
        inst = generate_instance("corridors", spec.size, rng=rng, min_distance=spec.min_distance)
        instances.append(SuiteInstance(index=i, grid=inst.grid, start=inst.start, goal=inst.goal,
                                       seed=seed, family="corridors"))  # fmt: skip
    return make_suite(spec, instances, {"family": "corridors"})


def main(out: str) -> Summary:
    """Register the components, then bench A*_Local against A*_Global on the new suite."""
    FAMILIES.register("corridors", corridors)
    build = "more_components:corridor_suite"  # called as corridor_suite(spec, data_dir)
    spec = SuiteSpec(name="corridors20", index=1000, kind="custom", size=20, min_distance=8.0,
                     builder=build, description="10 corridor maps")  # fmt: skip
    SUITES.register("corridors20", lambda: spec, description=spec.description)
    MODEL_CONFIGS.register("tiny", preset({"d_model": 16, "heads": 2, "layers": 1}))
    return run_bench("corridors20", ["astar_global", "astar_local"], out, reference="astar_global")


if __name__ == "__main__":
    print(main(sys.argv[1]).to_markdown(), end="")
