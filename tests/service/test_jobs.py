"""The job queue in the store database: a job's life, recovery after a crash, one claim per job."""

import threading

import pytest

from retailmap.memory.db import open_db
from retailmap.service import bridge, jobs


@pytest.fixture
def conn(tmp_path):
    c = open_db(tmp_path / "db.sqlite")
    c.execute("INSERT INTO service_stores VALUES ('s1', 'm.yaml', 'cat', '2026-01-01')")
    yield c
    c.close()


def _queue(conn, n):
    return [jobs.enqueue(conn, jobs.new_job_id(), "s1", f"jobs/{i}", "run.mcap", "0" * 64, 10) for i in range(n)]


def test_job_life_queued_running_done(conn):
    """A job goes queued -> running -> done once; a second finish changes nothing."""
    (job,) = _queue(conn, 1)
    assert job.status is jobs.JobStatus.QUEUED
    claimed = jobs.claim_next(conn)
    assert claimed is not None and claimed.id == job.id and claimed.status is jobs.JobStatus.RUNNING
    assert claimed.attempts == 1
    assert jobs.claim_next(conn) is None
    assert jobs.finish(conn, job.id, "7") and not jobs.finish(conn, job.id, "8")
    assert jobs.get(conn, job.id).history_run == "7"


def test_recover_requeues_jobs_cut_off_by_a_crash(conn):
    """Running jobs go back to queued at start; done and failed ones stay."""
    a, b, c = _queue(conn, 3)
    for _ in range(3):
        jobs.claim_next(conn)
    jobs.finish(conn, a.id, None)
    jobs.fail(conn, b.id, "bad\nupload")
    assert jobs.recover(conn) == 1
    assert jobs.get(conn, c.id).status is jobs.JobStatus.QUEUED
    assert jobs.get(conn, b.id).error == "bad upload"
    assert jobs.counts(conn) == {"queued": 1, "running": 0, "done": 1, "failed": 1}


def test_two_dispatchers_never_claim_the_same_job(tmp_path):
    """Concurrent claimers on separate connections: every job claimed exactly once."""
    path = tmp_path / "db.sqlite"
    c = open_db(path)
    c.execute("INSERT INTO service_stores VALUES ('s1', 'm.yaml', 'cat', '2026-01-01')")
    _queue(c, 40)
    claimed: list[str] = []
    lock = threading.Lock()

    def worker():
        mine = bridge.connect(path)
        while (job := jobs.claim_next(mine)) is not None:
            with lock:
                claimed.append(job.id)
        mine.close()

    threads = [threading.Thread(target=worker) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(claimed) == 40 and len(set(claimed)) == 40
