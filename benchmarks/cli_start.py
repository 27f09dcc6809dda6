"""Start time of the ``imipath`` command: ``--help`` and one ``plan`` with the shipped prior.

Run from the repository root::

    python benchmarks/cli_start.py                      # this tree, 5 runs each
    python benchmarks/cli_start.py --src OTHER/src -n 9 # another checkout, for a before/after

Each run is a fresh process (the ``imipath`` script on ``PATH``, with ``PYTHONPATH`` set to the
chosen ``src``); prints the median wall and CPU (user + system) seconds per command, and the heavy
packages each command imports (from ``python -X importtime``).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PLAN = [
    "plan",
    "--map",
    "examples/maps/bugtrap_forest_32.txt",
    "--start",
    "6,23",
    "--goal",
    "28,5",
    "--planner",
    "imipath_astar_local",
]
COMMANDS = {"imipath --help": ["--help"], "imipath plan (imipath_astar_local)": PLAN}
HEAVY = ("torch", "matplotlib", "onnxruntime", "scipy", "numba")


def _run(args: list[str], env: dict[str, str]) -> tuple[float, float]:
    """Wall and CPU seconds of one run of ``imipath ARGS``."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        ["imipath", *args], cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"imipath {' '.join(args)} failed")
    return wall, usage.ru_utime + usage.ru_stime


def _heavy_imports(args: list[str], env: dict[str, str]) -> list[str]:
    """The packages of :data:`HEAVY` that ``imipath ARGS`` imports."""
    code = "import sys; from imipath.cli.main import main; sys.exit(main(sys.argv[1:]))"
    out = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", code, *args],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    names = {line.rsplit("|", 1)[-1].strip() for line in out.stderr.splitlines()}
    return [name for name in HEAVY if name in names]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--src", type=Path, default=ROOT / "src", help="the src/ to measure")
    parser.add_argument("-n", type=int, default=5, help="runs per command (median)")
    args = parser.parse_args()
    env = dict(os.environ, PYTHONPATH=str(args.src.resolve()))
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"src {args.src}; load average {load}")
    print("| command | wall (s) | CPU (s) | imports |")
    print("|---|---|---|---|")
    for name, cmd in COMMANDS.items():
        runs = [_run(cmd, env) for _ in range(args.n)]
        wall = statistics.median(r[0] for r in runs)
        cpu = statistics.median(r[1] for r in runs)
        heavy = ", ".join(_heavy_imports(cmd, env)) or "none of " + "/".join(HEAVY)
        print(f"| `{name}` | {wall:.2f} | {cpu:.2f} | {heavy} |")


if __name__ == "__main__":
    main()
