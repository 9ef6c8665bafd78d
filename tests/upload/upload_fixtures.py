"""A small synthetic run (smooth textured frames, a curved pose track, scans) for the upload tests."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import cv2
import numpy as np

from retailmap.camera import CameraModel
from retailmap.upload.records import Frame, PoseTrack, ScanSet


@dataclass(frozen=True)
class Run:
    camera: CameraModel
    frames: Callable[[], Iterator[Frame]]
    n_frames: int
    poses: PoseTrack
    scans: ScanSet


def make_run(n_frames: int = 12, width: int = 320, height: int = 240, seed: int = 0) -> Run:
    rng = np.random.default_rng(seed)
    # smooth texture: codecs keep it within a few grey levels, like shelf imagery seen from 0.6 m
    base = cv2.GaussianBlur((rng.random((height, width + 8 * n_frames, 3)) * 255).astype(np.uint8), (0, 0), 3)
    cam = CameraModel(width=width, height=height, fx=277.0, fy=277.0, cx=(width - 1) / 2, cy=(height - 1) / 2)

    def frames() -> Iterator[Frame]:
        for i in range(n_frames):
            yield Frame(i, 10.0 + 0.25 * i, np.ascontiguousarray(base[:, 8 * i : 8 * i + width]))

    t = 9.5 + 0.05 * np.arange(80)
    poses = PoseTrack(t, np.stack([0.4 * t, np.sin(t), np.linspace(-3.0, 3.0, t.size)], axis=1))
    st = 9.6 + 0.1 * np.arange(40)
    ranges = (1.0 + rng.random((st.size, 181)) * 4).astype(np.float32)
    scans = ScanSet.from_increment(st, -np.pi / 2, np.pi / 180, ranges, 0.05, 20.0)
    return Run(cam, frames, n_frames, poses, scans)
