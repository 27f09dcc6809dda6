"""References point at what exists: spec sections, links between pages; no stale "DESIGN N" notes.

The shipped specification is ``docs/specification.md``; code and docs cite its sections as
``spec §N`` (``spec §3 and §7`` for two). ``DESIGN N`` named a file that does not ship.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "docs" / "specification.md"
STALE = re.compile(r"\bDESIGN(?:\.md| \d+)")
CITED = re.compile(r"spec §(\d+)((?: and §\d+)*)")
LINK = re.compile(r"\]\((?!https?:|mailto:|#)([^)\s]+)\)")
PROCESS = re.compile(r"\bissues? #?\d+\b", re.IGNORECASE)
"""How the project is developed is not what its pages talk about (tracker numbers)."""


def _texts() -> dict[Path, str]:
    files = [*(ROOT / "src").rglob("*.py"), *(ROOT / "tests").rglob("*.py")]
    files += [*(ROOT / "docs").rglob("*.md"), ROOT / "README.md"]
    return {p: p.read_text(encoding="utf-8") for p in files if p != Path(__file__)}


def spec_sections() -> set[int]:
    """The numbers of the ``## N. Title`` sections of the specification."""
    return {int(n) for n in re.findall(r"^## (\d+)\. ", SPEC.read_text(), flags=re.M)}


def test_no_stale_design_references() -> None:
    stale = [
        f"{p.relative_to(ROOT)}:{text.count(chr(10), 0, m.start()) + 1}: {m.group(0)}"
        for p, text in _texts().items()
        for m in STALE.finditer(text)
    ]
    assert stale == []


def test_spec_references_name_real_sections() -> None:
    sections = spec_sections()
    assert sections >= set(range(1, 13))
    cited: dict[int, list[str]] = {}
    for p, text in _texts().items():
        for m in CITED.finditer(text):
            for n in [m.group(1), *re.findall(r"\d+", m.group(2))]:
                cited.setdefault(int(n), []).append(str(p.relative_to(ROOT)))
    assert cited, "no spec references found"
    missing = {n: files for n, files in cited.items() if n not in sections}
    assert missing == {}


def test_the_checks_see_stale_text() -> None:
    assert STALE.search("the no-peeking rule (DESIGN 3)")
    assert not STALE.search("the no-peeking rule (spec §3)")
    assert [m.group(0) for m in CITED.finditer("(spec §3 and §7)")] == ["spec §3 and §7"]


def _pages() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def test_relative_links_resolve() -> None:
    broken = [
        f"{p.relative_to(ROOT)}: {target}"
        for p in _pages()
        for target in LINK.findall(p.read_text(encoding="utf-8"))
        if not (p.parent / target.split("#")[0]).exists()
    ]
    assert broken == []


def test_the_docs_index_lists_every_page() -> None:
    """Every page but the results files the generated figures print (``docs/*_plots/``)."""
    index = (ROOT / "docs" / "README.md").read_text(encoding="utf-8")
    listed = {target.split("#")[0] for target in LINK.findall(index)}
    pages = {
        str(p.relative_to(ROOT / "docs"))
        for p in (ROOT / "docs").rglob("*.md")
        if not p.parent.name.endswith("_plots")
    }
    assert pages - {"README.md"} <= listed


def test_pages_and_code_speak_of_the_project_only() -> None:
    found = [
        f"{p.relative_to(ROOT)}: {m.group(0)}"
        for p, text in _texts().items()
        for m in PROCESS.finditer(text)
    ]
    assert found == []
