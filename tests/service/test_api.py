"""The service over real HTTP on loopback: uploads, auth, status, files, hostile requests."""

from __future__ import annotations

import hashlib

from .svc import Server, ServiceWorld, upload, wait_done


def _files_under(folder):
    return {p for p in folder.rglob("*") if p.is_file()}


def test_bundle_upload_is_processed_and_its_files_served(server: Server, service_world: ServiceWorld):
    """A robot uploads a bundle tar: queued, then done, with progress and the RUN_DIR files downloadable."""
    robot = server.client(service_world.tokens["robot"])
    r = upload(robot, "model", service_world.bundle_tar)
    assert r.status_code == 202, r.text
    doc = r.json()
    assert doc["status"] == "queued" and len(doc["run_id"]) == 32
    final = wait_done(robot, doc["run_id"])
    assert final["status"] == "done", final
    assert final["progress"]["frames_total"] == final["progress"]["frames_done"] > 0
    files = final["links"]["files"]
    assert {"department_map.png", "departments.json", "report.json", "virtual_map.json"} <= set(files)
    png = robot.get(files["department_map.png"])
    assert png.status_code == 200 and png.content[:8] == b"\x89PNG\r\n\x1a\n"
    deps = robot.get(files["departments.json"]).json()
    assert any(side["departments"] for side in deps["sides"])


def test_mcap_upload_is_processed(server: Server, service_world: ServiceWorld):
    """An MCAP bag body is processed like a bundle."""
    admin = server.client(service_world.tokens["admin"])
    r = upload(admin, "model", service_world.mcap)
    assert r.status_code == 202, r.text
    assert wait_done(admin, r.json()["run_id"])["status"] == "done"


def test_tokens_and_roles(server: Server, service_world: ServiceWorld):
    """No token 401, unknown token 401, other store's robot 403, viewer may read but not upload."""
    body = service_world.bundle_tar
    assert upload(server.client(None), "model", body).status_code == 401
    assert upload(server.client("rm_not-a-token"), "model", body).status_code == 401
    assert upload(server.client(service_world.tokens["other_robot"]), "model", body).status_code == 403
    viewer = server.client(service_world.tokens["viewer"])
    assert upload(viewer, "model", body).status_code == 403
    assert viewer.get("/api/stores").json()[0]["name"] == "model"
    assert [s["name"] for s in viewer.get("/api/stores").json()] == ["model"]
    assert server.client(service_world.tokens["other_robot"]).get("/api/stores/model/runs").status_code == 403
    for r in (upload(server.client(None), "model", body), viewer.get("/api/runs/" + "0" * 32)):
        assert r.headers["content-type"].startswith("application/json")
        assert "Traceback" not in r.text


def test_hostile_uploads_get_the_right_4xx_and_write_nothing(server: Server, service_world: ServiceWorld):
    """Wrong checksum 422, truncated tar 422, oversized 413, bad names 404; nothing left in the data folder."""
    robot = server.client(service_world.tokens["robot"])
    jobs_dir = service_world.data / "jobs"
    before = _files_under(jobs_dir) if jobs_dir.exists() else set()
    body = service_world.bundle_tar
    assert upload(robot, "model", body, sha="0" * 64).status_code == 422
    assert upload(robot, "model", body, sha="xyz").status_code == 422
    truncated = body[: len(body) // 3]
    r = upload(robot, "model", truncated)
    # a truncated tar either fails the header check (422) or is queued and then fails as a job: never done
    assert r.status_code in (202, 422)
    if r.status_code == 202:
        assert wait_done(robot, r.json()["run_id"])["status"] == "failed"
    small = Server(service_world, "--max-upload-mb", "2").start()
    try:
        big = small.client(service_world.tokens["robot"])
        assert upload(big, "model", b"\x89MCAP0\r\n" + b"x" * 3_000_000).status_code == 413
    finally:
        small.kill()
    for path in ("/api/stores/..%2F..%2Fetc/runs", "/api/stores/nope/runs"):
        assert robot.post(
            path, content=b"x", headers={"X-Checksum-Sha256": hashlib.sha256(b"x").hexdigest()}
        ).status_code in (403, 404)
    for path in (
        "/api/runs/../../etc/passwd",
        "/api/runs/" + "0" * 32 + "/files/..%2F..%2Fstore.db",
        "/api/runs/" + "0" * 32 + "/files/.hidden",
    ):
        assert robot.get(path).status_code == 404
    leaked = {p for p in _files_under(service_world.db.parent) if "etc" in p.parts or p.name == "passwd"}
    assert not leaked
    after = _files_under(jobs_dir) if jobs_dir.exists() else set()
    assert all("upload.part" not in p.name for p in after - before)
