"""imipath docs: the pages' figures come from the committed results files; --check catches a
hand-edited digit, and a results file's change reaches the page on regeneration."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from imipath.cli.main import main
from imipath.evaluation import pages
from imipath.evaluation.figures import FIGURES, span

ROOT = Path(__file__).resolve().parents[1]
GYM = "docs/closed_loop_plots/gym_stapnet.txt"


@pytest.fixture
def checkout(tmp_path: Path) -> Path:
    """A copy of the pages and the results files they are generated from."""
    shutil.copy(ROOT / "README.md", tmp_path / "README.md")
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    paper = "src/imipath/evaluation/paper_results.csv"
    (tmp_path / paper).parent.mkdir(parents=True)
    shutil.copy(ROOT / paper, tmp_path / paper)
    return tmp_path


def run_cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_the_check_passes_on_the_repository(capsys: pytest.CaptureFixture[str]) -> None:
    assert [str(s) for s in pages.check(ROOT, FIGURES)] == []
    assert run_cli(capsys, "docs", "--check", "--root", str(ROOT)) == (0, "", "")
    assert "imipath docs --check" in (ROOT / ".ci" / "run").read_text()


def test_every_page_marks_known_figures() -> None:
    marker = re.compile(r"<!-- (?:n|generated): ([\w.-]+)")
    names = {m[1] for p in pages.pages(ROOT) for m in marker.finditer(p.read_text())}
    assert names and names <= set(FIGURES)
    assert {"like_for_like", "plus.table", "gym_stapnet.reached", "ablation.epochs"} <= names


def test_a_changed_digit_fails_the_check(
    checkout: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    readme = checkout / "README.md"
    text = readme.read_text()
    marker = "<!-- n: like_for_like astar_local explored_ratio 2 -->"
    assert text.count(f"{marker}1.19-1.53<!-- /n -->") == 1
    readme.write_text(text.replace(f"{marker}1.19-1.53", f"{marker}1.29-1.53"))
    code, out, err = run_cli(capsys, "docs", "--check", "--root", str(checkout))
    line = text[: text.index(marker)].count("\n") + 1
    assert (code, out) == (1, "")
    assert err.splitlines() == [
        f"README.md:{line}: like_for_like: expected '1.19-1.53', found '1.29-1.53'"
    ]
    assert readme.read_text() != text  # --check writes nothing
    assert run_cli(capsys, "docs", "--root", str(checkout))[:2] == (0, "wrote README.md\n")
    assert readme.read_text() == text


def test_a_changed_digit_in_a_generated_table_fails_the_check(checkout: Path) -> None:
    page = checkout / "docs" / "imipath_astar.md"
    text = page.read_text()
    row = next(ln for ln in text.splitlines() if ln.startswith("| `imipath_pfaco_plus`"))
    page.write_text(text.replace(row, row.replace("| 1.013 |", "| 1.012 |", 1)))
    stale = pages.check(checkout, FIGURES)
    assert len(stale) == 1
    assert (stale[0].page, stale[0].name, stale[0].expected) == (
        "docs/imipath_astar.md",
        "plus.table",
        row,
    )
    assert stale[0].line == text[: text.index(row)].count("\n") + 1


def test_a_results_file_edit_reaches_the_page(checkout: Path) -> None:
    results = checkout / GYM
    lines = results.read_text().splitlines()
    lines[1] = "seed 1: truncated in 1024 steps, return -10.240"
    results.write_text("\n".join(lines) + "\n")
    stale = {s.name: s for s in pages.check(checkout, FIGURES)}
    assert stale["gym_stapnet.reached"].page == "docs/closed_loop.md"
    assert (stale["gym_stapnet.reached"].expected, stale["gym_stapnet.reached"].found) == (
        "9 of 10",
        "all 10",
    )
    errors, written = pages.write(checkout, FIGURES)
    assert (errors, written) == ([], [checkout / "docs" / "closed_loop.md"])
    assert (
        "reaches the goal on <!-- n: gym_stapnet.reached -->9 of 10<!-- /n -->"
        in (checkout / "docs" / "closed_loop.md").read_text()
    )
    assert pages.check(checkout, FIGURES) == []


def test_a_missing_results_file_is_one_line(checkout: Path) -> None:
    (checkout / GYM).unlink()
    stale = [s for s in pages.check(checkout, FIGURES) if s.found is None]
    assert [str(s).split(": ", 1)[1] for s in stale] == [
        f"gym_stapnet.reached: cannot compute it: {GYM}: cannot read the results file "
        "(No such file or directory)",
        f"gym_stapnet.steps: cannot compute it: {GYM}: cannot read the results file "
        "(No such file or directory)",
    ]


def test_unknown_figures_and_open_markers_are_reported(tmp_path: Path) -> None:
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "a.md").write_text(
        "x <!-- n: nope -->1<!-- /n --> y\n<!-- generated: plus.table -->\n| a |\n"
    )
    assert [str(s) for s in pages.check(tmp_path, FIGURES)] == [
        "docs/a.md:1: nope: no such figure",
        "docs/a.md:0: markers: 1 marker(s) not closed",
    ]
    assert pages.write(tmp_path, FIGURES)[1] == []


def test_an_inline_marker_may_not_open_a_line(tmp_path: Path) -> None:
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "a.md").write_text("Ours:\n  <!-- n: nope -->1<!-- /n -->x.\n")
    assert [str(s) for s in pages.check(tmp_path, FIGURES)] == [
        "docs/a.md:2: nope: an inline marker opens the line (Markdown reads it as an HTML "
        "block): move a word before it"
    ]


def test_span() -> None:
    assert span([1.5330, 1.188, 1.2948], 2) == "1.19-1.53"
    assert span([1.0, 1.0004], 3) == "1.000"
    assert span([37.77, 64.91], 0) == "38-65"


def test_publish_writes_the_figures_of_the_reading_from_the_new_tables(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from imipath.cli.reproduce import publish

    monkeypatch.chdir(tmp_path)
    run = tmp_path / "run" / "results.md"
    run.parent.mkdir()
    run.write_text(
        "# R\n\n### Like for like\n\n| suite | baseline | explored_ratio |\n|---|---|---|\n"
        "| s | astar_local | 1.5 |\n| t | astar_local | 1.204 |\n"
    )
    reading = tmp_path / "docs" / "results_reading.md"
    reading.parent.mkdir()
    marker = "<!-- n: like_for_like astar_local explored_ratio 2 -->"
    reading.write_text(f"## Reading\n\nExplored {marker}?<!-- /n -->x.\n")
    publish(run, Path("docs/results.md"))
    assert "-->1.20-1.50<!-- /n -->x." in (tmp_path / "docs" / "results.md").read_text()
    assert "-->1.20-1.50<!-- /n -->x." in reading.read_text()
    assert pages.check(tmp_path, FIGURES) == []
