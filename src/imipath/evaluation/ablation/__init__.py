"""Ablations of the decision prior (the paper's Fig. 4, its supplement's Fig. 1 and Table I):
data scale, network architecture and expert quality, as win-ratio curves over training epochs.

Win ratio (WR) of a policy on ``N`` fixed validation instances (the first ``N`` queries drawn from
the validation seed stream of the training maps, never a test suite): an instance is a *win*
when the policy's closed-loop rollout reaches the goal and the reference fails, or both reach it
and the policy's path is no longer than the reference's (ties are wins, as in the authors'
``train_multi.py``); :func:`is_win`. The reference is ``astar_local`` under its default recovery
rule. The policy is ``stapnet`` (argmax of phi, closed loop) with the checkpoint of each epoch;
the end-to-end "ImiPath" curve is ``imipath_astar_local`` with the same checkpoints, and its
prior-free twin :data:`TWIN` (the same planner with a uniform prior, untrained) is rolled out
once. Ties are wins in the WR, so beside it every point counts wins, ties and losses against the
reference (:func:`paired`), and the page's verdicts are paired sign tests on per-instance
outcomes pooled over seeds (:mod:`imipath.evaluation.ablation_report`).

Studies (:func:`study_settings`), each setting trained with ``seeds`` seeds:

- ``data-scale``: STAPNet on 1e4, 2e4, 1e5, 2e5, 3e5 A*_Global demonstrations (a demonstration
  is one sample, the paper's unit and spec §6; ``Protocol(unit="trajectory")`` counts whole
  expert trajectories instead; the datasets are nested, see :func:`dataset_config`);
- ``architecture``: MLP, PolicyHead, CNN+PolicyHead, FCN+PolicyHead, STAPNet on the first 1e5,
  plus the ImiPath curve (the STAPNet runs' checkpoints);
- ``expert``: STAPNet on 1e5 demonstrations of AS, PFACO and A*_Global, and a table of the
  runs' models on the FoV suite (APL ± SD, time, SR).

Every run is trained by :func:`imipath.training.trainer.train` on one-hot targets of the expert's
own moves (the paper), no augmentation, no early stopping, no DAgger. Runs are keyed by
``(expert, arch, demonstrations, seed)``, so a run serves every study that needs it (STAPNet on
1e5 A*_Global demonstrations is a data-scale point, the architecture study's STAPNet and its
ImiPath curve, and the expert study's A*_Global row).

Output folder (``out``)::

    protocol.json          what every study of the folder shares (refused when it changes)
    validation.json        the reference's and the twin's outcomes on the instances (rebuilt
                           from the protocol)
    data/EXPERT-DEMOS/     one dataset per expert and demonstration count (imipath generate
                           format; nested, see dataset_config), reused by every study
    runs/EXPERT-ARCH-DEMOS/seed-S/
                           the trainer's run folder, plus epochs/epoch-EEE.safetensors (each
                           epoch's weights), outcomes.json (per planner and epoch, per
                           instance: solved and path length) and fov.json (expert study)
    STUDY/curves.csv       every curve point: setting, seed, epoch, WR, wins, ties, losses, ...
    STUDY/instances.csv    per instance: every run's last-epoch outcome (solved, length), the
                           reference's and the twin's (what the verdicts are tested on)
    STUDY/summary.csv      per setting and epoch: mean WR over seeds, SD, 95% t interval
    STUDY/table.csv        expert study: the FoV-suite table
    STUDY/figure.png|pdf   and ablations.md: drawn by ``imipath ablate``
                           (:mod:`imipath.viz.ablation`, :mod:`imipath.evaluation.ablation_report`)

Resume: rerunning the same study into the same folder skips finished shards, epochs and
evaluations; a run killed while training resumes from its state, and an epoch whose weights
reached ``state.safetensors`` but not ``epochs/`` is recovered from there.

One job per module: :mod:`~.protocol` (protocol, settings, datasets), :mod:`~.win_ratio` (WR and
its interval), :mod:`~.validation` (instances and the reference), :mod:`~.runs` (train, keep and
evaluate one run; the expert table's rows) and :mod:`~.study` (run a study, collect its curves).
"""

from imipath.evaluation.ablation.protocol import (
    IMIPATH,
    STUDIES,
    TWIN,
    Protocol,
    data_dir,
    quick_protocol,
    read_study_json,
    study_settings,
)
from imipath.evaluation.ablation.runs import (
    FOV_SUITE,
    run_dir,
    samples_for_demonstrations,
    state_info,
    train_config,
)
from imipath.evaluation.ablation.study import (
    collect,
    prepare_data,
    read_csv,
    read_protocol,
    run_study,
    summarize_points,
)
from imipath.evaluation.ablation.validation import (
    reference_outcomes,
    twin_outcomes,
    validation_queries,
)
from imipath.evaluation.ablation.win_ratio import (
    Outcome,
    Paired,
    compare,
    is_win,
    paired,
    t_interval,
    win_ratio,
)

__all__ = [
    "FOV_SUITE",
    "IMIPATH",
    "Outcome",
    "Paired",
    "Protocol",
    "STUDIES",
    "TWIN",
    "collect",
    "compare",
    "data_dir",
    "is_win",
    "paired",
    "prepare_data",
    "quick_protocol",
    "read_csv",
    "read_protocol",
    "read_study_json",
    "reference_outcomes",
    "run_dir",
    "run_study",
    "samples_for_demonstrations",
    "state_info",
    "study_settings",
    "summarize_points",
    "t_interval",
    "train_config",
    "twin_outcomes",
    "validation_queries",
    "win_ratio",
]
