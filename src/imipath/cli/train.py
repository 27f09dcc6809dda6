"""train STAPNet on a demonstration dataset (optionally with DAgger)

Train a decision prior on the dataset in --data (made by imipath generate) and write the run folder
--out: config.json, model.safetensors (the trained model), state.safetensors (for resuming),
metrics.json and dagger/. Options come from the defaults, then --config FILE.json, then the flags.
Rerunning the same command resumes an interrupted run.
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

from imipath.cli.options import PATH, add_progress_option, require_options, show_progress
from imipath.errors import ConfigError

# Flags that map one-to-one onto TrainConfig fields (flag name = field name with dashes).
_FLAGS: tuple[str, ...] = (
    "arch",
    "model_config",
    "lr",
    "weight_decay",
    "batch_size",
    "epochs",
    "patience",
    "stop_metric",
    "target",
    "val_fraction",
    "lr_schedule",
    "lr_min_ratio",
    "max_train_samples",
    "time_budget_s",
    "val_rollouts",
    "seed",
    "num_threads",
    "dagger_rounds",
    "dagger_episodes",
    "dagger_epochs",
    "dagger_max_steps_factor",
    "dagger_lr_ratio",
    "dagger_demo_fraction",
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``imipath train``; its help and description are the module docstring."""
    from imipath.options import field_help
    from imipath.training.config import TrainConfig

    defaults = TrainConfig()
    docs = {k: v.replace("%", "%%") for k, v in field_help(TrainConfig).items()}
    p.add_argument(
        "--data", type=PATH, metavar="DIR", help="dataset folder (imipath generate --out)"
    )
    p.add_argument("--out", type=PATH, metavar="RUN", help="run folder")
    p.add_argument(
        "--config", type=PATH, metavar="FILE.json", help="JSON object of training options"
    )
    for name in _FLAGS:
        default = getattr(defaults, name)
        kind = type(default)
        p.add_argument(
            "--" + name.replace("_", "-"),
            type=kind,
            default=None,
            help=f"{docs[name]} (default {default})",
        )
    p.add_argument(
        "--augment",
        action=argparse.BooleanOptionalAction,
        default=None,
        help=f"{docs['augment']} (default {'on' if defaults.augment else 'off'})",
    )
    p.add_argument(
        "--soft-any-expert",
        action="store_true",
        default=None,
        help=docs["soft_any_expert"] + " (opt-in; default off)",
    )
    p.add_argument(
        "--model-overrides",
        metavar="JSON",
        default=None,
        help=docs["model_overrides"],
    )
    p.add_argument(
        "--dagger-sizes",
        metavar="LOW:HIGH",
        default=None,
        help=f"{docs['dagger_sizes']} (default {defaults.dagger_sizes[0]}:"
        f"{defaults.dagger_sizes[1]})",
    )
    p.add_argument("--restart", action="store_true", help="discard an earlier run in --out")
    add_progress_option(p, "s")
    p.add_argument(
        "--print-config", action="store_true", help="print the resolved config as JSON and exit"
    )


def resolve_config(args: argparse.Namespace) -> Any:
    """Defaults, then ``--config``, then the flags given: the :class:`TrainConfig` to run."""
    from imipath.cli.generate import parse_sizes
    from imipath.training.config import TrainConfig

    config = TrainConfig.from_json(args.config) if args.config else TrainConfig()
    changes: dict[str, Any] = {
        name: getattr(args, name) for name in _FLAGS if getattr(args, name) is not None
    }
    if args.augment is not None:
        changes["augment"] = args.augment
    if args.soft_any_expert is not None:
        changes["soft_any_expert"] = args.soft_any_expert
    if args.model_overrides is not None:
        try:
            changes["model_overrides"] = json.loads(args.model_overrides)
        except ValueError as exc:
            raise ConfigError(f"--model-overrides must be a JSON object: {exc}") from None
    if args.dagger_sizes is not None:
        try:
            changes["dagger_sizes"] = parse_sizes(args.dagger_sizes)
        except argparse.ArgumentTypeError as exc:
            raise ConfigError(str(exc)) from None
    return config.replace(**changes) if changes else config


def run(args: argparse.Namespace) -> int:
    """Run ``imipath train`` on the parsed ``args``; return the exit code."""
    from imipath.cli.exit_codes import EXIT_OK
    from imipath.planners.stapnet import learner_episode
    from imipath.training.trainer import train

    config = resolve_config(args)
    if args.print_config:
        print(json.dumps(config.to_dict(), indent=1, sort_keys=True))
        return EXIT_OK
    require_options(args, "train", ("data", "out"))
    t0 = time.perf_counter()

    def report(m: Any) -> None:
        print(
            f"stage {m.stage} epoch {m.epoch + 1}: train loss {m.train_loss:.4f}  "
            f"val loss {m.val_loss:.4f}  val acc {m.val_accuracy:.4f}  "
            f"top1 {m.val_top1:.4f}  ({m.seconds:.0f} s)",
            flush=True,
        )

    result = train(
        args.data,
        args.out,
        config,
        resume=not args.restart,
        progress=show_progress(args),
        on_epoch=report,
        episode=learner_episode,
    )
    m = result.metrics
    for d in m.get("dagger", []):
        print(
            f"dagger round {d['round']}: {d['samples']} samples from {d['episodes']} rollouts, "
            f"learner solved {d['solved']} ({d['seconds']:.0f} s)"
        )
    sr = m.get("rollout_sr")
    print(
        f"model: {result.model_path}  val acc {m.get('val_accuracy', float('nan')):.4f}  "
        f"top1 {m.get('val_top1', float('nan')):.4f}"
        + (
            f"  closed-loop SR on {m['rollouts']} val maps {100 * sr:.1f}%"
            if sr is not None
            else ""
        )
        + f"  ({time.perf_counter() - t0:.0f} s)"
    )
    return EXIT_OK
