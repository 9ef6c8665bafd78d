"""Upload I/O and robot-simulation speed: bundle and bag write/read rates, sizes per minute, laser and controller.

Frames are synthetic shelf panoramas (coloured packs with text) scrolled as a robot at 0.5 m/s filming at
4 frames/s from 0.61 m would see them. Prints a markdown table and updates the "Upload I/O" section of
benchmarks/RESULTS.md.
Run: PYTHONPATH=. python benchmarks/upload_io.py [--seconds 60]
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import shutil
import statistics
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import cv2
import numpy as np
from _results import write_section

from retailmap.camera import CameraModel
from retailmap.geometry import GridFrame, Pose2D
from retailmap.maps import OccupancyGrid
from retailmap.sim.controller import ControllerParams, follow_path
from retailmap.sim.laser import LaserSimulator
from retailmap.sim.sensing import laser_sensor
from retailmap.upload.bundle import read_bundle
from retailmap.upload.bundle_writer import write_bundle
from retailmap.upload.records import Frame, PoseTrack, ScanSet
from retailmap.upload.rosbag import read_bag, write_bag

SECTION = "Upload I/O and robot simulation"
FPS = 4.0
SPEED = 0.5


def panorama(width: int, height: int, rng: np.random.Generator) -> np.ndarray:
    img = np.full((height, width, 3), 235, np.uint8)
    x = 0
    while x < width:
        w = int(rng.integers(40, 160))
        h = int(rng.integers(120, 220))
        for top in (20, 250):
            colour = tuple(int(c) for c in rng.integers(0, 255, 3))
            cv2.rectangle(img, (x, top + 220 - h), (x + w - 4, top + 220), colour, -1)
            cv2.putText(
                img,
                f"B{int(rng.integers(100))}",
                (x + 4, top + 220 - h // 2),
                cv2.FONT_HERSHEY_SIMPLEX,
                0.6,
                (255, 255, 255),
                2,
            )
        x += w
    cv2.rectangle(img, (0, 240), (width, 250), (60, 60, 60), -1)
    return img


def make_run(seconds: float, cam: CameraModel) -> tuple[np.ndarray, int, PoseTrack, ScanSet]:
    rng = np.random.default_rng(0)
    n = int(seconds * FPS)
    shift = int(SPEED / FPS / (2 * 0.61 * math.tan(cam.hfov / 2)) * cam.width)
    pano = panorama(cam.width + shift * n + 1, cam.height, rng)
    t = np.arange(0.0, seconds + 0.1, 0.1)
    poses = PoseTrack(t, np.stack([SPEED * t, np.zeros_like(t), np.zeros_like(t)], axis=1))
    angles = np.arange(541) * math.radians(0.5) - 0.75 * math.pi
    scans = ScanSet(t.copy(), angles, (2.0 + rng.random((t.size, angles.size))).astype(np.float32), 0.05, 20.0)
    return pano, shift, poses, scans


def frames(pano: np.ndarray, shift: int, n: int, cam: CameraModel) -> Iterator[Frame]:
    for i in range(n):
        yield Frame(i, i / FPS, np.ascontiguousarray(pano[:, i * shift : i * shift + cam.width]))


def dir_size(p: Path) -> int:
    return sum(f.stat().st_size for f in p.rglob("*") if f.is_file()) if p.is_dir() else p.stat().st_size


def timed(fn, repeat: int) -> float:  # type: ignore[no-untyped-def]
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        runs.append(time.perf_counter() - t0)
    return statistics.median(runs)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    cam = CameraModel()
    n = int(args.seconds * FPS)
    pano, shift, poses, scans = make_run(args.seconds, cam)
    rows: list[tuple[str, str]] = []
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)

        def wb() -> None:
            write_bundle(root / "bundle", frames(pano, shift, n, cam), poses, scans, cam, FPS)

        def wg() -> None:
            shutil.rmtree(root / "bag", ignore_errors=True)
            write_bag(root / "bag", frames(pano, shift, n, cam), poses, scans, cam)

        t_wb, t_wg = timed(wb, args.repeat), timed(wg, args.repeat)
        t_rb = timed(lambda: sum(1 for _ in read_bundle(root / "bundle").frames()), args.repeat)
        t_rg = timed(lambda: sum(1 for _ in read_bag(root / "bag").frames()), args.repeat)
        errs = [
            float(np.abs(f.image.astype(int) - g.image).mean())
            for f, g in zip(read_bundle(root / "bundle").frames(), frames(pano, shift, n, cam), strict=True)
        ]
        errg = [
            float(np.abs(f.image.astype(int) - g.image).mean())
            for f, g in zip(read_bag(root / "bag").frames(), frames(pano, shift, n, cam), strict=True)
        ]
        per_min = 60.0 / args.seconds / 1e6
        rows += [
            ("bundle write (frames/s)", f"{n / t_wb:.0f}"),
            ("bundle read + decode (frames/s)", f"{n / t_rb:.0f}"),
            ("bag write, JPEG q90 (frames/s)", f"{n / t_wg:.0f}"),
            ("bag read + decode (frames/s)", f"{n / t_rg:.0f}"),
            (
                "video.mp4 size per minute at 4 fps (MB)",
                f"{(root / 'bundle' / 'video.mp4').stat().st_size * per_min:.1f}",
            ),
            ("bundle size per minute (MB)", f"{dir_size(root / 'bundle') * per_min:.1f}"),
            ("bag size per minute (MB)", f"{dir_size(root / 'bag') * per_min:.1f}"),
            ("mp4v mean abs error (grey levels)", f"{statistics.median(errs):.2f}"),
            ("JPEG q90 mean abs error (grey levels)", f"{statistics.median(errg):.2f}"),
        ]
    # laser and controller on a 20 m x 12 m room with shelves
    h, w, res = 240, 400, 0.05
    d = np.zeros((h, w), np.int8)
    d[0, :] = d[-1, :] = d[:, 0] = d[:, -1] = 100
    for r0 in range(40, 200, 60):
        d[r0 : r0 + 20, 60:340] = 100
    laser = LaserSimulator(OccupancyGrid(d, GridFrame(res, Pose2D(0.0, 0.0, 0.0), h, w)))
    poses_l = [Pose2D(2.0 + 0.1 * k, 1.0 + 0.05 * k, 0.01 * k) for k in range(100)]
    t_scan = timed(lambda: [laser.scan(p, rng=1) for p in poses_l], args.repeat) / len(poses_l)
    y = 12.0 - 2.0 - 1.0 - 0.61  # along the top shelf's upper face
    path = np.stack([np.arange(2.0, 18.0, 0.1), np.full(160, y)], axis=1)
    t0 = time.perf_counter()
    traj = follow_path(path, laser_sensor(laser), ControllerParams())
    t_ctl = time.perf_counter() - t0
    rows += [
        ("laser scan, 541 beams, 20 m (ms)", f"{1000 * t_scan:.2f}"),
        ("controller: simulated s per wall s (10 Hz, 0.5 m/s)", f"{traj.stamps[-1] / t_ctl:.1f}"),
    ]
    table = "| measure | value |\n|---|---|\n" + "\n".join(f"| {a} | {b} |" for a, b in rows)
    print(table)
    machine = f"{platform.platform()}, {os.cpu_count()} CPUs, Python {platform.python_version()}"
    body = (
        f"`benchmarks/upload_io.py --seconds {args.seconds:g}`: {n} synthetic 640 x 480 frames "
        f"at 4 fps, medians of {args.repeat} runs. Machine: {machine}; {datetime.date.today()}.\n\n{table}\n"
    )
    write_section(SECTION, body)


if __name__ == "__main__":
    main()
