"""Fixtures of the service tests: a registered store with tokens and short runs, a live server."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from .svc import Server, ServiceWorld, clip_upload, register_world, tar_bytes


@pytest.fixture(scope="session")
def service_world(model_run: dict[str, Path], tmp_path_factory: pytest.TempPathFactory) -> ServiceWorld:
    root = tmp_path_factory.mktemp("service")
    return register_world(root, model_run["map"], model_run["catalog"], model_run["truth"], model_run["bundle"])


@pytest.fixture(scope="session")
def short_bodies(model_run: dict[str, Path], tmp_path_factory: pytest.TempPathFactory) -> list[bytes]:
    """Twenty bundle tars of different 4-frame stretches of the run (distinct results, cheap to process)."""
    root = tmp_path_factory.mktemp("short_runs")
    first = 84  # frames 82-119 of the seed-0 run film shelves too (see CLIP)
    return [
        tar_bytes(clip_upload(model_run["bundle"], root / f"run{i:02d}", first + i, first + i + 4)) for i in range(20)
    ]


@pytest.fixture
def server(service_world: ServiceWorld) -> Iterator[Server]:
    srv = Server(service_world).start()
    yield srv
    srv.kill()
