"""Faults and load on loopback, bounded in count and time: kill -9 mid-job, concurrent uploads."""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from retailmap.memory.db import open_db

from .svc import Server, ServiceWorld, upload, wait_done


def _history(world: ServiceWorld) -> list[int]:
    """Ids of the runs the store memory holds for the model store."""
    conn = open_db(world.db)
    try:
        rows = conn.execute("SELECT r.id FROM runs r JOIN stores s ON s.id = r.store_id WHERE s.name = 'model'")
        return [int(r[0]) for r in rows]
    finally:
        conn.close()


def test_kill_9_mid_job_and_restart_completes_the_job(service_world: ServiceWorld, short_bodies):
    """The server dies (SIGKILL to its process group) while a job runs; after a restart the job completes once."""
    srv = Server(service_world, workers=1).start()
    try:
        robot = srv.client(service_world.tokens["robot"])
        run_id = upload(robot, "model", short_bodies[-1]).json()["run_id"]
        deadline = time.monotonic() + 300
        while robot.get(f"/api/runs/{run_id}").json()["status"] != "running":
            assert time.monotonic() < deadline, "job never started"
            time.sleep(0.2)
        srv.kill()
    finally:
        srv.kill()
    runs_before = len(_history(service_world))
    srv2 = Server(service_world, workers=1).start()
    try:
        robot = srv2.client(service_world.tokens["robot"])
        doc = wait_done(robot, run_id, timeout_s=400)
        assert doc["status"] == "done", doc
        assert doc["attempts"] == 2  # cut off once, run again once
    finally:
        srv2.kill()
    assert len(_history(service_world)) == runs_before + 1


def _concurrent(world: ServiceWorld, bodies: list[bytes], workers: int) -> None:
    srv = Server(world, workers=workers).start()
    try:
        robot = srv.client(world.tokens["robot"])
        with ThreadPoolExecutor(len(bodies)) as pool:
            answers = list(pool.map(lambda b: upload(srv.client(world.tokens["robot"]), "model", b), bodies))
        assert [a.status_code for a in answers] == [202] * len(bodies)
        ids = [a.json()["run_id"] for a in answers]
        assert len(set(ids)) == len(ids)
        docs = [wait_done(robot, i, timeout_s=120 * len(bodies)) for i in ids]
        assert [d["status"] for d in docs] == ["done"] * len(ids)
        assert [d["attempts"] for d in docs] == [1] * len(ids)  # processed exactly once each
    finally:
        srv.kill()


def test_concurrent_uploads_each_processed_once(service_world: ServiceWorld, short_bodies):
    """Four uploads at once, two workers: all accepted, all done, each run once."""
    _concurrent(service_world, short_bodies[:4], workers=2)


@pytest.mark.slow
def test_twenty_concurrent_uploads_each_processed_once(service_world: ServiceWorld, short_bodies):
    """Twenty uploads at once (the issue's load test): all accepted, all done, each run once."""
    _concurrent(service_world, short_bodies, workers=2)
