"""Bags: rosbag2 MCAP and ROS1 bags read back to the same upload as the bundle; missing topics are named."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from upload_fixtures import Run

from retailmap.camera import CameraModel, MountPose
from retailmap.errors import UploadError
from retailmap.upload.bundle import read_bundle
from retailmap.upload.bundle_writer import write_bundle
from retailmap.upload.rosbag import BagTopics, read_bag, write_bag


@pytest.fixture(scope="module")
def paths(run: Run, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("bags")
    write_bundle(root / "bundle", run.frames(), run.poses, run.scans, run.camera, fps=4.0)
    write_bag(root / "run_bag", run.frames(), run.poses, run.scans, run.camera)
    write_bag(root / "run.bag", run.frames(), run.poses, run.scans, run.camera)
    return {"bundle": root / "bundle", "bag2": root / "run_bag", "bag1": root / "run.bag"}


@pytest.mark.parametrize("kind", ["bag2", "bag1"])
def test_bag_matches_bundle(run: Run, paths: dict[str, Path], kind: str) -> None:
    """A bag reads back to the same camera, poses, scans and stamps as the bundle, frames within JPEG tolerance."""
    bag = read_bag(paths[kind])
    bun = read_bundle(paths["bundle"])
    assert bag.camera == bun.camera == run.camera
    np.testing.assert_allclose(bag.poses.stamps, bun.poses.stamps, atol=1e-9)
    np.testing.assert_allclose(bag.poses.poses, bun.poses.poses, atol=1e-6)
    np.testing.assert_allclose(bag.scans.stamps, bun.scans.stamps, atol=1e-9)
    np.testing.assert_allclose(bag.scans.angles, bun.scans.angles, atol=1e-6)
    np.testing.assert_array_equal(bag.scans.ranges, bun.scans.ranges)
    assert bag.frame_count == bun.frame_count == run.n_frames
    np.testing.assert_allclose(bag.frame_stamps, bun.frame_stamps, atol=1e-9)
    n = 0
    for fb, fv, orig in zip(bag.frames(), bun.frames(), run.frames(), strict=True):
        assert fb.index == fv.index and fb.stamp == pytest.approx(fv.stamp, abs=1e-9)
        assert np.abs(fb.image.astype(int) - orig.image).mean() < 3.0
        assert np.abs(fb.image.astype(int) - fv.image).mean() < 5.0
        n += 1
    assert n == run.n_frames


def test_mcap_storage_file_is_accepted(paths: dict[str, Path]) -> None:
    """Pointing at the .mcap file inside a rosbag2 folder reads the bag; the folder has no temporary names."""
    files = sorted(p.name for p in paths["bag2"].iterdir())
    assert files == ["metadata.yaml", "run_bag.mcap"]
    assert read_bag(paths["bag2"] / "run_bag.mcap").frame_count == 12


def test_missing_topics_are_listed(paths: dict[str, Path]) -> None:
    """Asking for topics the bag lacks names them and lists what the bag has."""
    with pytest.raises(UploadError, match=r"missing topic\(s\) /odom_pose; the bag has /amcl_pose \(geometry_msgs"):
        read_bag(paths["bag2"], BagTopics(pose="/odom_pose"))


def test_camera_override_without_camera_topics(run: Run, paths: dict[str, Path]) -> None:
    """With a camera model given, camera_info and tf_static are not needed and the given model is used."""
    cam = CameraModel(width=run.camera.width, height=run.camera.height, fx=300.0, fy=300.0, mount=MountPose(z=0.5))
    up = read_bag(paths["bag2"], BagTopics(camera_info="/nope", tf_static="/nope"), camera=cam)
    assert up.camera == cam


def test_not_a_bag(tmp_path: Path) -> None:
    """A path that is not a bag gives an UploadError naming it."""
    (tmp_path / "x.bag").write_bytes(b"not a bag at all")
    with pytest.raises(UploadError, match=r"x\.bag: cannot be read as a bag"):
        read_bag(tmp_path / "x.bag")
    with pytest.raises(UploadError, match="bag not found"):
        read_bag(tmp_path / "missing")
