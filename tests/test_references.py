"""References to the specification point at sections that exist; no stale "DESIGN N" notes.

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


def _texts() -> dict[Path, str]:
    files = [*(ROOT / "src").rglob("*.py"), *(ROOT / "tests").rglob("*.py")]
    files += [*(ROOT / "docs").glob("*.md"), ROOT / "README.md"]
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
