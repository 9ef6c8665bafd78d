"""Hostile inputs and interruptions through the real CLI: every case of ``tests/hostile.py``, plus signals.

Simulates the model store (seed 0, 2 frames/s; or reuses one), then runs each
catalogue case as ``python -m retailmap ...`` in a subprocess under a memory limit (``RLIMIT_AS``) and a time
limit, and judges it as the test suite does (exit code, one error line naming the file or key, no traceback,
no library chatter, guarded files unchanged). Then interrupts ``process --workers 2`` with SIGINT to the
process group, SIGTERM and SIGKILL to the main process, and measures how long it takes to stop and whether
a worker survives; and loads large maps to state peak memory as a multiple of the input file.

Prints the tables and rewrites the ``## Hostile inputs and interruptions`` section of ``benchmarks/RESULTS.md``.
Run from the repository root: ``nice -n 10 python benchmarks/bench_hostile.py [--world SIM_DIR] [--real-run]``
(about 15 minutes on 2 idle cores; ``--world`` reuses a simulated store, ``--real-run`` processes it first).
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE.parent / "tests"))
sys.path.insert(0, str(HERE))

from _results import machine, write_section  # noqa: E402
from hostile import CASES, CLASSES, FAILURES, INTERRUPTION, World, judge, snapshot  # noqa: E402

MEMORY_LIMIT = 6 * 2**30  # address space per command: a blow-up fails here instead of eating the machine
TIME_LIMIT_S = 300.0
PY = [sys.executable, "-m", "retailmap"]


def _as_from_a_shell() -> None:
    """In the child: Ctrl-C back to its default (a job started with `&` inherits SIGINT ignored)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _limit_memory() -> None:
    _as_from_a_shell()
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def run_cli(argv: list[str], cwd: Path, timeout: float = TIME_LIMIT_S) -> tuple[int | None, str, float, float]:
    """Run the CLI; returns (exit code or None on timeout, stderr, seconds, peak RSS in MB)."""
    err_path = cwd / ".stderr.txt"
    with err_path.open("w") as err:
        t0 = time.monotonic()
        proc = subprocess.Popen(
            PY + argv, cwd=cwd, stdout=subprocess.DEVNULL, stderr=err, preexec_fn=_limit_memory, start_new_session=True
        )
        code: int | None = None
        rss = 0.0
        while True:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                code = os.waitstatus_to_exitcode(status)
                rss = usage.ru_maxrss / 1024
                break
            if time.monotonic() - t0 > timeout:
                os.killpg(proc.pid, signal.SIGKILL)
                os.wait4(proc.pid, 0)
                break
            time.sleep(0.05)
        seconds = time.monotonic() - t0
    text = err_path.read_text(errors="replace")
    err_path.unlink()
    return code, text, seconds, rss


def make_world(root: Path, sim: Path | None, real_run: bool) -> World:
    """Simulate the model store (or reuse ``sim``) and make the RUN_DIR the data-loss cases guard.

    With ``real_run`` the run is processed for a real RUN_DIR; otherwise a small stand-in (what the test suite
    uses) saves the processing time: the guarded folder only has to be an earlier RUN_DIR.
    """
    if sim is None:
        sim = root / "sim"
        code, err, secs, _ = run_cli(["simulate", "--out", str(sim), "--seed", "0", "--fps", "2"], root, 3600)
        if code != 0:
            raise SystemExit(f"simulate failed: {err[-2000:]}")
        print(f"simulated the model store in {secs:.0f} s", flush=True)
    run = root / "run"
    if real_run:
        argv = ["process", str(sim / "upload"), "--map", str(sim / "map.yaml"), "--catalog", str(sim / "planogram_db")]
        code, err, secs, _ = run_cli([*argv, "--out", str(run), "--workers", "2"], root, 3600)
        if code != 0:
            raise SystemExit(f"process failed: {err[-2000:]}")
        print(f"processed the run in {secs:.0f} s", flush=True)
    else:
        run.mkdir()
        (run / "departments.json").write_text('{"sides": [], "totals": {}}\n', encoding="utf-8")
        (run / "virtual_map.json").write_text('{"products": [], "objects": []}\n', encoding="utf-8")
        (run / "report.json").write_text('{"frames": {"used": 10}}\n', encoding="utf-8")
    return World(sim / "map.yaml", sim / "planogram_db", sim / "upload", sim / "upload_bag", sim / "truth.json", run)


def run_catalogue(world: World, root: Path) -> list[tuple[str, str, str | None, int | None, float, float]]:
    """Every catalogue case: (name, class, failure or None, exit code, seconds, peak RSS MB)."""
    rows = []
    for i, case in enumerate(CASES):
        scratch = root / f"case{i:02d}"
        scratch.mkdir()
        argv = case.build(world, scratch)
        before = snapshot(case, scratch)
        code, err, secs, rss = run_cli(argv, scratch)
        if code is None or code < 0 or "MemoryError" in err or "out of memory" in err:
            failure: str | None = "hang or memory blow-up"
        else:
            failure = judge(case, code, err, before, snapshot(case, scratch))
        rows.append((case.name, case.klass, failure, code, secs, rss))
        print(f"{case.name:45s} exit {code!s:>4} {secs:6.1f} s {rss:7.0f} MB  {failure or 'clean'}", flush=True)
        if failure:
            print("   " + err.strip().replace("\n", "\n   ")[-600:], flush=True)
        shutil.rmtree(scratch, ignore_errors=True)
    return rows


def _children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid and fields[0] != "Z":
                out.append(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def interrupt(world: World, root: Path, how: str, pool: str) -> tuple[str, int | None, float, int, str]:
    """Start `process --workers 2` with a ``pool`` of workers and signal it once they recognize.

    Worker processes are waited for by pid; threads have none, so there the progress bar (the first frame)
    is waited for. Returns (how and pool, exit code, seconds to stop, worker processes left alive, stderr lines).
    """
    out = root / f"int_{how}_{pool}"
    cfg = root / f"pool_{pool}.toml"
    cfg.write_text(f'[process]\npool = "{pool}"\n', encoding="utf-8")
    argv = ["process", str(world.bundle), "--map", str(world.map), "--catalog", str(world.catalog)]
    argv += ["--out", str(out), "--workers", "2", "--config", str(cfg)]
    err_path = root / f"int_{how}_{pool}.err"
    with err_path.open("w") as err:
        env = dict(os.environ, PYTHONFAULTHANDLER="1")  # a hang is diagnosed by SIGABRT: every thread's stack
        proc = subprocess.Popen(
            PY + argv,
            cwd=root,
            stdout=subprocess.DEVNULL,
            stderr=err,
            start_new_session=True,
            env=env,
            preexec_fn=_as_from_a_shell,
        )
        workers: list[int] = []
        t_start = time.monotonic()
        while time.monotonic() - t_start < 300 and proc.poll() is None:
            if pool == "threads":
                if "frames" in err_path.read_text(errors="replace"):
                    break
            else:
                workers = [c for c in _children(proc.pid) if b"spawn_main" in Path(f"/proc/{c}/cmdline").read_bytes()]
                if len(workers) >= 2:
                    break
            time.sleep(0.2)
        time.sleep(3.0)  # mid-frame
        t0 = time.monotonic()
        if how == "SIGINT to the group":
            os.killpg(proc.pid, signal.SIGINT)
        else:
            os.kill(proc.pid, signal.SIGTERM if how == "SIGTERM" else signal.SIGKILL)
        try:
            code: int | None = proc.wait(timeout=120)
        except subprocess.TimeoutExpired:
            code = None
            os.kill(proc.pid, signal.SIGABRT)
            time.sleep(3.0)
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            print(f"{how}: hung; thread dump:\n{err_path.read_text(errors='replace')[-6000:]}", flush=True)
        seconds = time.monotonic() - t0
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and any(_alive(w) for w in workers):
            time.sleep(0.1)
        left = sum(_alive(w) for w in workers)
        for w in workers:
            if _alive(w):
                os.kill(w, signal.SIGKILL)
    lines = [ln for ln in err_path.read_text().replace("\r", "\n").splitlines() if ln.strip() and "frames:" not in ln]
    return f"{how} ({pool})", code, seconds, left, " / ".join(lines)[:80]


def map_memory(root: Path, side: int) -> tuple[int, float, float, int | None]:
    """`map-info` on a side x side PGM: (side, file MB, peak RSS MB, exit code)."""
    folder = root / f"map{side}"
    folder.mkdir()
    pgm = folder / "m.pgm"
    with pgm.open("wb") as fh:
        fh.write(f"P5\n{side} {side}\n255\n".encode())
        row = bytes([254]) * side
        for _ in range(side):
            fh.write(row)
    (folder / "m.yaml").write_text(
        "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    code, _, _, rss = run_cli(["map-info", str(folder / "m.yaml")], folder)
    mb = pgm.stat().st_size / 2**20
    shutil.rmtree(folder)
    return side, mb, rss, code


def baseline_rss(root: Path) -> float:
    """Peak RSS of the CLI doing almost nothing (the interpreter and its imports)."""
    return run_cli(["--version"], root)[3]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--world", type=Path, help="reuse a `retailmap simulate --seed 0 --fps 2` output folder")
    parser.add_argument("--real-run", action="store_true", help="process the run for a real RUN_DIR (slower)")
    args = parser.parse_args()
    root = Path(tempfile.mkdtemp(prefix="bench_hostile_"))
    os.environ.setdefault("RETAILMAP_CACHE_DIR", str(root / "cache"))
    try:
        world = make_world(root, args.world, args.real_run)
        rows = run_catalogue(world, root)
        signals = [
            interrupt(world, root, how, pool)
            for pool in ("threads", "processes")
            for how in ("SIGINT to the group", "SIGTERM", "SIGKILL")
        ]
        base = baseline_rss(root)
        maps = [map_memory(root, side) for side in (4000, 10000, 10001)]
    finally:
        shutil.rmtree(root, ignore_errors=True)

    want = {"SIGINT to the group": 130, "SIGTERM": 143, "SIGKILL": -9}
    sig_fail = {
        how: (code != want[how.split(" (")[0]] or left > 0 or secs > 10) for how, code, secs, left, _ in signals
    }
    by_class: dict[str, Counter[str]] = {k: Counter() for k in CLASSES}
    for _, klass, failure, *_ in rows:
        by_class[klass]["tried"] += 1
        by_class[klass][failure or "clean"] += 1
    for failed in sig_fail.values():
        by_class[INTERRUPTION]["tried"] += 1
        by_class[INTERRUPTION]["hang or memory blow-up" if failed else "clean"] += 1
    total: Counter[str] = Counter()
    for c in by_class.values():
        total.update(c)

    head = "| class | tried | clean | " + " | ".join(FAILURES) + " |"
    lines = [head, "|" + "---|" * (3 + len(FAILURES))]
    for klass in (*CLASSES, "all"):
        c = total if klass == "all" else by_class[klass]
        name = f"**{klass}**" if klass == "all" else klass
        lines.append(f"| {name} | {c['tried']} | {c['clean']} | " + " | ".join(str(c[f]) for f in FAILURES) + " |")
    table = "\n".join(lines)
    sig_lines = ["| signal | exit code | seconds to stop | workers left | stderr |", "|---|---|---|---|---|"]
    for how, code, secs, left, line in signals:
        sig_lines.append(f"| {how} | {code} | {secs:.1f} | {left} | {line} |")
    map_lines = ["| map (cells) | PGM file MB | `map-info` exit | peak RSS MB | RSS above interpreter / file |"]
    map_lines.append("|---|---|---|---|---|")
    for side, mb, rss, code in maps:
        ratio = f"{(rss - base) / mb:.1f}x" if code == 0 else "refused"
        map_lines.append(f"| {side} x {side} | {mb:.0f} | {code} | {rss:.0f} | {ratio} |")
    failed = [(n, k, f, code) for n, k, f, code, *_ in rows if f]
    slowest = max(rows, key=lambda r: r[4])
    biggest = max(rows, key=lambda r: r[5])
    findings = [
        f"- {total['clean']} of {total['tried']} cases behaved as the README promises"
        + (": every failure class at 0." if total["clean"] == total["tried"] else "; failing:"),
        *[f"  - {n} ({k}): {f}, exit {code}" for n, k, f, code in failed],
        *[f"  - {how}: did not stop cleanly" for how, bad in sig_fail.items() if bad],
        f"- Slowest case: {slowest[0]} ({slowest[4]:.1f} s); largest peak RSS: {biggest[0]} ({biggest[5]:.0f} MB) "
        f"under a {MEMORY_LIMIT // 2**30} GB address-space limit per command.",
        f"- Interrupting `process --workers 2`: worst stop {max(s[2] for s in signals):.1f} s, "
        f"{sum(s[3] for s in signals)} workers left in total.",
        f"- Map memory: the interpreter with its imports peaks at {base:.0f} MB; maps above 10^8 cells are "
        "refused from the header, before decoding.",
    ]
    body = "\n".join(
        [
            machine() + f" Load average at the end: {os.getloadavg()[0]:.1f}.",
            "",
            f"`python benchmarks/bench_hostile.py`: {len(rows)} catalogue cases of `tests/hostile.py` run through the "
            "real CLI in subprocesses (memory-limited), plus three interruptions of `process --workers 2`. A case is "
            "clean when it exits with the promised code, prints exactly one error line naming the file or key (none "
            "on success), no traceback and no OpenCV/FFmpeg lines, and leaves its guarded files (upload, earlier "
            "RUN_DIR, the user's files) byte-for-byte unchanged.",
            "",
            table,
            "",
            "\n".join(sig_lines),
            "",
            "\n".join(map_lines),
            "",
            *findings,
        ]
    )
    print(body)
    write_section("Hostile inputs and interruptions", body)
    return 0 if total["clean"] == total["tried"] else 1


if __name__ == "__main__":
    sys.exit(main())
