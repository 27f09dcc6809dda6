"""Inference speed of STAPNet on one CPU thread: single-observation latency and batched throughput.

Run from the repository root::

    python benchmarks/inference_speed.py            # default and paper configs, every backend
    python benchmarks/inference_speed.py --quick    # fewer repetitions

Prints a Markdown table: parameters, FLOPs per 11x11 observation (FlopCounterMode, a
multiply-add = 2 FLOPs), the median latency of ``PolicyNet.predict_one`` and the throughput of
``PolicyNet.predict_proba`` at batch 256, per config and backend. The weights are random: speed
does not depend on them.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

from requires import require

require("train")

import numpy as np  # noqa: E402
import torch  # noqa: E402

from imipath.model import (  # noqa: E402
    PolicyNet,
    build_model,
    count_flops,
    count_parameters,
    named_config,
    onnx_available,
)


def _observations(n: int, fov: int, rng: np.random.Generator) -> np.ndarray:
    obs = np.zeros((n, 4, fov, fov), dtype=np.float32)
    obs[:, 1] = rng.random((n, fov, fov)) < 0.2
    obs[:, 0, 0, 0] = 1.0
    obs[:, 2, -1, -1] = 1.0
    obs[:, 3] = rng.random((n, fov, fov)) * (rng.random((n, fov, fov)) < 0.1)
    return obs


def latency_ms(net: PolicyNet, obs: np.ndarray, repeats: int) -> float:
    """Median wall time of one ``predict_one`` call, in milliseconds."""
    for i in range(min(200, repeats)):
        net.predict_one(obs[i % len(obs)])
    times = []
    for i in range(repeats):
        one = obs[i % len(obs)]
        t0 = time.perf_counter()
        net.predict_one(one)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def throughput(net: PolicyNet, obs: np.ndarray, seconds: float) -> float:
    """Observations per second of ``predict_proba`` on batches of ``len(obs)``."""
    net.predict_proba(obs)
    rates = []
    t_end = time.perf_counter() + seconds
    while time.perf_counter() < t_end or len(rates) < 3:
        t0 = time.perf_counter()
        net.predict_proba(obs)
        rates.append(len(obs) / (time.perf_counter() - t0))
    return statistics.median(rates)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--configs", nargs="+", default=["default", "paper"])
    parser.add_argument("--backends", nargs="+", default=["torch", "jit", "onnx"])
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = parser.parse_args()
    torch.set_num_threads(1)
    repeats, seconds = (300, 0.5) if args.quick else (2000, 2.0)
    rng = np.random.default_rng(0)
    print(f"CPU: {platform.processor() or platform.machine()}, torch {torch.__version__}, 1 thread")
    print()
    print(
        "| config | backend | params | MFLOPs/obs | latency, 1 obs (ms, median) "
        f"| throughput, batch {args.batch} (obs/s) |"
    )
    print("|---|---|---:|---:|---:|---:|")
    for name in args.configs:
        config = named_config(name)
        torch.manual_seed(0)
        model = build_model("stapnet", config).eval()
        params, flops = count_parameters(model), count_flops(model)
        obs = _observations(args.batch, config.fov, rng)
        for backend in args.backends:
            if backend == "onnx" and not onnx_available():
                continue
            net = PolicyNet(model, backend=backend, num_threads=1)
            lat = latency_ms(net, obs, repeats)
            thr = throughput(net, obs, seconds)
            print(
                f"| {name} | {backend} | {params:,} | {flops / 1e6:.2f} | {lat:.3f} | {thr:,.0f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
