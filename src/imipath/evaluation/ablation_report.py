"""The ablation page (``ablations.md``) from what an ablation folder holds.

Everything here reads the CSV and JSON files of :mod:`imipath.evaluation.ablation`; nothing
trains or evaluates. A study still running (or stopped) is marked *partial*, with the runs and
epochs done so far, and the "Reading" lines compare the last epoch's mean WR of the settings with
the paper's claims, in numbers, whatever they show.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

from imipath.evaluation.ablation import (
    FOV_SUITE,
    IMIPATH,
    STUDIES,
    Protocol,
    read_csv,
    read_study_json,
    run_dir,
    state_info,
    study_settings,
)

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


def _band(row: Mapping[str, str]) -> tuple[float, float, float]:
    """``(mean, low, high)`` of a summary row (the band is the mean itself with one seed)."""
    mean = float(row["wr_mean"])
    low, high = float(row["ci_low"]), float(row["ci_high"])
    return (mean, mean, mean) if math.isnan(low) else (mean, low, high)


def _versus(a: str, b: str, last: Mapping[str, Mapping[str, str]]) -> str:
    """``a`` against ``b`` in words: the difference of the means and whether the bands overlap."""
    (ma, la, ha), (mb, lb, hb) = _band(last[a]), _band(last[b])
    overlap = la <= hb and lb <= ha
    return (
        f"{a} {ma:.3f} [{la:.3f}, {ha:.3f}] vs {b} {mb:.3f} [{lb:.3f}, {hb:.3f}]: "
        f"{ma - mb:+.3f}, bands {'overlap' if overlap else 'apart'}"
    )


def _apart_above(a: str, b: str, last: Mapping[str, Mapping[str, str]]) -> bool:
    """Whether ``a``'s band lies wholly above ``b``'s."""
    return _band(last[a])[1] > _band(last[b])[2]


def reading_lines(
    study: str, last: Mapping[str, Mapping[str, str]], protocol: Protocol
) -> list[str]:
    """The verdict on the paper's claim for ``study`` from the last epoch's mean WR and its 95%
    band (nothing when settings are missing or stopped at different epochs)."""
    settings = study_settings(study, protocol)
    if any(s.label not in last for s in settings):
        return []
    if len({last[s.label]["epoch"] for s in settings}) != 1:
        return []
    wr = {s.label: float(last[s.label]["wr_mean"]) for s in settings}
    epoch = last[settings[0].label]["epoch"]
    order = " > ".join(f"{k} {v:.3f}" for k, v in sorted(wr.items(), key=lambda kv: -kv[1]))
    lines = [f"- Mean WR at epoch {epoch}, highest first: {order}."]
    labels = [s.label for s in settings]
    if study == "data-scale":
        small, mid, big = labels[0], labels[3], labels[4]
        saturates = not _apart_above(big, mid, last) and not _apart_above(mid, big, last)
        grows = _apart_above(mid, small, last)
        verdict = "agrees" if saturates and grows else "disagrees"
        lines += [
            f"- The paper: WR grows with the data and saturates at 2e5-3e5 demonstrations. "
            f"Verdict: **{verdict}**.",
            f"  - growth, {_versus(mid, small, last)};",
            f"  - saturation, {_versus(big, mid, last)}.",
        ]
    elif study == "architecture":
        nets = [s.label for s in settings if s.planner != IMIPATH]
        stapnet = next(s.label for s in settings if s.planner != IMIPATH and s.arch == "stapnet")
        imipath = next(s.label for s in settings if s.planner == IMIPATH)
        rival = max((n for n in nets if n != stapnet), key=lambda k: wr[k])
        first = wr[stapnet] >= wr[rival]
        lines += [
            f"- The paper: STAPNet above the other networks. Verdict: "
            f"**{'agrees' if first else 'disagrees'}**"
            f"{'' if first or not _apart_above(rival, stapnet, last) else ' (bands apart)'}; "
            f"against the best other network, {_versus(stapnet, rival, last)}.",
            f"- The paper: the ImiPath curve above STAPNet alone. Verdict: "
            f"**{'agrees' if wr[imipath] > wr[stapnet] else 'disagrees'}**; "
            f"{_versus(imipath, stapnet, last)}.",
        ]
    else:
        weak, pfaco, best = labels
        ordered = wr[best] >= wr[pfaco] > wr[weak]
        lines += [
            f"- Expected from expert quality: A*_Global >= PFACO > AS. Verdict: "
            f"**{'agrees' if ordered else 'disagrees'}**;",
            f"  - {_versus(best, pfaco, last)};",
            f"  - {_versus(pfaco, weak, last)}.",
        ]
    return lines


def study_section(out: Path, study: str, protocol: Protocol, figure: str) -> list[str]:
    """The Markdown section of ``study`` from its CSV files (``figure``: the image link)."""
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
    lines += [
        "| setting | last epoch | seeds | WR mean | 95% CI | SD |",
        "|---|---:|---:|---:|---|---:|",
    ]
    for row in last.values():
        ci = f"[{_cell(row['ci_low'])}, {_cell(row['ci_high'])}]"
        lines.append(
            f"| {row['setting']} | {row['epoch']} | {row['seeds']} | {_cell(row['wr_mean'])} | "
            f"{ci} | {_cell(row['wr_sd'])} |"
        )
    lines += ["", *epoch_table(summary)]
    reading = reading_lines(study, last, protocol)
    if reading:
        lines += ["", "Reading:", "", *reading]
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
    out: Path, protocol: Protocol, figures: Mapping[str, str], command: str = ""
) -> str:
    """The ablation page: protocol, definitions, one section per study found in ``out``
    (``figures``: study -> image link)."""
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
        "do and the policy's path is no longer (ties win). Reference: `astar_local` under its "
        "default recovery rule; policy: `stapnet` (closed-loop argmax) with each epoch's "
        "checkpoint; the ImiPath curve: `imipath_astar_local` with the same checkpoints.",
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
            lines += study_section(out, study, protocol, figures.get(study, ""))
    return "\n".join(lines)


__all__ = [
    "CPU_FILE",
    "STUDY_TITLES",
    "epoch_table",
    "page_markdown",
    "progress_lines",
    "reading_lines",
    "record_cpu",
    "study_section",
]
