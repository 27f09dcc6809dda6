"""Fine-tune the decision prior on the states ImiPath_A*_Local's searches ask about (DAgger).

The prior is asked about hypothetical nodes (cells off the expert's path, histories that are
tree paths, belief windows), not the expert's trajectory states it was trained on. Each round:

1. run ``--planner`` (an ``imipath_astar_local`` spec) with the current network on ``--maps``
   training maps (``GENERATED_FAMILIES[i % 10]``, size ``--size``, seed tag 7_000_010 plus the
   round: neither the validation maps of ``benchmarks/`` nor a suite's) and record every state its
   searches send to the network (``benchmarks/prior_agreement.Probe``);
2. label each with the soft target of ``imipath generate``: uniform over the moves that keep a
   shortest path on the TRUE map (the oracle's phi);
3. aggregate with earlier rounds and train ``--epochs`` epochs (soft cross-entropy, AdamW).

Writes ``--out`` (a ``.safetensors`` checkpoint, usable as ``@model=PATH``). Not committed.

Usage (from the repository root; a few minutes on a loaded 2-core machine)::

    OMP_NUM_THREADS=1 nice -n 10 python scripts/search_dagger.py \\
        --out runs/search_dagger.safetensors [--planner SPEC] [--rounds 2] [--maps 60] [--epochs 3]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import torch

from imipath.evaluation.suites import GENERATED_FAMILIES
from imipath.grid.sampling import generate_instance
from imipath.model.registry import find_model
from imipath.model.stapnet.checkpoint import CheckpointMeta, load_model, save_model
from imipath.model.stapnet.prior import NetworkPrior
from imipath.planners import make_planner
from imipath.planners.imipath_astar import ImiPathAStarLocal
from imipath.search.dijkstra import distance_field, optimal_moves
from imipath.training.validate import soft_cross_entropy

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from prior_agreement import Probe  # noqa: E402

TRAIN_TAG = 7_000_010
"""Seed tag of the training maps (validation uses 7_000_000, the suites 0xE7A1)."""

OPTIONS = ("rho", "mu", "eps", "fusion", "escape", "recovery_prior", "local_goal", "accumulate")


def collect(
    planner: ImiPathAStarLocal, prior: NetworkPrior, n: int, size: int, tag: int
) -> tuple[np.ndarray, np.ndarray]:
    """``(N, 4, W, W)`` states the searches asked about on ``n`` maps, ``(N, 8)`` soft targets."""
    obs, pis = [], []
    opts = {k: getattr(planner, k) for k in OPTIONS}
    for i in range(n):
        rng = np.random.default_rng(np.random.SeedSequence([tag, size], spawn_key=(i,)))
        fam = GENERATED_FAMILIES[i % len(GENERATED_FAMILIES)]
        x = generate_instance(fam, size, rng=rng, min_distance=size / 3)
        probe = Probe(prior, **opts)
        planner.run_local(probe, x.grid, x.start, x.goal)
        field = distance_field(x.grid, x.goal)
        w = planner.fov
        for key, (cell, _) in probe.cells.items():
            if field[cell] == 0 or not np.isfinite(field[cell]):
                continue
            ok = optimal_moves(x.grid, field, cell).astype(np.float32)
            obs.append(np.frombuffer(key, dtype=np.float32).reshape(4, w, w))
            pis.append(ok / ok.sum())
    return np.stack(obs), np.stack(pis)


def train(model: torch.nn.Module, obs: np.ndarray, pi: np.ndarray, epochs: int, lr: float) -> float:
    """``epochs`` epochs of soft cross-entropy; the last epoch's mean loss."""
    opt = torch.optim.AdamW(model.parameters(), lr=lr, weight_decay=1e-4)
    gen = torch.Generator().manual_seed(0)
    x, y = torch.from_numpy(obs), torch.from_numpy(pi)
    loss_sum = 0.0
    for _ in range(epochs):
        model.train()
        order = torch.randperm(len(x), generator=gen)
        loss_sum = 0.0
        for s in range(0, len(x), 256):
            idx = order[s : s + 256]
            loss = soft_cross_entropy(model(x[idx]), y[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
            loss_sum += float(loss.detach()) * len(idx)
    model.eval()
    return loss_sum / len(x)


def main() -> None:
    """Parse the arguments, run the rounds, write the checkpoint."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--model", default="default")
    parser.add_argument(
        "--planner",
        default="imipath_astar_local@accumulate=true@local_goal=exit@recovery_prior=true",
    )
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--maps", type=int, default=60)
    parser.add_argument("--size", type=int, default=30)
    parser.add_argument("--epochs", type=int, default=3)
    parser.add_argument("--lr", type=float, default=3e-4)
    args = parser.parse_args()
    torch.set_num_threads(1)
    model, meta = load_model(find_model(args.model, suffixes=(".safetensors",)))
    planner = make_planner(args.planner)
    assert isinstance(planner, ImiPathAStarLocal)
    all_obs: list[np.ndarray] = []
    all_pi: list[np.ndarray] = []
    for r in range(args.rounds):
        t0 = time.perf_counter()
        prior = NetworkPrior.from_model(model, meta.encoding, backend="torch")
        obs, pi = collect(planner, prior, args.maps, args.size, TRAIN_TAG + r)
        all_obs.append(obs)
        all_pi.append(pi)
        x, y = np.concatenate(all_obs), np.concatenate(all_pi)
        with torch.no_grad():
            top = model(torch.from_numpy(obs)).argmax(dim=1).numpy()
        agree = float((pi[np.arange(len(pi)), top] > 0).mean())
        loss = train(model, x, y, args.epochs, args.lr)
        print(
            f"round {r}: {len(obs)} new states (top move optimal before training: {agree:.3f}), "
            f"{len(x)} in all, loss {loss:.4f}, {time.perf_counter() - t0:.0f} s",
            flush=True,
        )
    training = {"search_dagger": vars(args) | {"out": str(args.out)}, "base": dict(meta.training)}
    save_model(args.out, model, CheckpointMeta(encoding=meta.encoding, training=training))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
