"""Shared fixtures: where the real data lives, small worlds built in code."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
TEST_DATA = Path(__file__).parent / "data"


def shared_data_dir() -> Path:
    """``../shared/data`` beside the checkout (or ``$RETAILMAP_SHARED_DATA``)."""
    return Path(os.environ.get("RETAILMAP_SHARED_DATA", REPO.parent / "shared" / "data"))


@pytest.fixture(scope="session")
def shared_data() -> Path:
    path = shared_data_dir()
    if not path.is_dir():
        pytest.fail(f"shared data folder not found at {path}; set RETAILMAP_SHARED_DATA")
    return path
