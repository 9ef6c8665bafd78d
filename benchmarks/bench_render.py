"""Simulator rendering speed: the frames of a model-store drive, render time against drive time.

The drive circles every shelving unit clockwise with the camera 0.61 m from each face (the paper's offset),
films at 4 frames/s at 0.5 m/s, and turns round the unit's corners on 0.61 m arcs (oblique views at the
end-stands). Prints a markdown table, writes the ``## Simulator rendering`` section of ``benchmarks/RESULTS.md``
and a contact sheet of 12 frames to ``benchmarks/images/sim_frames.png``.

Run from the repository root: ``python benchmarks/bench_render.py``.
"""

from __future__ import annotations

import datetime
import math
import os
import platform
import resource
import sys
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import write_section

from retailmap.camera import CameraModel
from retailmap.geometry import Pose2D
from retailmap.sim import Store, generate_store, preset
from retailmap.sim.render import FrameRenderer, render_run

HERE = Path(__file__).resolve().parent
OFFSET_M = 0.61
SPEED = 0.5
FPS = 4.0
SECTION = "Simulator rendering"
TILE = (256, 192)


def drive(store: Store, max_units: int | None = None) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Poses ``(N, 3)``, stamps ``(N,)`` and a label per frame of the clockwise drive round every unit."""
    step = SPEED / FPS
    poses: list[tuple[float, float, float]] = []
    labels: list[str] = []
    for unit in store.units[:max_units]:
        faces = [f for f in store.faces if f.unit_id == unit.id and not (unit.against_wall and len(f.sections) == 0)]
        for k, face in enumerate(faces):
            for a in np.arange(0.0, face.length_m, step):
                p = face.point(a) - OFFSET_M * face.normal
                poses.append((float(p[0]), float(p[1]), face.heading))
                labels.append(f"face {face.id}")
            nxt = faces[(k + 1) % len(faces)]
            if np.allclose(face.face_end, nxt.face_start):  # an outside corner: turn right round it
                turn = (nxt.heading - face.heading + math.pi) % (2 * math.pi) - math.pi
                n = max(1, round(abs(turn) * OFFSET_M / step))
                for j in range(n):
                    h = face.heading + turn * j / n
                    right = np.array([math.sin(h), -math.cos(h)])  # the camera looks at the corner
                    c = face.face_end - OFFSET_M * right
                    poses.append((float(c[0]), float(c[1]), h))
                    labels.append(f"corner {face.id}-{nxt.id}")
    stamps = np.arange(len(poses)) / FPS
    return np.array(poses), stamps, labels


def contact_sheet(frames: list[np.ndarray], labels: list[str], path: Path) -> int:
    """Write frames as a 4 x 3 grid of labelled tiles (PNG, OpenCV's strongest compression); returns the file size."""
    tiles = []
    for img, text in zip(frames, labels, strict=True):
        t = cv2.resize(img, TILE, interpolation=cv2.INTER_AREA)
        cv2.putText(t, text, (5, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(t, text, (5, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1, cv2.LINE_AA)
        tiles.append(t)
    rows = [np.hstack(tiles[i : i + 4]) for i in range(0, len(tiles), 4)]
    path.parent.mkdir(parents=True, exist_ok=True)
    # OpenCV, not Pillow: Pillow is no dependency of the package, and a benchmark must run on what `make` installs
    cv2.imwrite(str(path), np.vstack(rows), [cv2.IMWRITE_PNG_COMPRESSION, 9])
    return path.stat().st_size


def large_store_drive(units: int = 8) -> tuple[int, float, float]:
    """Frames, render time / drive time and peak memory (MB) of a drive round ``units`` units of the large preset."""
    store = generate_store(preset("large"), 0)
    poses, stamps, _ = drive(store, units)
    t0 = time.perf_counter()
    for _ in render_run(store, CameraModel(), poses, stamps, rng=0):
        pass
    total = time.perf_counter() - t0
    return len(poses), total / (len(poses) / FPS), resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main() -> None:
    store = generate_store(preset("model"), 0)
    camera = CameraModel()
    poses, stamps, labels = drive(store)
    n = len(poses)
    pick = set(np.linspace(0, n - 1, 10).round().astype(int).tolist())
    glass = store.glass[0]
    glass_face = store.faces[glass.side_id]
    target = glass_face.point((glass.start_m + glass.end_m) / 2) - OFFSET_M * glass_face.normal
    err = np.hypot(*(poses[:, :2] - target).T) + 10 * (np.abs(poses[:, 2] - glass_face.heading) > 1e-6)
    pick.add(int(np.argmin(err)))
    chosen: dict[int, np.ndarray] = {}
    per_frame = []
    t0 = time.perf_counter()
    last = t0
    for frame in render_run(store, camera, poses, stamps, rng=0):
        now = time.perf_counter()
        per_frame.append(now - last)
        last = now
        if frame.index in pick:
            chosen[frame.index] = frame.image
    total = time.perf_counter() - t0
    drive_s = n / FPS
    # the box: not on the drive (the controller would steer round it); one view to show it occludes the shelf
    ob = store.obstacle
    renderer = FrameRenderer(store, camera)
    geo = []
    for k in range(0, n, max(1, n // 60)):
        s = time.perf_counter()
        renderer.render_geometry(Pose2D(*poses[k]))
        geo.append(time.perf_counter() - s)
    sheet_frames = [chosen[k] for k in sorted(chosen)]
    sheet_labels = [f"{labels[k]} t={stamps[k]:.1f}s" for k in sorted(chosen)]
    if ob is not None:
        sheet_frames.append(renderer.render(Pose2D(ob.center[0], ob.center[1] + 0.8, 0.0), 0))
        sheet_labels.append("box in front of face 12")
    size = contact_sheet(sheet_frames[:12], sheet_labels[:12], HERE / "images" / "sim_frames.png")
    med = float(np.median(per_frame[1:]))
    n_large, ratio_large, rss = large_store_drive()
    rows = [
        ("frames (model store drive)", f"{n}"),
        ("drive time at 0.5 m/s, 4 frames/s", f"{drive_s:.1f} s"),
        ("render time, whole run (incl. atlases, photometric)", f"{total:.1f} s"),
        ("frames/s", f"{n / total:.1f}"),
        ("median time per frame", f"{1000 * med:.1f} ms"),
        ("median geometry only (no noise/blur/JPEG)", f"{1000 * float(np.median(geo)):.1f} ms"),
        ("**render time / drive time**", f"**{total / drive_s:.3f}**"),
        (f"large preset, drive round 8 units ({n_large} frames): render / drive time", f"{ratio_large:.3f}"),
        ("peak memory of the benchmark process (both stores)", f"{rss:.0f} MB"),
    ]
    table = "| quantity | value |\n|---|---|\n" + "\n".join(f"| {a} | {b} |" for a, b in rows)
    text = (
        f"Machine: {platform.platform()}, {os.cpu_count()} CPUs; {datetime.date.today().isoformat()}; "
        f"`python benchmarks/bench_render.py`.\n\n"
        f"Frames of a drive round every unit of `generate_store(preset('model'), 0)` (camera 0.61 m from each "
        f"face, {FPS:g} frames/s at {SPEED} m/s, quarter turns on 0.61 m arcs at the corners), streamed by "
        f"`retailmap.sim.render.render_run` with default `RenderParams` / `PhotometricParams`, 640 x 480.\n\n"
        f"{table}\n\nContact sheet (12 frames, {size // 1024} KB): `benchmarks/images/sim_frames.png` "
        f"(glass door on face {glass_face.id}). Load average (1, 5, 15 min) at the end: "
        + " / ".join(f"{v:.1f}" for v in os.getloadavg())
        + f" on {os.cpu_count()} CPUs.\n"
    )
    print(table)
    write_section(SECTION, text)


if __name__ == "__main__":
    main()
