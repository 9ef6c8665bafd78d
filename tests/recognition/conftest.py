from __future__ import annotations

import pytest

from retailmap.recognition import build_library

from .synth import PARAMS, PPM, write_catalog


@pytest.fixture(scope="session")
def synth_catalog(tmp_path_factory):
    return write_catalog(tmp_path_factory.mktemp("synth_catalog"))


@pytest.fixture(scope="session")
def synth_library(synth_catalog):
    return build_library(synth_catalog, PARAMS, pixels_per_metre=PPM, cache=False)
