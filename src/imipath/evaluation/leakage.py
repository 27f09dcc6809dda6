"""How much of each benchmark suite the training data holds, by content.

For every instance of a suite, two questions (:mod:`imipath.data.holdout` answers them by hash,
with an exact comparison behind every hit):

- ``equal_map``: does its map equal a map that training can draw? For the data suites: a map
  the train or val split of the public datasets keeps (:func:`~imipath.data.sources.
  training_maps`, the val maps too). For the generated suites: a map whose content falls into the
  train or val split (:func:`~imipath.data.holdout.content_split`), which is what a procedural
  training dataset draws.
- ``seen_window``: does its map occur as a window of a training map of the public datasets?
  (Maps of side above 64 are larger than every training map but the city band, and are never
  checked; ``None``.)

``python benchmarks/leakage.py`` prints the counts per suite and family; ``tests/test_leakage.py``
holds them at zero for whole maps and for the paper suites of side 20 and more.
"""

from __future__ import annotations

import re
from collections import defaultdict
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from imipath.data.holdout import (
    HELDOUT_FAMILIES,
    MAX_WINDOW_SIDE,
    content_split,
    keys_of,
    map_key,
)
from imipath.data.sources import (
    HELDOUT_GROUPS,
    train_windows,
    training_maps,
)
from imipath.evaluation.builders import load_suite
from imipath.evaluation.suites import suite_spec


@dataclass(frozen=True, kw_only=True)
class LeakRow:
    """The counts of one family of one suite.

    Attributes:
        suite: the suite's name.
        family: the instances' family.
        instances: instances of that family.
        equal_map: instances whose map equals a map training can draw.
        seen_window: instances whose map is a window of a training map, or None when not checked.
        heldout: True for a family no training split holds.
    """

    suite: str
    family: str
    instances: int
    equal_map: int
    seen_window: int | None
    heldout: bool


@lru_cache(maxsize=2)
def _training_keys(data_dir: str) -> frozenset[bytes]:
    """The keys of every map the train and val splits keep (what training can draw)."""
    return keys_of(m.grid for split in ("train", "val") for m in training_maps(data_dir, split))


def family_label(kind: str, family: str) -> str:
    """The family an instance counts under: its group for ``mp_test`` (``mpd32/FAMILY``), the
    name without its number for ``authors10``, else the instance's own family."""
    if kind == "mp_test":
        return "mpd32/" + family.partition("/")[0]
    if kind == "authors10":
        match = re.match(r"[A-Za-z]+", family)
        return match.group(0) if match else "numbered"
    return family


def is_heldout(family: str) -> bool:
    """True for a family (or dataset group) that no training split holds."""
    return family in HELDOUT_GROUPS or family.rpartition("/")[2] in HELDOUT_FAMILIES


def suite_leakage(name: str, data_dir: str | Path) -> list[LeakRow]:
    """The :class:`LeakRow` of every family of suite ``name``, in order of first appearance."""
    root = str(data_dir)
    suite = load_suite(name, data_dir=root)
    kind = suite_spec(name).kind
    generated = kind == "generated"
    counts: dict[str, list[int]] = defaultdict(lambda: [0, 0, 0])
    checked: set[str] = set()
    for inst in suite.instances:
        family = family_label(kind, inst.family)
        row = counts[family]
        row[0] += 1
        key = map_key(inst.grid)
        if generated:
            row[1] += not is_heldout(family) and content_split(key) != "test"
        else:
            row[1] += key in _training_keys(root)
        side = inst.grid.shape[0]
        if inst.grid.shape[0] == inst.grid.shape[1] and side <= MAX_WINDOW_SIDE:
            row[2] += inst.grid in train_windows(root, side)
            checked.add(family)
    return [
        LeakRow(
            suite=name,
            family=family,
            instances=n,
            equal_map=equal,
            seen_window=seen if family in checked else None,
            heldout=is_heldout(family),
        )
        for family, (n, equal, seen) in counts.items()
    ]


__all__ = ["LeakRow", "family_label", "is_heldout", "suite_leakage"]
