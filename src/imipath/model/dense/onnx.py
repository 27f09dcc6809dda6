"""The dense seen-map networks without torch: their family records and their ONNX exports read
through ONNX Runtime (what planning reads).

An export is one ``.onnx`` file (protobuf: loading it never executes code) with input
``features`` ``(1, 5, H, W)`` float32 and output ``logits`` ``(1, outputs, H, W)``, the spatial
axes dynamic; its metadata is that of every model file (:mod:`imipath.model.registry`: the
network kind, and the checkpoint's ``meta`` header), and the source checkpoint's name and sha256
are checked when it lies next to the export (:mod:`imipath.model.onnx`). Written by
:func:`imipath.model.dense.network.export_dense`.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from imipath.errors import CheckpointError
from imipath.grid.moves import MOVES_VERSION
from imipath.model.onnx import check_source, open_session
from imipath.model.registry import expect_meta
from imipath.prior.field import FIELD_VERSION


@dataclass(frozen=True)
class DenseFamily:
    """One family of dense networks, as its files and messages name it.

    Attributes:
        kind: its network kind (:data:`imipath.model.registry.KIND_KEY`, ``"fieldnet"``).
        name: the network's name in messages (``"FieldNet"``).
        article: ``name`` with its article (``"a FieldNet"``).
        label: what it is as a prior (``"field prior"``, the export's doc string).
        versions: header field -> (what it versions, the version this code reads).
        script: the script that trains and ships it again.
    """

    kind: str
    name: str
    article: str
    label: str
    versions: Mapping[str, tuple[str, int]]
    script: str

    def meta(self, text: str | None, path: Path) -> dict[str, Any]:
        """The header's ``meta`` dict from its JSON ``text`` (:func:`~imipath.model.registry.
        expect_meta`).

        Raises:
            CheckpointError: no header, or one that is not a JSON object.
        """
        try:
            meta = json.loads(text or "")
        except ValueError:
            meta = None
        if not isinstance(meta, dict):
            raise CheckpointError(f"{path}: not {self.article} model (no header)")
        return meta

    def check_versions(self, path: Path, meta: Mapping[str, Any]) -> None:
        """Raise :class:`CheckpointError` unless every version in the header ``meta`` is this
        code's (the message names both and the command that retrains)."""
        got = {key: meta.get(key) for key in self.versions}
        if all(got[key] == want for key, (_, want) in self.versions.items()):
            return
        have = " / ".join(f"{what} v{got[key]}" for key, (what, _) in self.versions.items())
        want = " / ".join(f"v{version}" for _, version in self.versions.values())
        raise CheckpointError(
            f"{path}: {have}, this version reads {want}; retrain it with {self.script}"
        )


FIELDNET = DenseFamily(
    kind="fieldnet",
    name="FieldNet",
    article="a FieldNet",
    label="field prior",
    versions={
        "field_version": ("features", FIELD_VERSION),
        "moves_version": ("moves", MOVES_VERSION),
    },
    script="scripts/train_plus.py",
)
"""FieldNet, the move field of ImiPath+ (:mod:`imipath.model.dense.fieldnet`)."""

OCCNET = DenseFamily(
    kind="occnet",
    name="OccNet",
    article="an OccNet",
    label="occupancy prior",
    versions={"field_version": ("features", FIELD_VERSION)},
    script="scripts/train_occupancy.py",
)
"""OccNet, the occupancy prior (:mod:`imipath.model.dense.occnet`)."""


def receptive_radius(dilations: object) -> int | None:
    """How far one input cell reaches the output of a
    :class:`~imipath.model.dense.network.DilatedResNet` with these ``dilations``: 1 (the 3x3 stem)
    plus each block's dilation (the 1x1 head adds
    none); ``None`` when ``dilations`` is not a list of positive integers."""
    if not isinstance(dilations, list | tuple) or not all(
        isinstance(d, int) and d > 0 for d in dilations
    ):
        return None
    return 1 + sum(dilations)


def open_export(path: str | Path, family: DenseFamily, num_threads: int = 1) -> tuple[Any, dict]:
    """An ONNX Runtime session of an export of ``family`` and its header's ``meta`` dict.

    Raises:
        CheckpointError: a missing, unreadable, foreign or stale file, or one whose source
            checkpoint beside it has changed.
    """
    p = Path(path)
    session = open_session(p, num_threads)
    props = dict(session.get_modelmeta().custom_metadata_map)
    meta = family.meta(expect_meta(props, family.kind, p, f"{family.article} export"), p)
    family.check_versions(p, meta)
    check_source(p, props)
    return session, meta


__all__ = [
    "FIELDNET",
    "OCCNET",
    "DenseFamily",
    "open_export",
    "receptive_radius",
]
