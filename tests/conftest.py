"""Fixtures shared by the whole test suite, and the skip policy of CI."""

from __future__ import annotations

import os
from collections.abc import Generator
from pathlib import Path

import pytest

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
"""The external data folder (``../shared/data`` next to the repository); never copied into it."""

ALLOWED_SKIPS: dict[str, str] = {
    "pogema": "POGEMA pins its own gymnasium and runs in a separate virtual environment",
}
"""Skip reasons (substrings) CI accepts, each with why: any other skip fails a run with ``CI=true``.

A skip there means a shipped feature went untested: its optional dependency is missing from the
``test`` extra, or ``../shared/data`` is absent although CI provides it."""


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """Path to the external real-data folder; skips the test when the folder is absent."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"external data folder not found: {SHARED_DATA}")
    return SHARED_DATA


def _skip_reason(report: pytest.TestReport) -> str:
    longrepr = report.longrepr
    if isinstance(longrepr, tuple):  # (file, line, "Skipped: reason")
        return str(longrepr[2])
    return str(longrepr)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(
    item: pytest.Item, call: pytest.CallInfo[None]
) -> Generator[None, pytest.TestReport, None]:
    """With ``CI=true``, turn a skip whose reason is not in :data:`ALLOWED_SKIPS` into a failure."""
    outcome = yield
    report: pytest.TestReport = outcome.get_result()
    if os.environ.get("CI", "").lower() != "true" or not report.skipped:
        return
    if hasattr(report, "wasxfail"):
        return
    reason = _skip_reason(report)
    if any(allowed in reason for allowed in ALLOWED_SKIPS):
        return
    report.outcome = "failed"
    report.longrepr = (
        f"skipped in CI ({reason}); a shipped feature must not skip there: add its dependency "
        "to the test extra, or its reason to ALLOWED_SKIPS in tests/conftest.py"
    )
