"""Declared options: type, range and help of each field, checked in one place.

In the style of POGEMA's validated ``GridConfig``: a configurable class is a dataclass whose
fields *declare* their options. The type is the field's annotation (``bool``, ``int``,
``float``, ``str``, optionally ``| None``; other types are not checked here), the range or the
choices come from :func:`option`, and the help is the field's entry in the class docstring's
``Attributes:`` section, so it is written once. :func:`validate` checks an instance (call it
from ``__post_init__``), :func:`describe` lists the options for help screens
(``imipath plan --planner NAME --list-options``).

Example::

    @dataclass(frozen=True, kw_only=True)
    class Greedy:
        \"\"\"Attributes:
            weight: factor on the heuristic.
        \"\"\"

        weight: float = option(1.0, ge=0)

        def __post_init__(self) -> None:
            validate(self)
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import inspect
import math
import re
import sys
import types
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from imipath.errors import ConfigError

_KEY = "imipath.option"
"""Field-metadata key of a :class:`Bounds`."""

INT_MAX = 2**63 - 1
"""Largest magnitude of an integer option, declared range or not: what compiled code holds."""

WEIGHT_MAX = 1e6
"""Upper bound of the cost weights (``rho``, ``mu``, ...): larger ones overflow the costs."""


@dataclass(frozen=True)
class Bounds:
    """The declared range of a numeric option, or the choices of any option.

    Attributes:
        ge, gt, le, lt: inclusive / exclusive bounds (``None``: unbounded).
        choices: the allowed values (``None``: any value of the type).
    """

    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    choices: tuple[Any, ...] | None = None

    def text(self) -> str:
        """The constraint as a help screen writes it (``>= 0``, ``in [1, 64]``, ``f1|f2|f3``)."""
        if self.choices is not None:
            return "|".join("none" if c is None else str(c) for c in self.choices)
        low = next(((b, v) for b, v in (("[", self.ge), ("(", self.gt)) if v is not None), None)
        high = next(((b, v) for b, v in (("]", self.le), (")", self.lt)) if v is not None), None)
        if low and high:
            return f"in {low[0]}{low[1]:g}, {high[1]:g}{high[0]}"
        if low:
            return f"{'>=' if low[0] == '[' else '>'} {low[1]:g}"
        if high:
            return f"{'<=' if high[0] == ']' else '<'} {high[1]:g}"
        return ""

    def admits(self, value: float) -> bool:
        """True when ``value`` lies in the range."""
        return not (
            (self.ge is not None and not value >= self.ge)
            or (self.gt is not None and not value > self.gt)
            or (self.le is not None and not value <= self.le)
            or (self.lt is not None and not value < self.lt)
        )


def option(
    default: Any,
    *,
    ge: float | None = None,
    gt: float | None = None,
    le: float | None = None,
    lt: float | None = None,
    choices: Sequence[Any] | None = None,
) -> Any:
    """A dataclass field with a declared range or choices (the default is not checked)."""
    bounds = Bounds(ge, gt, le, lt, tuple(choices) if choices is not None else None)
    return dataclasses.field(default=default, metadata={_KEY: bounds})


@dataclass(frozen=True)
class OptionDoc:
    """One option of a class, for help screens.

    Attributes:
        name: the field name.
        type: the annotation as written (``float``, ``str | None``).
        default: the default value.
        constraint: the declared range or choices (``""``: none).
        help: the field's docstring entry (``""``: undocumented).
    """

    name: str
    type: str
    default: Any
    constraint: str
    help: str


def validate(obj: object) -> None:
    """Check every declared option of a dataclass instance.

    Raises:
        ConfigError: ``NAME must be ..., got VALUE`` for the first option that fails.
    """
    cls = type(obj)
    hints = _hints(cls)  # type: ignore[arg-type]
    for f in dataclasses.fields(obj):  # type: ignore[arg-type]
        if f.init:
            check_value(f.name, getattr(obj, f.name), hints.get(f.name), f.metadata.get(_KEY))


def check_value(name: str, value: Any, hint: Any, bounds: Bounds | None = None) -> None:
    """Check one value against a type annotation and declared bounds.

    Raises:
        ConfigError: naming the option, what it must be, and the value given.
    """
    base, optional = _unwrap(hint)
    if value is None:
        if optional or base is None:
            return
        raise ConfigError(f"{name} must be {_kind(base, bounds)}, got None")
    if bounds is not None and bounds.choices is not None:
        if value not in bounds.choices:
            raise ConfigError(
                f"{name} must be one of {bounds.text().replace('|', ', ')}; got {value!r}"
            )
        return
    if base is bool:
        if not isinstance(value, bool | np.bool_):
            raise ConfigError(f"{name} must be true or false, got {value!r}")
    elif base is int:
        if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
            raise ConfigError(f"{name} must be {_kind(base, bounds)}, got {value!r}")
        number = int(value)  # compared exactly: float() overflows past 1e308
        _check_range(name, number, base, bounds, value)
        if abs(number) > INT_MAX:
            raise ConfigError(
                f"{name} must be at most 2**63 - 1 in magnitude, got {short_repr(number)}"
            )
    elif base is float:
        if isinstance(value, bool | np.bool_) or not isinstance(value, int | float | np.number):
            raise ConfigError(f"{name} must be {_kind(base, bounds)}, got {value!r}")
        huge = isinstance(value, int) and abs(value) > INT_MAX  # float() would overflow
        if huge or not math.isfinite(float(value)):
            raise ConfigError(f"{name} must be finite, got {short_repr(value)}")
        _check_range(name, float(value), base, bounds, value)
    elif base is str and not isinstance(value, str):
        raise ConfigError(f"{name} must be a string, got {value!r}")


def describe(cls: type) -> list[OptionDoc]:
    """The options of a dataclass, in field order, with their help from the docstring."""
    hints = _hints(cls)
    docs = field_help(cls)
    out = []
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        default: Any = f.default if f.default is not dataclasses.MISSING else None
        bounds = f.metadata.get(_KEY)
        hint = hints.get(f.name)
        out.append(
            OptionDoc(
                name=f.name,
                type=_type_text(hint),
                default=default,
                constraint=bounds.text() if bounds is not None else "",
                help=docs.get(f.name, ""),
            )
        )
    return out


_ROLE = re.compile(r":\w+:`~?(?:[\w.]*\.)?([^`]+)`")
_DATA = re.compile(r":data:`~?(([\w.]*\.)?(\w+))`")


def plain_text(doc: str, namespace: Mapping[str, Any] | None = None) -> str:
    """Docstring markup made plain for a terminal: a ``:data:`` constant becomes its value
    (``:data:`VARIANTS``` -> ``as, eas, ...``; looked up in ``namespace``, or by its dotted
    path), any other ``:role:`~a.b.C``` becomes ``C``; no backticks."""
    return _ROLE.sub(r"\1", _DATA.sub(lambda m: _constant(m, namespace or {}), doc)).replace(
        "``", ""
    )


def _constant(match: re.Match[str], namespace: Mapping[str, Any]) -> str:
    """The value of the constant a ``:data:`` reference names, as help text writes it."""
    path, module, name = match.groups()
    try:
        value = getattr(importlib.import_module(module[:-1]), name) if module else namespace[name]
    except (ImportError, AttributeError, KeyError):
        return match.group(0)
    if isinstance(value, tuple | list | frozenset | set):
        return ", ".join(map(str, value))
    return str(value) if isinstance(value, str | int | float) else match.group(0)


def field_help(cls: type) -> dict[str, str]:
    """Field name -> its help line: :func:`field_docs` made plain, constants as their values."""
    namespace: dict[str, Any] = {}
    for klass in reversed(cls.__mro__):
        namespace.update(vars(sys.modules.get(klass.__module__, types.ModuleType("none"))))
    return {k: plain_text(v, namespace) for k, v in field_docs(cls).items()}


_ATTR = re.compile(r"^(\s*)(\w+)(?:\s*\([^)]*\))?:\s*(.*)$")


def field_docs(cls: type) -> dict[str, str]:
    """Field name -> its entry in the ``Attributes:`` sections of ``cls`` and its bases, one line
    of text (a subclass's entry wins)."""
    out: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        out.update(
            _attributes_section(inspect.getdoc(klass) or "" if "__doc__" in vars(klass) else "")
        )
    return out


def _attributes_section(doc: str) -> dict[str, str]:
    out: dict[str, str] = {}
    lines = doc.splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.strip() == "Attributes:")
    except StopIteration:
        return out
    indent: int | None = None
    current: str | None = None
    for line in lines[start + 1 :]:
        if not line.strip():
            continue
        width = len(line) - len(line.lstrip())
        if indent is None:
            indent = width
        if width < indent:
            break
        match = _ATTR.match(line)
        if width == indent and match:
            current = match.group(2)
            out[current] = match.group(3).strip()
        elif current is not None:
            out[current] = f"{out[current]} {line.strip()}"
    return out


def _check_range(name: str, value: float, base: type, bounds: Bounds | None, raw: Any) -> None:
    if bounds is not None and not bounds.admits(value):
        raise ConfigError(f"{name} must be {_kind(base, bounds)}, got {short_repr(raw)}")


def short_repr(value: Any) -> str:
    """``repr(value)``, a long one cut to its ends (a 400-digit integer fits a message line)."""
    text = repr(value)
    return text if len(text) <= 40 else f"{text[:12]}...{text[-12:]} ({len(text)} characters)"


def _kind(base: Any, bounds: Bounds | None) -> str:
    noun = {int: "an integer", float: "a number", bool: "true or false", str: "a string"}.get(
        base, "a value"
    )
    constraint = bounds.text() if bounds is not None else ""
    return f"{noun} {constraint}".strip()


@functools.cache
def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def _unwrap(hint: Any) -> tuple[Any, bool]:
    """``(base type, allows None)`` of an annotation; ``(None, True)`` when not checkable."""
    if hint is None:
        return None, True
    args = typing.get_args(hint)
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        rest = [a for a in args if a is not type(None)]
        optional = len(rest) < len(args)
        if len(rest) == 1 and rest[0] in (bool, int, float, str):
            return rest[0], optional
        return None, True  # a union of other types: checked by the class itself
    if hint in (bool, int, float, str):
        return hint, False
    return None, True


def _type_text(hint: Any) -> str:
    if hint is None:
        return ""
    if isinstance(hint, type):
        return hint.__name__
    return re.sub(r"\b(?:\w+\.)+(\w+)", r"\1", str(hint)).replace("NoneType", "None")


def as_generator(rng: object) -> np.random.Generator:
    """The ``rng=`` of every planner as a Generator: a Generator as is, ``None`` as seed 0, an
    integer seed >= 0, a ``SeedSequence`` or a ``BitGenerator`` through ``default_rng``.

    Raises:
        ConfigError: anything else (``"x"``, ``1.5``, ``-1``, ``True``).
    """
    if isinstance(rng, np.random.Generator):
        return rng
    if rng is None:
        return np.random.default_rng(0)
    seed = isinstance(rng, int | np.integer) and not isinstance(rng, bool | np.bool_) and rng >= 0
    if seed or isinstance(rng, np.random.SeedSequence | np.random.BitGenerator):
        return np.random.default_rng(rng)  # type: ignore[arg-type]
    raise ConfigError(
        f"rng must be a numpy.random.Generator, an integer seed >= 0 or a SeedSequence, "
        f"got {short_repr(rng)}"
    )


__all__ = [
    "INT_MAX",
    "WEIGHT_MAX",
    "Bounds",
    "OptionDoc",
    "as_generator",
    "check_value",
    "describe",
    "field_docs",
    "field_help",
    "option",
    "plain_text",
    "short_repr",
    "validate",
]
