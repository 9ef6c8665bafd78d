"""Fixtures of the service tests: a registered store with tokens and short runs, a live server."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from .svc import CLIP, Server, ServiceWorld, cli, clip_upload, tar_bytes


@pytest.fixture(scope="session")
def service_world(model_run: dict[str, Path], tmp_path_factory: pytest.TempPathFactory) -> ServiceWorld:
    root = tmp_path_factory.mktemp("service")
    short = clip_upload(model_run["bundle"], root / "short_run", *CLIP)
    mcap = clip_upload(model_run["bundle"], root / "short_bag", *CLIP, bag=True)
    db, data = root / "store.db", root / "data"
    cli(
        "store",
        "add",
        "--db",
        str(db),
        "--store",
        "model",
        "--map",
        str(model_run["map"]),
        "--catalog",
        str(model_run["catalog"]),
    )
    cli(
        "store",
        "add",
        "--db",
        str(db),
        "--store",
        "other",
        "--map",
        str(model_run["map"]),
        "--catalog",
        str(model_run["catalog"]),
    )
    tokens = {}
    for key, args in {
        "robot": ("--store", "model", "--role", "robot"),
        "viewer": ("--store", "model", "--role", "viewer"),
        "other_robot": ("--store", "other", "--role", "robot"),
        "admin": ("--role", "admin"),
    }.items():
        tokens[key] = cli("token", "create", "--db", str(db), *args).stdout.strip()
    return ServiceWorld(
        db,
        data,
        model_run["map"],
        model_run["catalog"],
        model_run["truth"],
        tar_bytes(short),
        mcap.read_bytes(),
        tokens,
    )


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
