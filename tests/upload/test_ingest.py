"""Ingest: per-frame pose and shelf range, and every skipped frame counted with its reason."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from retailmap.camera import CameraModel
from retailmap.upload.ingest import IngestParams, SkipReason, iter_frames, plan_frames, sharpness
from retailmap.upload.records import Frame, PoseTrack, ScanSet, Upload


def make_upload() -> Upload:
    """Frames every 0.5 s from 0; poses 1-4 s and 6-10 s; no laser returns 7-8 s; frame 18 is flat grey."""
    cam = CameraModel(width=64, height=48, fx=55.0, fy=55.0, cx=31.5, cy=23.5)
    rng = np.random.default_rng(0)
    textured = (rng.random((48, 64, 3)) * 255).astype(np.uint8)
    stamps = 0.5 * np.arange(20)

    def frames() -> Iterator[Frame]:
        for i, t in enumerate(stamps):
            img = np.full_like(textured, 128) if i == 18 else textured
            yield Frame(i, float(t), img)

    pt = np.concatenate([np.arange(1.0, 4.01, 0.1), np.arange(6.0, 10.01, 0.1)])
    poses = PoseTrack(pt, np.stack([0.5 * pt, np.zeros_like(pt), np.zeros_like(pt)], axis=1))
    st = np.arange(0.0, 10.01, 0.1)
    ranges = np.full((st.size, 181), 0.61, np.float32)
    ranges[(st > 6.9) & (st < 8.1)] = np.inf
    scans = ScanSet.from_increment(st, -math.pi / 2, math.pi / 180, ranges, 0.05, 20.0)
    return Upload(cam, poses, scans, frames, stamps.size, stamps, Path("memory"), {})


def test_plan_assigns_poses_ranges_and_skip_reasons() -> None:
    """Frames before the poses, in the pose gap and without returns are skipped with the right reason."""
    plan = plan_frames(make_upload())
    reasons = dict(enumerate(plan.skip))
    assert reasons[0] == reasons[1] == SkipReason.OUTSIDE_POSE_SPAN  # t = 0, 0.5
    assert reasons[2] is None and plan.poses[2] == pytest.approx([0.5, 0.0, 0.0])
    assert reasons[9] == SkipReason.POSE_GAP  # t = 4.5
    assert reasons[14] == reasons[15] == SkipReason.NO_RANGE  # t = 7, 7.5
    assert plan.ranges[12] == pytest.approx(0.61)
    assert plan.counts() == {"outside_pose_span": 2, "pose_gap": 3, "no_range": 3}


def test_iter_frames_yields_every_frame_and_flags_blur() -> None:
    """Every frame is yielded once; a featureless frame is skipped as blurred; counts add up to the total."""
    up = make_upload()
    items = list(iter_frames(up, params=IngestParams(min_sharpness=5.0)))
    assert [it.frame.index for it in items] == list(range(20))
    assert items[18].skip == SkipReason.BLURRED and items[18].sharpness == pytest.approx(0.0)
    counts = Counter(it.skip.value if it.skip else "used" for it in items)
    assert counts == {"used": 11, "outside_pose_span": 2, "pose_gap": 3, "no_range": 3, "blurred": 1}
    used = [it for it in items if it.skip is None]
    assert all(it.pose is not None and it.range_m == pytest.approx(0.61) for it in used)


def test_sharpness_orders_blur() -> None:
    """Blurring an image lowers its sharpness."""
    import cv2

    img = (np.random.default_rng(1).random((48, 64, 3)) * 255).astype(np.uint8)
    assert sharpness(cv2.GaussianBlur(img, (0, 0), 2)) < 0.1 * sharpness(img)
