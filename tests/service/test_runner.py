"""Run progress: a phase before the frames ("loading library", not "0 / 0 frames"), then frames done / total."""

from retailmap.memory.db import open_db
from retailmap.service import jobs
from retailmap.service.api import job_document
from retailmap.service.runner import PHASE_FRAMES, PHASE_LOADING, Progress, read_progress, write_progress
from retailmap.service.settings import ServiceParams
from retailmap.service.state import ServiceState


def test_progress_file_round_trip(tmp_path):
    """The phase is written and read back; no file is no phase; an old file without one is in the frames phase."""
    path = tmp_path / "progress.json"
    assert read_progress(path) == Progress("", 0, 0)
    write_progress(path, 0, 0, PHASE_LOADING)
    assert read_progress(path) == Progress(PHASE_LOADING, 0, 0) and read_progress(path).text == "loading library"
    write_progress(path, 12, 300)
    assert read_progress(path) == Progress(PHASE_FRAMES, 12, 300) and read_progress(path).text == "12 / 300 frames"
    path.write_text('{"frames_done": 3, "frames_total": 4}')
    assert read_progress(path).text == "3 / 4 frames"


def test_job_document_says_what_the_job_is_doing(tmp_path):
    """Queued says queued; running before any frame says loading library; then frames; failed says failed."""
    conn = open_db(tmp_path / "db.sqlite")
    conn.execute("INSERT INTO service_stores VALUES ('s1', 'm.yaml', 'cat', '2026-01-01')")
    st = ServiceState(ServiceParams(), tmp_path / "data", lambda: conn)
    job = jobs.enqueue(conn, jobs.new_job_id(), "s1", "jobs/x", "run.mcap", "0" * 64, 10)
    folder = st.job_folder(job.id)
    folder.mkdir(parents=True)

    def progress():
        return job_document(jobs.get(conn, job.id), st)["progress"]

    assert progress()["text"] == "queued"
    assert jobs.claim_next(conn).id == job.id
    assert progress() == {"phase": PHASE_LOADING, "frames_done": 0, "frames_total": 0, "text": "loading library"}
    write_progress(folder / "progress.json", 0, 0, PHASE_LOADING)
    assert progress()["text"] == "loading library"
    write_progress(folder / "progress.json", 5, 40)
    assert progress() == {"phase": PHASE_FRAMES, "frames_done": 5, "frames_total": 40, "text": "5 / 40 frames"}
    jobs.fail(conn, job.id, "no frame placed on a shelf")
    assert progress()["text"] == "failed"
    conn.close()
