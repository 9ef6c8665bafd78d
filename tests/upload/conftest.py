"""Fixtures of the upload tests."""

from __future__ import annotations

import pytest
from upload_fixtures import Run, make_run


@pytest.fixture(scope="module")
def run() -> Run:
    return make_run()
