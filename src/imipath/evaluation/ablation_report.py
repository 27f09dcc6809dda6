"""The ablation page (``ablations.md``) from what an ablation folder holds.

Everything here reads the CSV and JSON files of :mod:`imipath.evaluation.ablation`; nothing
trains or evaluates. A study still running (or stopped) is marked *partial*, with the runs and
epochs done so far, and the "Reading" lines test the paper's claims on the last epoch's
per-instance outcomes (``instances.csv``) with paired sign tests, whatever they show.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

from imipath.evaluation.ablation import (
    FOV_SUITE,
    IMIPATH,
    STUDIES,
    TWIN,
    Outcome,
    Paired,
    Protocol,
    paired,
    read_csv,
    read_study_json,
    run_dir,
    state_info,
    study_settings,
    win_ratio,
)
from imipath.evaluation.ablation.protocol import ALPHA
from imipath.evaluation.ablation.study import REFERENCE_LABEL, TWIN_LABEL

CPU_FILE = "cpu.json"
"""A study's CPU time, ``{"cpu_s": seconds, "calls": n}``, summed over the ``imipath ablate``
calls that trained it (written by the command, :func:`record_cpu`)."""


def record_cpu(folder: Path, cpu_s: float) -> None:
    """Add one call's CPU seconds to ``folder/cpu.json``."""
    from imipath.files import write_json

    path = folder / CPU_FILE
    old = read_study_json(path) if path.is_file() else {"cpu_s": 0.0, "calls": 0}
    write_json(path, {"cpu_s": float(old["cpu_s"]) + cpu_s, "calls": int(old["calls"]) + 1})


STUDY_TITLES: dict[str, str] = {
    "data-scale": "Data scale (STAPNet, A*_Global demonstrations)",
    "architecture": "Architecture (same data, same budget) and the ImiPath curve",
    "expert": "Expert quality (STAPNet on AS, PFACO and A*_Global demonstrations)",
}
"""Section and figure titles."""

UNIT_TEXT: dict[str, str] = {
    "sample": "A demonstration is one sample (an observation and its expert move; the paper's "
    "dataset D, indexed by sample)",
    "trajectory": "A demonstration is one whole expert trajectory (one per map; a labelled "
    "variant, not the paper's unit)",
}
"""The protocol's unit in words (keys: :data:`imipath.evaluation.ablation.protocol.UNITS`)."""


def _cell(value: str | float, digits: int = 3) -> str:
    try:
        v = float(value)
    except ValueError:
        return str(value)
    return "n/a" if math.isnan(v) else f"{v:.{digits}f}"


def _outcome_epochs(run: Path, planner: str) -> int:
    path = run / "outcomes.json"
    return len(read_study_json(path).get(planner, {})) if path.is_file() else 0


def progress_lines(out: Path, study: str, protocol: Protocol) -> list[str]:
    """Per setting not yet complete: runs with every epoch evaluated, and the others' epochs."""
    lines = []
    for s in study_settings(study, protocol):
        done, partial = 0, []
        for seed in range(protocol.seeds):
            n = _outcome_epochs(run_dir(out, s, seed), s.planner)
            if n >= protocol.epochs:
                done += 1
            elif n:
                partial.append(f"seed {seed}: {n} of {protocol.epochs} epochs")
        if done < protocol.seeds:
            extra = f" ({'; '.join(partial)})" if partial else ""
            lines.append(f"- {s.label}: {done} of {protocol.seeds} runs complete{extra}")
    return lines


def cost_line(out: Path, study: str, protocol: Protocol) -> str:
    """Measured wall time of the study's runs so far: training epochs and WR rollouts."""
    train_s = eval_s = 0.0
    runs = {
        run_dir(out, s, seed)
        for s in study_settings(study, protocol)
        for seed in range(protocol.seeds)
    }
    found = [run for run in sorted(runs) if run.is_dir()]
    for run in found:
        info = state_info(run)
        if info is not None:
            train_s += sum(h["seconds"] for h in info["history"])
        if (run / "outcomes.json").is_file():
            eval_s += sum(read_study_json(run / "outcomes.json").get("seconds", {}).values())
    line = (
        f"Wall time so far: {train_s / 60:.1f} min of training epochs (validation loss "
        f"included) and {eval_s / 60:.1f} min of WR rollouts, one torch thread per run, in "
        f"{len(found)} run folders (a run shared by settings counted once)."
    )
    cpu = out / study / CPU_FILE
    if cpu.is_file():
        record = read_study_json(cpu)
        line += (
            f" CPU time of the study's `imipath ablate` calls (user + system, every worker "
            f"included; {record['calls']} call(s)): {record['cpu_s'] / 3600:.2f} CPU-hours."
        )
    return line


def total_cpu_line(out: Path) -> str:
    """The summed CPU time of every study in ``out`` that recorded one (empty when none)."""
    records = [
        read_study_json(out / study / CPU_FILE)
        for study in STUDIES
        if (out / study / CPU_FILE).is_file()
    ]
    if not records:
        return ""
    hours = sum(r["cpu_s"] for r in records) / 3600
    return f"- Total CPU time of the {len(records)} studies here: {hours:.2f} CPU-hours."


def last_epoch_rows(summary: Sequence[Mapping[str, str]]) -> dict[str, Mapping[str, str]]:
    """Setting -> its summary row of the last epoch evaluated, in setting order."""
    last: dict[str, Mapping[str, str]] = {}
    for row in summary:
        if row["setting"] not in last or int(row["epoch"]) > int(last[row["setting"]]["epoch"]):
            last[row["setting"]] = row
    return last


def epoch_table(summary: Sequence[Mapping[str, str]]) -> list[str]:
    """Every curve point of the figure: per epoch (rows) and setting (columns), the mean WR and
    its 95% interval (``n/a`` with one seed; ``-`` not evaluated yet)."""
    settings = list(dict.fromkeys(r["setting"] for r in summary))
    cells = {(r["setting"], int(r["epoch"])): r for r in summary}
    epochs = sorted({e for _, e in cells})
    lines = [
        "Mean WR [95% CI] per epoch:",
        "",
        "| epoch | " + " | ".join(settings) + " |",
        "|---:|" + "---|" * len(settings),
    ]
    for e in epochs:
        row = []
        for name in settings:
            r = cells.get((name, e))
            row.append(
                "-"
                if r is None
                else f"{_cell(r['wr_mean'], 2)} [{_cell(r['ci_low'], 2)}, {_cell(r['ci_high'], 2)}]"
            )
        lines.append(f"| {e} | " + " | ".join(row) + " |")
    return lines


Outcomes = dict[str, dict[str, list[Outcome]]]
"""Setting -> seed (``""`` for an untrained planner) -> its outcome per validation instance."""


def instance_outcomes(rows: Sequence[Mapping[str, str]]) -> Outcomes:
    """The outcomes of ``instances.csv`` (:func:`~imipath.evaluation.ablation.study.
    instance_rows`), in instance order."""
    out: Outcomes = {}
    for r in sorted(rows, key=lambda r: int(r["instance"])):
        seeds = out.setdefault(r["setting"], {})
        seeds.setdefault(r["seed"], []).append(Outcome(r["solved"] == "1", float(r["length"])))
    return out


def pooled(a: str, b: str, outcomes: Outcomes) -> Paired:
    """``a`` against ``b`` on every (seed, instance) pair, pooled over the seeds both have
    (an untrained planner, seed ``""``, pairs with every seed of the other)."""
    sa, sb = outcomes[a], outcomes[b]
    seeds = sorted(set(sa) & set(sb)) or sorted(set(sa) | set(sb) - {""})
    xs = [o for seed in seeds for o in sa.get(seed, sa.get("", []))]
    ys = [o for seed in seeds for o in sb.get(seed, sb.get("", []))]
    return paired(xs, ys)


VERDICTS = {1: "agrees", -1: "disagrees", 0: "not shown"}
"""A claim that ``a`` is above ``b`` against the sign test's answer (+1: ``a`` significantly
above; -1: significantly below; 0: no significant difference at :data:`ALPHA`)."""


def _versus(a: str, b: str, outcomes: Outcomes) -> str:
    """``a`` against ``b`` in words: wins, ties, losses and the sign test."""
    return f"{a} vs {b}: {pooled(a, b, outcomes).text()}"


def _above(a: str, b: str, outcomes: Outcomes) -> int:
    """+1, -1 or 0: ``a`` significantly above ``b``, below it, or neither."""
    return pooled(a, b, outcomes).significant()


def _all_of(signs: Sequence[int]) -> int:
    """One verdict for a claim made of parts: -1 when a part is contradicted, +1 when every
    part holds, else 0."""
    return -1 if -1 in signs else (1 if all(v == 1 for v in signs) else 0)


def reading_lines(study: str, outcomes: Outcomes, protocol: Protocol) -> list[str]:
    """The verdict on the paper's claims for ``study``, each decided by a paired sign test
    (:func:`pooled`, level :data:`ALPHA`) at the last epoch (nothing when a setting is
    missing)."""
    settings = study_settings(study, protocol)
    labels = [s.label for s in settings]
    if any(label not in outcomes for label in labels):
        return []
    lines = [
        f"- Each claim below is tested on paired outcomes at the last epoch, pooled over the "
        f"seeds: a (seed, instance) pair is a win when only the first reaches the goal or its "
        f"path is shorter, a tie when the paths are equal or both fail; ties are counted and "
        f"left out of a two-sided exact sign test on wins against losses, alpha = {ALPHA}."
    ]
    if study == "data-scale":
        small, mid, big = labels[0], labels[3], labels[4]
        grows = _above(mid, small, outcomes)
        gain = _above(big, mid, outcomes)
        saturates = -1 if gain == 1 else 1
        lines += [
            f"- The paper: WR grows with the data and saturates at 2e5-3e5 demonstrations. "
            f"Verdict: **{VERDICTS[_all_of([grows, saturates])]}**.",
            f"  - growth ({VERDICTS[grows]}), {_versus(mid, small, outcomes)};",
            f"  - saturation ({VERDICTS[saturates]}: no significant gain), "
            f"{_versus(big, mid, outcomes)}.",
        ]
    elif study == "architecture":
        stapnet = next(s.label for s in settings if s.planner != IMIPATH and s.arch == "stapnet")
        imipath = next(s.label for s in settings if s.planner == IMIPATH)
        rivals = [s.label for s in settings if s.planner != IMIPATH and s.label != stapnet]
        first = _all_of([_above(stapnet, r, outcomes) for r in rivals])
        lines += [
            f"- The paper: STAPNet above the other networks. Verdict: **{VERDICTS[first]}**;",
            *(f"  - {_versus(stapnet, r, outcomes)};" for r in rivals),
            f"- The paper: the ImiPath curve above STAPNet alone. Verdict: "
            f"**{VERDICTS[_above(imipath, stapnet, outcomes)]}**; "
            f"{_versus(imipath, stapnet, outcomes)}.",
        ]
        if TWIN_LABEL in outcomes:
            lines.append(
                f"- Ours: the prior pays, the ImiPath curve above its prior-free twin (the same "
                f"planner with a uniform prior). Verdict: "
                f"**{VERDICTS[_above(imipath, TWIN_LABEL, outcomes)]}**; "
                f"{_versus(imipath, TWIN_LABEL, outcomes)}."
            )
    else:
        weak, pfaco, best = labels
        not_below = -1 if _above(best, pfaco, outcomes) == -1 else 1
        ordered = _all_of([not_below, _above(pfaco, weak, outcomes)])
        lines += [
            f"- Expected from expert quality: A*_Global >= PFACO > AS. Verdict: "
            f"**{VERDICTS[ordered]}**;",
            f"  - {_versus(best, pfaco, outcomes)} (agrees unless significantly below);",
            f"  - {_versus(pfaco, weak, outcomes)}.",
        ]
    return lines


def summary_table(
    last: Mapping[str, Mapping[str, str]], outcomes: Outcomes, study: str
) -> list[str]:
    """The last epoch of every setting: mean WR over seeds with its band, and the wins, ties
    and losses against the reference pooled over the seeds with the sign test; the
    architecture study adds the prior-free twin's row."""
    lines = [
        "| setting | last epoch | seeds | WR mean | 95% CI | SD | W / T / L vs A*_Local | "
        "sign test p |",
        "|---|---:|---:|---:|---|---:|---:|---:|",
    ]

    def versus_reference(label: str) -> str:
        if label not in outcomes or REFERENCE_LABEL not in outcomes:
            return "n/a | n/a"
        v = pooled(label, REFERENCE_LABEL, outcomes)
        return f"{v.wins} / {v.ties} / {v.losses} | {v.p:.3g}"

    for row in last.values():
        ci = f"[{_cell(row['ci_low'])}, {_cell(row['ci_high'])}]"
        lines.append(
            f"| {row['setting']} | {row['epoch']} | {row['seeds']} | {_cell(row['wr_mean'])} | "
            f"{ci} | {_cell(row['wr_sd'])} | {versus_reference(row['setting'])} |"
        )
    if study == "architecture" and TWIN_LABEL in outcomes:
        twin = outcomes[TWIN_LABEL][""]
        wr = win_ratio(twin, outcomes[REFERENCE_LABEL][""])
        lines.append(
            f"| {TWIN_LABEL} | - | untrained | {wr:.3f} | n/a | n/a | "
            f"{versus_reference(TWIN_LABEL)} |"
        )
    return lines


def study_section(
    out: Path, study: str, protocol: Protocol, figure: str, summary_file: str = ""
) -> list[str]:
    """The Markdown section of ``study`` from its CSV files (``figure``: the image link;
    ``summary_file``: the published copy of its ``summary.csv`` that the per-epoch table is
    generated from, between ``imipath docs`` markers)."""
    summary = read_csv(out / study / "summary.csv")
    lines = [f"## {STUDY_TITLES[study]}", ""]
    if not summary:
        return [*lines, "Not run yet.", ""]
    missing = progress_lines(out, study, protocol)
    if missing:
        lines += ["**Partial results** (the study is still running or was stopped):", "", *missing]
        lines.append("")
    if figure:
        lines += [f"![{study}]({figure})", ""]
    last = last_epoch_rows(summary)
    outcomes = instance_outcomes(read_csv(out / study / "instances.csv"))
    epochs = epoch_table(summary)
    if summary_file:
        epochs = [f"<!-- generated: ablation.epochs {summary_file} -->", *epochs]
        epochs.append("<!-- /generated -->")
    lines += [*summary_table(last, outcomes, study), "", *epochs]
    reading = reading_lines(study, outcomes, protocol)
    if reading:
        lines += ["", "Reading:", "", *reading]
    elif not outcomes:
        lines += ["", "No per-instance outcomes (`instances.csv`): the verdicts need a rerun."]
    table = read_csv(out / study / "table.csv")
    if table:
        lines += [
            "",
            f"STAPNet alone on the first {protocol.fov_instances} instances of the `{FOV_SUITE}` "
            "suite with each seed's model (best validation loss), pooled over seeds. The "
            "supplement's Table I numbers are not in `paper_results.csv`, so the paper columns "
            "stay n/a.",
            "",
            "| expert | seeds | APL ± SD | Time (s) | SR (%) | paper APL | paper Time (s) | "
            "paper SR (%) |",
            "|---|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for r in table:
            lines.append(
                f"| {r['expert']} | {r['seeds']} | {_cell(r['apl_mean'])} ± {_cell(r['apl_sd'])} "
                f"| {_cell(r['time_s'], 4)} | {_cell(r['sr_pct'], 1)} | {r['paper_apl']} | "
                f"{r['paper_time_s']} | {r['paper_sr_pct']} |"
            )
    return [*lines, "", cost_line(out, study, protocol), ""]


def page_markdown(
    out: Path,
    protocol: Protocol,
    figures: Mapping[str, str],
    command: str = "",
    summaries: Mapping[str, str] | None = None,
) -> str:
    """The ablation page: protocol, definitions, one section per study found in ``out``
    (``figures``: study -> image link; ``summaries``: study -> the published ``summary.csv``,
    see :func:`study_section`)."""
    lines = [
        "# Ablations: data scale, architecture, expert quality",
        "",
        "Win-ratio curves of the decision prior over training epochs (the paper's Fig. 4 and its "
        "supplement's ablations). Generated by `imipath ablate`"
        + (f" (`{command}`)" if command else "")
        + "; rerunning it regenerates this page.",
        "",
        "Protocol:",
        "",
        f"- WR on {protocol.instances} fixed validation instances (the first maps of the "
        f"validation seed stream, square sides {protocol.sizes[0]}..{protocol.sizes[1]}, never a "
        "test suite): a win when the policy reaches the goal and the reference fails, or both "
        "do and the policy's path is no longer (ties win, as in the paper). Reference: "
        "`astar_local` under its default recovery rule; policy: `stapnet` (closed-loop argmax) "
        "with each epoch's checkpoint; the ImiPath curve: `imipath_astar_local` with the same "
        f"checkpoints, and its prior-free twin `{TWIN}` (no training).",
        "- Because ties count as wins, a planner that mostly repeats the reference's paths "
        "scores a high WR: the tables also give the wins (shorter, or the reference fails), "
        "ties (equal paths, or both fail) and losses against the reference, and every verdict "
        "is a paired sign test, not a comparison of WR bands.",
        f"- {protocol.seeds} seeds per setting; the band is the 95% t interval of the mean WR "
        "over seeds (none with one seed).",
        f"- Training: the `imipath train` loop, `{protocol.model_config}` network config, "
        "one-hot targets of the expert's own moves, no augmentation, AdamW 1e-3 / 1e-4, "
        f"batch {protocol.batch_size}, cosine schedule, {protocol.epochs} epochs, no early "
        "stopping. "
        + UNIT_TEXT[protocol.unit]
        + "; a run trains on the first N of its expert's dataset"
        + (f" (every count divided by {protocol.demo_scale})" if protocol.demo_scale > 1 else "")
        + ".",
    ]
    total = total_cpu_line(out)
    lines += [total, ""] if total else [""]
    for study in STUDIES:
        if (out / study).is_dir():
            summary = (summaries or {}).get(study, "")
            lines += study_section(out, study, protocol, figures.get(study, ""), summary)
    return "\n".join(lines)


__all__ = [
    "CPU_FILE",
    "STUDY_TITLES",
    "epoch_table",
    "instance_outcomes",
    "page_markdown",
    "pooled",
    "progress_lines",
    "reading_lines",
    "record_cpu",
    "study_section",
    "summary_table",
]
