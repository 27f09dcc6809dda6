"""Named components in the style of Gymnasium's ``register`` / ``make``, with option specs.

A :class:`Registry` maps names to *entry points*: a callable, or a ``"package.module:Name"`` string
imported only when the name is first made (so registering costs no import). An entry may fix
options, which makes it an alias of a variant (``imipath_astar_local_f1`` is
``imipath_astar_local`` with ``fusion="f1"``). Third-party packages add entries through the
entry-point group of the registry (``[project.entry-points."imipath.planners"]`` in their
``pyproject.toml``: ``my_planner = "my_pkg.planners:MyPlanner"``).

A *spec* names an entry and, optionally, options: ``NAME`` or ``NAME@key=value@key=value``, e.g.
``astar_local@escape=unvisited`` or ``imipath_pfaco@prior_radius=0@budget=light``. Values parse
as ``int``, then ``float``, then ``true``/``false`` (bool), ``none`` (None), else the string
itself. A spec is parsed once, by :meth:`Registry.spec`, into a :class:`Spec` (the entry and the
options coerced to its types), which the registry's other methods take as they take the text.
:func:`format_spec` writes a spec back in that syntax; the object a registry makes carries the
spec it was made from (its ``name``), keyword options that differ from the entry's defaults
included.
"""

from __future__ import annotations

import contextlib
import dataclasses
import difflib
import importlib
import inspect
import math
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from importlib import metadata
from typing import Any, ClassVar, Generic, TypeVar

from imipath.errors import ConfigError

T = TypeVar("T")

SPEC_SEPARATOR = "@"
"""Separates a name from its options, and options from each other, in a spec."""

SPEC_ATTRIBUTE = "_registered_spec"
"""Instance attribute on which :meth:`Registry.make` stamps the spec an object was made from."""

_MISSING = object()


def parse_value(text: str) -> Any:
    """One option value of a spec: int, float, bool (``true``/``false``), None (``none``) or str."""
    low = text.strip().lower()
    for convert in (int, float):
        try:
            value = convert(text)
        except ValueError:
            continue
        if isinstance(value, float) and not math.isfinite(value):
            break  # "nan" / "inf" stay strings, so range checks reject them by type
        return value
    if low in ("true", "false"):
        return low == "true"
    if low == "none":
        return None
    return text


def parse_spec(spec: str) -> tuple[str, dict[str, Any]]:
    """Split ``NAME@key=value@...`` into the name and its options (in the order given).

    Values are parsed by :func:`parse_value`; :meth:`Registry.make` keeps the text of a value
    whose option defaults to a string (``escape=none`` is the string ``"none"`` there).

    Raises:
        ConfigError: an empty name, an option without ``=`` or without a key, or a key given twice.
    """
    name, options = _split_spec(spec)
    return name, {k: parse_value(v) for k, v in options.items()}


def _split_spec(spec: str) -> tuple[str, dict[str, str]]:
    """:func:`parse_spec` with the values left as text."""
    if not isinstance(spec, str):
        raise ConfigError(f"a spec must be a string NAME[@key=value...], got {spec!r}")
    name, *parts = spec.strip().split(SPEC_SEPARATOR)
    if not name:
        raise ConfigError(f"spec {spec!r} has no name; write NAME or NAME@key=value")
    options: dict[str, str] = {}
    for part in parts:
        key, eq, value = part.partition("=")
        key = key.strip()
        if not eq or not key.isidentifier():
            raise ConfigError(
                f"spec {spec!r}: option {part!r} is not key=value (e.g. {name}@escape=none)"
            )
        if key in options:
            raise ConfigError(f"spec {spec!r} gives option {key!r} twice")
        options[key] = value.strip()
    return name, options


def format_value(value: Any) -> str:
    """A value as a spec writes it (the inverse of :func:`parse_value` for plain values)."""
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float | str):
        return str(value)
    return type(value).__name__  # an object (e.g. a prior): named by its type


def format_spec(name: str, options: Mapping[str, Any]) -> str:
    """``NAME@key=value@...`` with the options in the given order."""
    return SPEC_SEPARATOR.join([name, *(f"{k}={format_value(v)}" for k, v in options.items())])


@dataclass(frozen=True)
class Entry:
    """One registered name.

    Attributes:
        name: the registered name.
        entry_point: a callable that builds the object from keyword options, or
            ``"package.module:Name"``.
        options: options fixed by this entry (an alias), passed on every construction.
        description: one line for listings.
    """

    name: str
    entry_point: Callable[..., Any] | str
    options: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""

    def load(self) -> Callable[..., Any]:
        """The callable behind the entry point (imports its module on first use).

        Raises:
            ConfigError: a string entry point that is malformed or cannot be imported.
        """
        if not isinstance(self.entry_point, str):
            return self.entry_point
        module, colon, attr = self.entry_point.partition(":")
        if not colon or not module or not attr:
            raise ConfigError(
                f"{self.name!r}: entry point {self.entry_point!r} is not 'package.module:Name'"
            )
        try:
            found: Any = importlib.import_module(module)
            for part in attr.split("."):
                found = getattr(found, part)
        except (ImportError, AttributeError) as exc:
            raise ConfigError(
                f"{self.name!r}: cannot load entry point {self.entry_point!r} ({exc})"
            ) from None
        if not callable(found):
            raise ConfigError(f"{self.name!r}: entry point {self.entry_point!r} is not callable")
        return found


@dataclass(frozen=True)
class Spec:
    """A parsed spec: the entry it names and the options it gives.

    Attributes:
        text: the spec as written (``astar_local@escape=none``).
        entry: the registered entry of its name.
        given: the options it gives, in order, coerced to the entry's types (a value whose option
            defaults to a string stays text).
        defaults: the entry's options and their defaults; ``None`` when it takes any keyword.
    """

    text: str
    entry: Entry
    given: Mapping[str, Any]
    defaults: Mapping[str, Any] | None

    @property
    def name(self) -> str:
        """The registered name."""
        return self.entry.name

    def values(self) -> dict[str, Any] | None:
        """Every option under this spec: the defaults, then the entry's fixed options, then the
        spec's; ``None`` when the entry takes any keyword."""
        if self.defaults is None:
            return None
        return {**self.defaults, **self.entry.options, **self.given}

    def __str__(self) -> str:
        return self.text


def option_defaults(factory: Callable[..., Any]) -> dict[str, Any] | None:
    """Keyword options of ``factory`` and their defaults (``_MISSING`` when required).

    A dataclass gives its ``init`` fields; any other callable its keyword-capable parameters.
    ``None`` means the factory takes arbitrary keywords (``**kwargs``).
    """
    if dataclasses.is_dataclass(factory) and isinstance(factory, type):
        out: dict[str, Any] = {}
        for f in dataclasses.fields(factory):
            if not f.init:
                continue
            if f.default is not dataclasses.MISSING:
                out[f.name] = f.default
            elif f.default_factory is not dataclasses.MISSING:
                out[f.name] = f.default_factory()
            else:
                out[f.name] = _MISSING
        return out
    try:
        params = inspect.signature(factory).parameters.values()
    except (TypeError, ValueError):
        return None
    out = {}
    for p in params:
        if p.kind is inspect.Parameter.VAR_KEYWORD:
            return None
        if p.kind in (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY):
            out[p.name] = _MISSING if p.default is inspect.Parameter.empty else p.default
    return out


LIST_AT_MOST = 12
"""An unknown name's message lists the known names only up to this many."""


class Registry(Generic[T]):
    """Names -> entry points of one kind of component (planners, priors, ...).

    Args:
        kind: what the entries are, for messages (``"planner"``).
        group: the entry-point group third-party packages register into (``"imipath.planners"``),
            read once, on the first lookup; ``None`` for none.
        listing: where a user sees every name (``"imipath plan --list-planners"``); an unknown
            name's message points there instead of listing more than :data:`LIST_AT_MOST` names.
    """

    def __init__(self, kind: str, group: str | None = None, *, listing: str | None = None) -> None:
        self.kind = kind
        self.group = group
        self.listing = listing
        self._entries: dict[str, Entry] = {}
        self._plugins_loaded = group is None

    def register(
        self,
        name: str,
        entry_point: Callable[..., Any] | str,
        /,
        *,
        description: str = "",
        **options: Any,
    ) -> None:
        """Add (or replace) ``name``; ``options`` are fixed on every construction (an alias).

        Raises:
            ConfigError: a name that is not an identifier-like word (it may not contain ``@``,
                ``=``, ``,`` or spaces).
        """
        if not name or any(ch in name for ch in f"{SPEC_SEPARATOR}=, ") or name != name.strip():
            raise ConfigError(
                f"cannot register {self.kind} name {name!r}: no '@', '=', ',' or spaces"
            )
        self._entries[name] = Entry(name, entry_point, dict(options), description)

    def names(self) -> list[str]:
        """Registered names, sorted."""
        self._load_plugins()
        return sorted(self._entries)

    def __iter__(self) -> Iterator[str]:
        """Registered names in registration order (plugins last)."""
        self._load_plugins()
        return iter(list(self._entries))

    def __len__(self) -> int:
        self._load_plugins()
        return len(self._entries)

    def __contains__(self, name: object) -> bool:
        self._load_plugins()
        return name in self._entries

    def __getitem__(self, name: str) -> Callable[..., Any]:
        """The callable registered as ``name`` (see :meth:`factory`)."""
        return self.entry(name).load()

    def entry(self, name: str) -> Entry:
        """The entry registered as ``name`` (a bare name, no options).

        Raises:
            ConfigError: an unknown name; the message names the close matches (difflib), and
                the known names where they are few (else where to see them).
        """
        self._load_plugins()
        try:
            return self._entries[name]
        except KeyError:
            raise ConfigError(self._unknown(name)) from None

    def _unknown(self, name: str) -> str:
        close = difflib.get_close_matches(name, self._entries, n=3)
        names = self.names()
        parts = [f"unknown {self.kind} {name!r};"]
        if close:
            parts.append(f"did you mean {' or '.join(close)}?")
        elif len(names) <= LIST_AT_MOST or not self.listing:
            parts.append(f"choose one of: {', '.join(names)}")
        if self.listing:
            parts.append(f"{self.listing} lists all {len(names)}")
        return " ".join(parts)

    def spec(self, spec: str | Spec) -> Spec:
        """Parse ``spec`` against its entry (a :class:`Spec` is returned as is).

        Raises:
            ConfigError: a malformed spec, or an unknown name (the message lists the known ones).
        """
        if isinstance(spec, Spec):
            return spec
        name, raw = _split_spec(spec)
        entry = self.entry(name)
        defaults = option_defaults(entry.load())
        given = {k: _coerce(v, (defaults or {}).get(k, _MISSING)) for k, v in raw.items()}
        return Spec(text=spec, entry=entry, given=given, defaults=defaults)

    def factory(self, spec: str | Spec) -> Callable[..., Any]:
        """The callable (usually a class) behind a spec's name."""
        if isinstance(spec, Spec):
            return spec.entry.load()
        return self.entry(parse_spec(spec)[0]).load()

    def options(self, spec: str | Spec) -> dict[str, Any] | None:
        """Options a spec's object takes and their defaults, those fixed by the entry and the
        spec applied; ``None`` when it takes any keyword."""
        return self.spec(spec).values()

    def make(self, spec: str | Spec, **options: Any) -> T:
        """Build the object a spec names; it carries the spec as its ``name``.

        Keyword ``options`` add to the spec's; those that are ``None`` are dropped (the object's
        default stays, so a command line may pass unset flags through). The stamped spec
        lists the spec's options, then the keyword options that differ from the defaults.

        Raises:
            ConfigError: an unknown name, an option the object does not have (the message lists
                the valid ones), an option fixed by an alias or given twice with two values, or a
                value the object rejects.
        """
        parsed = self.spec(spec)
        name, entry, given, defaults = parsed.name, parsed.entry, parsed.given, parsed.defaults
        factory = entry.load()
        extra = {k: v for k, v in options.items() if v is not None}
        fixed = [k for k in (*given, *extra) if k in entry.options]
        if fixed:
            raise ConfigError(
                f"{self.kind} {name!r} fixes {', '.join(fixed)} "
                f"({format_spec(name, {k: entry.options[k] for k in fixed})[len(name) + 1 :]}); "
                "start from the base name to change it"
            )
        if defaults is not None:
            valid = set(defaults) - set(entry.options)
            unknown = [k for k in (*given, *extra) if k not in valid]
            if unknown:
                raise ConfigError(
                    f"{self.kind} {name!r} has no option {', '.join(dict.fromkeys(unknown))}; "
                    f"its options are: {', '.join(sorted(valid)) or '(none)'}"
                )
        clash = [k for k in extra if k in given and extra[k] != given[k]]
        if clash:
            raise ConfigError(
                f"{self.kind} spec {parsed.text!r} sets {', '.join(clash)}, and so do the keyword "
                "options with other values; give each option once"
            )
        try:
            obj = factory(**{**entry.options, **given, **extra})
        except ConfigError:
            raise
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"{self.kind} {parsed.text!r}: {exc}") from None
        stamped = dict(given)
        for k, v in extra.items():
            if k not in stamped and (defaults is None or not _same(defaults.get(k, _MISSING), v)):
                stamped[k] = v
        # an object without instance attributes keeps its own name
        with contextlib.suppress(AttributeError, TypeError):
            object.__setattr__(obj, SPEC_ATTRIBUTE, format_spec(name, stamped))
        return obj

    def _load_plugins(self) -> None:
        if self._plugins_loaded:
            return
        self._plugins_loaded = True
        assert self.group is not None
        for ep in _entry_points(self.group):
            self._entries.setdefault(ep.name, Entry(ep.name, ep.value))


def _coerce(text: str, default: Any) -> Any:
    """A spec value for an option with ``default``: its text when the option is a string."""
    return text if isinstance(default, str) else parse_value(text)


def _same(default: Any, value: Any) -> bool:
    try:
        return bool(default is not _MISSING and type(default) is type(value) and default == value)
    except Exception:  # noqa: BLE001 - exotic __eq__ (arrays): treat as different
        return False


def _entry_points(group: str) -> Iterable[metadata.EntryPoint]:
    return metadata.entry_points(group=group)


def registered_name(obj: object, default: str) -> str:
    """The spec ``obj`` was made from by a :class:`Registry`, else ``default``."""
    spec = getattr(obj, SPEC_ATTRIBUTE, None)
    return spec if isinstance(spec, str) else default


class Registered:
    """Base of the registered classes named, by default, by their ``registry_name``."""

    registry_name: ClassVar[str]

    @property
    def name(self) -> str:
        """The spec this object was made from (default: its registry name)."""
        return registered_name(self, self.registry_name)
