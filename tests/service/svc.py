"""Helpers of the service tests: short runs of the model store, a live server, uploads."""

from __future__ import annotations

import hashlib
import io
import os
import signal
import socket
import subprocess
import sys
import tarfile
import time
from dataclasses import dataclass
from itertools import islice
from pathlib import Path

import httpx

from retailmap.upload.any_upload import read_upload
from retailmap.upload.bundle_writer import write_bundle
from retailmap.upload.records import Frame
from retailmap.upload.rosbag_writer import write_bag

#: Frames of the 2 frames/s model-store run (seed 0) that the short runs keep: 36-47 and 82-119 film shelves.
CLIP = (36, 42)


def clip_upload(bundle: Path, out: Path, first: int, stop: int, *, bag: bool = False) -> Path:
    """Frames ``first..stop-1`` of a bundle as a new bundle folder (or an MCAP bag file with ``bag``)."""
    up = read_upload(bundle)
    frames = (Frame(i, f.stamp, f.image) for i, f in enumerate(islice(up.frames(), first, stop)))
    if bag:
        folder = write_bag(out, frames, up.poses, up.scans, up.camera)
        return next(Path(folder).glob("*.mcap"))
    write_bundle(out, frames, up.poses, up.scans, up.camera, fps=2.0)
    return out


def tar_bytes(folder: Path) -> bytes:
    """A folder as an uncompressed tar (member names start with the folder's name)."""
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w") as tar:
        tar.add(folder, arcname=folder.name)
    return buf.getvalue()


@dataclass(frozen=True)
class ServiceWorld:
    """A registered store with tokens, and upload bodies of a short run."""

    db: Path
    data: Path
    map: Path
    catalog: Path
    truth: Path
    bundle_tar: bytes
    mcap: bytes
    tokens: dict[str, str]


def cli(*args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    """Run the real ``retailmap`` command line."""
    return subprocess.run(
        [sys.executable, "-m", "retailmap", *args], capture_output=True, text=True, check=check, timeout=120
    )


#: The tokens a world holds: key -> ``token create`` arguments.
TOKENS = {
    "robot": ("--store", "model", "--role", "robot"),
    "viewer": ("--store", "model", "--role", "viewer"),
    "other_robot": ("--store", "other", "--role", "robot"),
    "admin": ("--role", "admin"),
}


def register_world(root: Path, map_yaml: Path, catalog: Path, truth: Path, bundle: Path) -> ServiceWorld:
    """Stores ``model`` and ``other`` (same map and catalog) with a token of each kind, and a short run's bodies."""
    short = clip_upload(bundle, root / "short_run", *CLIP)
    mcap = clip_upload(bundle, root / "short_bag", *CLIP, bag=True)
    db = root / "store.db"
    for store in ("model", "other"):
        cli("store", "add", "--db", str(db), "--store", store, "--map", str(map_yaml), "--catalog", str(catalog))
    tokens = {key: cli("token", "create", "--db", str(db), *args).stdout.strip() for key, args in TOKENS.items()}
    return ServiceWorld(db, root / "data", map_yaml, catalog, truth, tar_bytes(short), mcap.read_bytes(), tokens)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Server:
    """``retailmap serve`` in its own process group on a free loopback port."""

    def __init__(self, world: ServiceWorld, *extra: str, workers: int = 2) -> None:
        self.world, self.extra, self.workers = world, extra, workers
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc: subprocess.Popen[bytes] | None = None
        self._clients: list[httpx.Client] = []

    def start(self) -> Server:
        cmd = [
            sys.executable,
            "-m",
            "retailmap",
            "serve",
            "--db",
            str(self.world.db),
            "--data",
            str(self.world.data),
            "--port",
            str(self.port),
            "--workers",
            str(self.workers),
            *self.extra,
        ]
        with (self.world.db.parent / f"serve-{self.port}.log").open("ab") as log:
            self.proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=log)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"server exited with {self.proc.returncode}")
            try:
                httpx.get(self.url + "/login", timeout=1)
                return self
            except httpx.HTTPError:
                time.sleep(0.2)
        raise RuntimeError("server did not start within 60 s")

    def kill(self, sig: int = signal.SIGKILL) -> None:
        for c in self._clients:
            c.close()
        self._clients.clear()
        if self.proc is not None and self.proc.poll() is None:
            os.killpg(self.proc.pid, sig)
            self.proc.wait(timeout=30)

    def client(self, token: str | None) -> httpx.Client:
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        client = httpx.Client(base_url=self.url, headers=headers, timeout=60)
        self._clients.append(client)  # closed by kill()
        return client


def upload(client: httpx.Client, store: str, body: bytes, sha: str | None = None) -> httpx.Response:
    """POST a run with its checksum header."""
    return client.post(
        f"/api/stores/{store}/runs",
        content=body,
        headers={
            "Content-Type": "application/octet-stream",
            "X-Checksum-Sha256": sha or hashlib.sha256(body).hexdigest(),
        },
    )


def wait_done(client: httpx.Client, run_id: str, timeout_s: float = 240) -> dict[str, object]:
    """Poll a run until it is done or failed."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        doc = client.get(f"/api/runs/{run_id}").json()
        if doc["status"] in ("done", "failed"):
            return doc
        time.sleep(0.3)
    raise AssertionError(f"run {run_id} not finished within {timeout_s} s")
