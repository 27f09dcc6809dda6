"""Arguments shared by several subcommands: cells, maps, planner options, required options."""

from __future__ import annotations

import argparse
import contextlib
import logging
import sys
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from imipath.errors import ConfigError
from imipath.grid.core import Cell
from imipath.observe.window import FOV_MAX
from imipath.options import INT_MAX, short_repr

logger = logging.getLogger(__name__)


def int_in(low: int, high: int | None = None) -> Callable[[str], int]:
    """An argparse ``type=`` that reads an integer in ``low..high`` (no upper bound when None)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected an integer, got {short_repr(text)}"
            ) from None
        if value < low or (high is not None and value > high):
            allowed = f"{low}..{high}" if high is not None else f"at least {low}"
            raise argparse.ArgumentTypeError(f"must be {allowed}, got {short_repr(value)}")
        return value

    return parse


SEED = int_in(0)
"""``type=`` of every ``--seed``: numpy seeds are non-negative integers."""

POSITIVE = int_in(1)
"""``type=`` of counts such as ``--workers`` and ``--limit``."""


def path_arg(text: str) -> str:
    """An argparse ``type=`` of every file and folder option: an empty name (which would mean
    the current folder) is refused."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty path names no file or folder")
    return text


PATH = path_arg
"""``type=`` of every ``--out``, ``--publish``, ``--plot``, ``--animate``, ``--data``..."""


def split_names(text: str, option: str) -> list[str]:
    """The names of a comma-separated list (``A,B,...``), white space stripped.

    Raises:
        ConfigError: the list is empty or one of its names is (``a,,b``, ``''``).
    """
    names = [name.strip() for name in text.split(",")]
    if not all(names):
        raise ConfigError(
            f"{option} {short_repr(text)}: an empty name in the list; give NAME,NAME,... "
            "with no empty item"
        )
    return names


def parse_cell(text: str) -> Cell:
    """Parse ``"R,C"`` into a ``(row, col)`` cell (argparse ``type=``)."""
    parts = text.replace(" ", "").split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        return int(parts[0]), int(parts[1])
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected ROW,COL (two integers, e.g. 3,7), got {text!r}"
        ) from None


def add_map_options(parser: argparse.ArgumentParser, *, required: bool = True) -> None:
    """``--map``, ``--format`` and the reader options of :func:`imipath.grid.formats.load_map`."""
    from imipath.grid.formats import FORMATS, map_help

    parser.add_argument(
        "--map",
        required=required,
        metavar="PATH",
        help=f"map file, its format told by the extension (and content): {map_help()}",
    )
    parser.add_argument(
        "--format",
        choices=list(FORMATS),
        default=None,
        help="the map's format where the extension is ambiguous (.txt, .npz); default: detected",
    )
    parser.add_argument(
        "--split",
        default="test",
        choices=("train", "validation", "test"),
        help="split of an MP dataset .npz (default: test)",
    )
    parser.add_argument("--index", type=int, default=0, help="map index inside an .npz split")
    parser.add_argument(
        "--threshold",
        type=int,
        default=128,
        help="PNG grey level from which a pixel is free",
    )


def load_map_arg(args: argparse.Namespace, path: str | None = None) -> np.ndarray:
    """Load the map named by ``--map`` (or ``path``) with the reader options."""
    from imipath.grid.formats import load_map

    return load_map(
        path if path is not None else args.map,
        format=args.format,
        split=args.split,
        index=args.index,
        threshold=args.threshold,
    )


def add_planner_options(parser: argparse.ArgumentParser, *, default: str | None = None) -> None:
    """``--planner`` and the options every planner may take."""
    parser.add_argument(
        "--planner",
        required=default is None,
        default=default,
        metavar="NAME",
        help="planner name (see `imipath plan --list-planners`)"
        + (f"; default {default}" if default else ""),
    )
    add_online_options(parser)
    parser.add_argument(
        "--corner-cutting",
        action="store_true",
        help="allow diagonal moves past one blocked corner (default: never cut corners)",
    )
    add_connectivity_option(parser)
    parser.add_argument("--seed", type=SEED, default=0, help="seed of stochastic planners")


def add_connectivity_option(parser: argparse.ArgumentParser) -> None:
    """``--connectivity 4|8``: the world's moves (default: each planner's own, 8)."""
    parser.add_argument(
        "--connectivity",
        type=int,
        choices=(4, 8),
        default=None,
        help="the world's moves: 8 (default) or 4 (straight moves only, POGEMA's world; "
        "planners with an 8-move prior refuse it)",
    )


def add_online_options(parser: argparse.ArgumentParser) -> None:
    """``--fov``, ``--memory``, ``--max-steps`` and ``--model``: the online and learned planners'.

    Each defaults to ``None``, which leaves the planner's own default in place.
    """
    parser.add_argument(
        "--fov",
        type=int_in(3, FOV_MAX),
        default=None,
        help=f"view width W of online planners (odd, 3..{FOV_MAX}; default 11)",
    )
    parser.add_argument(
        "--memory",
        choices=("none", "seen"),
        default=None,
        help="what an online agent remembers: none (paper) or seen (belief map); "
        "default: each planner's own",
    )
    parser.add_argument(
        "--max-steps",
        type=int_in(0, INT_MAX),
        default=None,
        help="step budget of online planners (default H*W)",
    )
    parser.add_argument("--model", metavar="NAME|PATH", default=None, help=model_help())


def model_help() -> str:
    """Help of every ``--model``: the shipped models per kind of planner, and the model files."""
    from imipath.model.registry import shipped_models
    from imipath.prior.registry import KINDS

    kinds = "; ".join(
        f"{kind.planners}: {', '.join(shipped_models(key)) or 'none installed'}, {kind.builtin} "
        f"(default: {kind.default})"
        for key, kind in KINDS.items()
    )
    return (
        f"decision prior of learned planners, by planner: {kinds}; uniform is the prior-free "
        "twin (phi = 1/8 for a move prior, P(blocked) = 0 for the occupancy rule); or a "
        "model file: .onnx, or .safetensors with imipath[train]"
    )


def add_progress_option(parser: argparse.ArgumentParser, what: str = "") -> None:
    """``--no-progress``: hide the progress bars (``what``: of what, in the help)."""
    parser.add_argument(
        "--no-progress",
        action="store_true",
        help=f"hide the progress bar{what} (drawn on stderr otherwise, terminal or not)",
    )


def show_progress(args: argparse.Namespace) -> bool:
    """The progress policy of every command (docs/conventions.md#progress-and-resume): a bar on
    stderr unless ``--no-progress``, whether stderr is a terminal, a pipe or a log file."""
    return not args.no_progress


def resume_note(where: str, kept: int, to_run: int) -> None:
    """What a resumed run keeps and runs, one line on stderr (``where``: the run, for the line)."""
    print(f"{where}: kept {kept} rows, running {to_run}", file=sys.stderr, flush=True)


def frame_progress(args: argparse.Namespace) -> Callable[[int, int], None] | None:
    """A ``progress(done, total)`` that draws the frames of an animation as a bar on stderr;
    ``None`` where :func:`show_progress` says no."""
    if not show_progress(args):
        return None
    from tqdm import tqdm

    bars: list[Any] = []

    def update(done: int, total: int) -> None:
        if not bars:
            bars.append(tqdm(total=total, desc="frames", unit="frame", file=sys.stderr))
        bars[0].update(done - bars[0].n)
        if done >= total:
            bars[0].close()

    return update


LONG_EPISODE_CELLS = 128 * 128
"""Maps of at least this many cells get a progress bar over their episode's moves."""


def step_progress(
    args: argparse.Namespace, grid: np.ndarray, goal: Cell
) -> contextlib.AbstractContextManager[None]:
    """A block in which an online episode on a large map draws its moves as a bar on stderr,
    with the octile distance left to the goal; a no-op on small maps and where
    :func:`show_progress` says no."""
    if not show_progress(args) or grid.size < LONG_EPISODE_CELLS:
        return contextlib.nullcontext()
    from tqdm import tqdm

    from imipath.grid.moves import octile
    from imipath.planners.engine.online import observing_steps

    @contextlib.contextmanager
    def bar() -> Iterator[None]:
        with tqdm(desc="episode", unit=" moves", file=sys.stderr, mininterval=0.5) as moves:

            def observe(steps: int, cell: Cell) -> None:
                moves.set_postfix_str(f"{octile(cell, goal):.0f} to the goal", refresh=False)
                moves.update(steps - moves.n)

            with observing_steps(observe):
                yield

    return bar()


def require_options(
    args: argparse.Namespace, command: str, names: tuple[str, ...], hint: str = ""
) -> None:
    """Reject a run that lacks options it needs (those argparse cannot mark required).

    Args:
        args: the parsed command line.
        command: the subcommand, as the message names it.
        names: option destinations, e.g. ``("out", "samples")`` for ``--out`` and ``--samples``.
        hint: appended to the message, e.g. ``" (or --list to see the suites)"``.

    Raises:
        ConfigError: naming every missing option.
    """
    missing = [n for n in names if getattr(args, n) is None]
    if missing:
        options = ", ".join("--" + n.replace("_", "-") for n in missing)
        raise ConfigError(f"{command} needs {options}{hint}")


def planner_options(args: argparse.Namespace) -> dict[str, Any]:
    """The planner options given on the command line (``None`` where not given)."""
    return {
        "fov": args.fov,
        "memory": args.memory,
        "max_steps": args.max_steps,
        "model": getattr(args, "model", None),
        "connectivity": getattr(args, "connectivity", None),
        "corner_cutting": True if getattr(args, "corner_cutting", False) else None,
    }


def add_executor_options(parser: argparse.ArgumentParser) -> None:
    """``--executor`` and ``--ray-address``: where the work units run (see imipath.parallel)."""
    parser.add_argument(
        "--executor",
        choices=("local", "ray"),
        default="local",
        help="local: a process pool on this machine (default); ray: Ray actors, on a local Ray "
        'runtime or the cluster of --ray-address (pip install "imipath[ray]")',
    )
    parser.add_argument(
        "--ray-address",
        metavar="ADDR",
        default=None,
        help="Ray cluster to join (auto, or ray://HOST:10001); default: start a local Ray",
    )


def executor_arg(args: argparse.Namespace) -> Any:
    """The :class:`imipath.parallel.Executor` the command line asks for."""
    from imipath.parallel import Executor

    return Executor(kind=args.executor, address=args.ray_address)
