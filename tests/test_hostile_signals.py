"""Interruptions of the real CLI: Ctrl-C to the process group, SIGTERM and SIGKILL to `process` with 2 workers.

The command runs in a subprocess that leads its own process group (as a shell runs a job); the test waits
until both recognition workers exist, then signals. Promises: exit within seconds with one line and code
130 (SIGINT) / 143 (SIGTERM), no worker left alive, and the output folder not created.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

if not sys.platform.startswith("linux"):
    pytest.skip("process-tree checks read /proc", allow_module_level=True)

STOP_WITHIN_S = 15.0  # generous for a loaded 2-core machine; a hang is minutes


def _children(pid: int) -> list[int]:
    """Pids of the live (non-zombie) processes whose parent is ``pid``."""
    out = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if int(fields[1]) == pid and fields[0] != "Z":
            out.append(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _as_from_a_shell() -> None:
    """In the child: Ctrl-C back to its default.

    A test run started in the background (`pytest &`, CI runners) has SIGINT ignored, which children inherit;
    Python then installs no KeyboardInterrupt handler and the CLI, correctly for a background job, ignores
    Ctrl-C. The test is about a command started from an interactive shell.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(model_run: dict[str, Path], out: Path, pool: str) -> tuple[subprocess.Popen[str], list[int], Path]:
    """Start `retailmap process` with 2 workers of ``pool``; return it, its worker pids and its stderr file.

    Worker processes are waited for by pid; a pool of threads has no pids of its own, so there the first frame
    recognized (the progress bar on stderr) is waited for.
    """
    cfg = out.parent / f"pool_{pool}.toml"
    cfg.write_text(f'[process]\npool = "{pool}"\n', encoding="utf-8")
    cmd = [sys.executable, "-m", "retailmap", "process", str(model_run["bundle"]), "--map", str(model_run["map"])]
    cmd += ["--catalog", str(model_run["catalog"]), "--out", str(out), "--workers", "2", "--config", str(cfg)]
    env = dict(os.environ, PYTHONFAULTHANDLER="1")  # SIGABRT on a hang dumps every thread's stack
    err_path = out.parent / f"stderr_{pool}.txt"
    with err_path.open("w") as err:
        proc = subprocess.Popen(
            cmd,
            stdout=subprocess.DEVNULL,
            stderr=err,
            text=True,
            start_new_session=True,
            cwd=out.parent,
            env=env,
            preexec_fn=_as_from_a_shell,
        )
    deadline = time.monotonic() + 300.0  # the library may have to be built first
    workers: list[int] = []
    while time.monotonic() < deadline and proc.poll() is None:
        if pool == "threads":
            if "frames" in err_path.read_text(errors="replace"):
                break
        else:
            workers = [c for c in _children(proc.pid) if "spawn_main" in Path(f"/proc/{c}/cmdline").read_text()]
            if len(workers) >= 2:
                break
        time.sleep(0.2)
    if proc.poll() is not None or (pool == "processes" and len(workers) < 2):
        proc.kill()
        proc.wait()
        pytest.fail(f"process did not start recognizing: {err_path.read_text(errors='replace')[-500:]}")
    time.sleep(1.0)  # let them get into their initializer / a frame
    return proc, workers, err_path


def _stopped(proc: subprocess.Popen[str], workers: list[int], err_path: Path) -> tuple[int, str, float]:
    t0 = time.monotonic()
    try:
        proc.wait(timeout=STOP_WITHIN_S)
    except subprocess.TimeoutExpired:
        os.kill(proc.pid, signal.SIGABRT)
        time.sleep(3.0)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        pytest.fail(f"process did not exit within {STOP_WITHIN_S} s; its threads: {err_path.read_text()[-4000:]}")
    seconds = time.monotonic() - t0
    deadline = time.monotonic() + 5.0
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.1)
    assert not [w for w in workers if _alive(w)], "workers outlived the main process"
    return proc.returncode, err_path.read_text(errors="replace"), seconds


POOLS = pytest.mark.parametrize("pool", ["threads", "processes"])


@pytest.mark.slow  # ~15 s: a library build and two worker start-ups (bench_hostile.py runs it too)
@POOLS
def test_ctrl_c_stops_process_and_workers(model_run, tmp_path, pool):
    """SIGINT to the process group: exit 130 with one line `interrupted`, both workers gone, no RUN_DIR."""
    proc, workers, err_path = _start(model_run, tmp_path / "run", pool)
    os.killpg(proc.pid, signal.SIGINT)
    code, err, _ = _stopped(proc, workers, err_path)
    lines = [ln for ln in err.replace("\r", "\n").splitlines() if ln.strip() and "frames:" not in ln]
    assert code == 130, err[-500:]
    assert lines == ["retailmap process: interrupted"], err[-500:]
    assert not (tmp_path / "run").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".run.")]


@pytest.mark.slow
@POOLS
def test_sigterm_stops_process_and_workers(model_run, tmp_path, pool):
    """SIGTERM to the main process only: exit 143 with one line `terminated`, and the workers follow."""
    proc, workers, err_path = _start(model_run, tmp_path / "run", pool)
    os.kill(proc.pid, signal.SIGTERM)
    code, err, _ = _stopped(proc, workers, err_path)
    lines = [ln for ln in err.replace("\r", "\n").splitlines() if ln.strip() and "frames:" not in ln]
    assert code == 143, err[-500:]
    assert lines == ["retailmap process: terminated"], err[-500:]
    assert not (tmp_path / "run").exists()


@pytest.mark.slow
@POOLS
def test_sigkill_of_main_process_takes_the_workers(model_run, tmp_path, pool):
    """SIGKILL of the main process (no cleanup possible there): the kernel ends the workers too."""
    proc, workers, err_path = _start(model_run, tmp_path / "run", pool)
    os.kill(proc.pid, signal.SIGKILL)
    code, _, _ = _stopped(proc, workers, err_path)
    assert code == -signal.SIGKILL
