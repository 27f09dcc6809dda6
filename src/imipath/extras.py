"""The optional parts of imipath and the extras that install them.

``pip install imipath`` plans, and runs the shipped decision prior through ONNX Runtime. Training
and checkpoints need torch (``imipath[train]``), pictures need matplotlib (``imipath[viz]``).
A module that needs one of them imports it under :func:`needs`, so a missing package raises a
:class:`~imipath.errors.MissingExtraError` that names the extra to install::

    with needs("train"):
        import torch

A package whose public names need an extra imports them on first use: :func:`lazy_exports`.
"""

from __future__ import annotations

import importlib
import importlib.util
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from typing import Any

from imipath.errors import MissingExtraError

EXTRAS: dict[str, tuple[str, ...]] = {
    "train": ("torch", "safetensors", "onnx"),
    "viz": ("matplotlib",),
    "gym": ("gymnasium",),
    "pogema": ("pogema",),
    "test": ("pytest", "hypothesis", "networkx", "pathfinding"),
}
"""extra -> the top-level packages it installs (those imported under :func:`needs`)."""

PURPOSE: dict[str, str] = {
    "train": "training, .safetensors checkpoints and ONNX export",
    "viz": "plots",
    "gym": "the Gymnasium environment imipath/GridNav-v0",
    "pogema": "the POGEMA adapter; POGEMA pins gymnasium 0.28.1, so give it its own virtual "
    "environment",
    "test": "the test suite and the comparisons with other libraries",
}
"""extra -> what it is needed for (used in the error message)."""

TORCH_CPU = "pip install torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu"
"""The CPU build of torch, installed before an extra that needs it (a plain ``torch``
requirement pulls the multi-GB CUDA build on Linux)."""


def install_hint(extra: str) -> str:
    """The pip command that installs ``extra``, e.g. ``pip install "imipath[viz]"``; for an
    extra with torch, the CPU wheel's command first."""
    command = f'pip install "imipath[{extra}]"'
    return f"{TORCH_CPU}, then {command}" if "torch" in EXTRAS[extra] else command


def missing_extra(extra: str, package: str) -> MissingExtraError:
    """The error for ``package`` (of ``extra``) not being installed."""
    return MissingExtraError(
        f"{package} is not installed (needed for {PURPOSE[extra]}); "
        f"install it with: {install_hint(extra)}"
    )


def has_extra(extra: str) -> bool:
    """Whether every package of ``extra`` can be imported (checked without importing it)."""
    return all(importlib.util.find_spec(name) is not None for name in EXTRAS[extra])


def require_extra(extra: str) -> None:
    """Raise :class:`MissingExtraError` unless every package of ``extra`` is installed."""
    for name in EXTRAS[extra]:
        if importlib.util.find_spec(name) is None:
            raise missing_extra(extra, name)


@contextmanager
def needs(extra: str) -> Iterator[None]:
    """Turn a failed import of one of ``extra``'s packages into a :class:`MissingExtraError`.

    Raises:
        MissingExtraError: an import inside the block found one of ``EXTRAS[extra]`` missing.
    """
    try:
        yield
    except ModuleNotFoundError as exc:
        top = (exc.name or "").split(".")[0]
        if top not in EXTRAS[extra]:
            raise
        raise missing_extra(extra, top) from exc


def lazy_exports(package: str, exports: Mapping[str, str]) -> Callable[[str], Any]:
    """A package's ``__getattr__`` (PEP 562) that imports a public name's submodule on first use.

    Args:
        package: the package's dotted name.
        exports: public name -> the submodule of ``package`` that defines it.
    """

    def __getattr__(name: str) -> Any:
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(f"{package}.{module}"), name)

    return __getattr__
