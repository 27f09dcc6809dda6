"""Fixtures shared by the whole test suite."""

from __future__ import annotations

from pathlib import Path

import pytest

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
"""The external data folder (``../shared/data`` next to the repository); never copied into it."""


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """Path to the external real-data folder; skips the test when the folder is absent."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"external data folder not found: {SHARED_DATA}")
    return SHARED_DATA
