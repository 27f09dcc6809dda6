"""The figures of README.md and docs/, written from committed results files.

A page marks what is generated, and the rest of it is prose:

- a block: a line ``<!-- generated: NAME ARGS -->``, the text, a line ``<!-- /generated -->``;
- a number inline: ``<!-- n: NAME ARGS -->VALUE<!-- /n -->``.

NAME is a figure of :data:`imipath.evaluation.figures.FIGURES`: a function that reads results
files (CSV, a benchmark's printed table, a table of a page written by ``imipath reproduce``)
through :class:`Results` and returns the text; ARGS (zero or more words, split at spaces) are
its arguments. :func:`write` puts every figure's text between its markers; :func:`check` reads
the same files and reports each marker whose text differs (a hand-edited or stale number),
running no benchmark. The command is ``imipath docs [--check]``.
"""

from __future__ import annotations

import csv
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from imipath.errors import ImipathError
from imipath.files import atomic_write

__all__ = ["Results", "Stale", "check", "fill", "pages", "write"]

_NAME = r"(?P<name>[\w.-]+)(?P<args>(?: [^ >]+)*)"
_BLOCK = re.compile(
    rf"^<!-- generated: {_NAME} -->\n(?P<text>.*?)^<!-- /generated -->$", re.MULTILINE | re.DOTALL
)
_INLINE = re.compile(rf"<!-- n: {_NAME} -->(?P<text>.*?)<!-- /n -->")


class Results:
    """The results files of one checkout, each read once; paths are relative to ``root``."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self._rows = cache(self._read_rows)

    def rows(self, path: str, heading: str = "") -> list[dict[str, str]]:
        """The rows of a CSV file, or of the first Markdown table after the first line of
        ``path`` that starts with ``heading`` (``""``: the file's first table)."""
        return self._rows(path, heading)

    def lines(self, path: str) -> list[str]:
        """The lines of a text file (a program's printed output)."""
        return self._text(path).splitlines()

    def _text(self, path: str) -> str:
        try:
            return (self.root / path).read_text()
        except OSError as exc:
            raise ImipathError(f"{path}: cannot read the results file ({exc.strerror})") from exc

    def _read_rows(self, path: str, heading: str) -> list[dict[str, str]]:
        text = self._text(path)
        if path.endswith(".csv"):
            return list(csv.DictReader(text.splitlines()))
        lines = text.splitlines()
        start = next((i for i, ln in enumerate(lines) if ln.startswith(heading)), None)
        if start is None:
            raise ImipathError(f"{path}: no line starts with {heading!r}")
        table = _first_table(lines[start:])
        if not table:
            raise ImipathError(f"{path}: no table after {heading!r}")
        header, body = table[0], table[2:]
        return [dict(zip(header, row, strict=True)) for row in body]


def _first_table(lines: list[str]) -> list[list[str]]:
    """The cells of the first run of ``| ... |`` lines."""
    out: list[list[str]] = []
    for line in lines:
        if line.startswith("|"):
            out.append([cell.strip() for cell in line.strip().strip("|").split("|")])
        elif out:
            break
    return out


@dataclass(frozen=True)
class Stale:
    """A marker whose text is not its figure's (``found`` None: the figure failed, and
    ``expected`` says why)."""

    page: str
    line: int
    name: str
    expected: str
    found: str | None = None

    def __str__(self) -> str:
        if self.found is None:
            return f"{self.page}:{self.line}: {self.name}: {self.expected}"
        return (
            f"{self.page}:{self.line}: {self.name}: expected {self.expected!r}, "
            f"found {self.found!r}"
        )


Figure = Callable[..., str]
"""A figure: ``fn(results, *args) -> text``, the args being the marker's words after NAME."""


def pages(root: Path) -> list[Path]:
    """README.md and every Markdown page under docs/, in a fixed order.

    Raises:
        ImipathError: ``root`` has neither (not a checkout).
    """
    found = [root / "README.md"] if (root / "README.md").is_file() else []
    found += sorted((root / "docs").rglob("*.md"))
    if not found:
        raise ImipathError(f"{root}: no README.md and no docs/*.md (not the checkout's root)")
    return found


def _render(
    text: str, page: str, figures: Mapping[str, Figure], results: Results
) -> tuple[str, list[Stale]]:
    """The page with every marker's figure in place, and the markers that differed."""
    matches = sorted([*_BLOCK.finditer(text), *_INLINE.finditer(text)], key=lambda m: m.start())
    out, stale, pos = [], [], 0
    for m in matches:
        if m.start() < pos:
            continue  # inside a block: the block's figure writes it
        line = text.count("\n", 0, m.start()) + 1
        name, args, old = m["name"], m["args"].split(), m["text"]
        if m.re is _INLINE and not text[text.rfind("\n", 0, m.start()) + 1 : m.start()].strip():
            stale.append(
                Stale(
                    page,
                    line,
                    name,
                    "an inline marker opens the line (Markdown "
                    "reads it as an HTML block): move a word before it",
                )
            )
            continue
        if name not in figures:
            stale.append(Stale(page, line, name, "no such figure"))
            continue
        try:
            new = figures[name](results, *args)
        except (ImipathError, KeyError, TypeError, ValueError) as exc:
            stale.append(Stale(page, line, name, f"cannot compute it: {exc}"))
            continue
        if m.re is _BLOCK:
            new = new.rstrip("\n") + "\n"
            stale += _block_diff(page, line + 1, name, new, old)
        elif new != old:
            stale.append(Stale(page, line, name, new, old))
        out.append(text[pos : m.start("text")] + new)
        pos = m.end("text")
    out.append(text[pos:])
    opened = text.count("<!-- generated: ") + text.count("<!-- n: ")
    if opened != len(matches):
        stale.append(Stale(page, 0, "markers", f"{opened - len(matches)} marker(s) not closed"))
    return "".join(out), stale


def _block_diff(page: str, line: int, name: str, new: str, old: str) -> list[Stale]:
    """One :class:`Stale` per line of a block that differs (``line``: the block's first)."""
    a, b = new.splitlines(), old.splitlines()
    a += [""] * (len(b) - len(a))
    b += [""] * (len(a) - len(b))
    return [
        Stale(page, line + i, name, x, y)
        for i, (x, y) in enumerate(zip(a, b, strict=True))
        if x != y
    ]


def _run(root: Path, figures: Mapping[str, Figure], save: bool) -> tuple[list[Stale], list[Path]]:
    """Render every page of ``root``; write the changed ones when ``save``."""
    results, stale, written = Results(root), [], []
    for path in pages(root):
        text = path.read_text()
        new, diff = _render(text, str(path.relative_to(root)), figures, results)
        stale += diff
        if save and new != text:
            with atomic_write(path) as fh:
                fh.write(new)
            written.append(path)
    return stale, written


def check(root: Path, figures: Mapping[str, Figure]) -> list[Stale]:
    """Every marker of the pages under ``root`` whose text is not what its figure computes
    (one per differing line of a block); ``figures``: name -> figure (the shipped ones are
    :data:`imipath.evaluation.figures.FIGURES`)."""
    return _run(root, figures, save=False)[0]


def write(root: Path, figures: Mapping[str, Figure]) -> tuple[list[Stale], list[Path]]:
    """Write every figure between its markers (atomically, changed pages only).

    Returns:
        The figures that could not be computed (their markers keep the old text), and the pages
        rewritten.
    """
    stale, written = _run(root, figures, save=True)
    return [s for s in stale if s.found is None], written


def fill(page: Path, root: Path, figures: Mapping[str, Figure]) -> None:
    """Write the figures of one page (what ``imipath reproduce --publish`` and
    ``imipath ablate --publish`` call after writing it).

    Raises:
        ImipathError: a figure of the page cannot be computed.
    """
    text = page.read_text()
    new, stale = _render(text, str(page), figures, Results(root))
    errors = [s for s in stale if s.found is None]
    if errors:
        raise ImipathError(str(errors[0]))
    if new != text:
        with atomic_write(page) as fh:
            fh.write(new)
