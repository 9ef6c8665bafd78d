"""Bundle folder: write -> read round trip and the errors bad bundles raise."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from upload_fixtures import Run, make_run

from retailmap.errors import UploadError
from retailmap.upload.bundle import read_bundle
from retailmap.upload.bundle_writer import write_bundle


@pytest.fixture(scope="module")
def bundle(run: Run, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("bundle") / "run"
    info = write_bundle(out, run.frames(), run.poses, run.scans, run.camera, fps=4.0, metadata={"seed": 3})
    assert info.frame_count == run.n_frames and info.video.name == "video.mp4"
    return out


def _copy(bundle: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "b"
    shutil.copytree(bundle, dst)
    return dst


def test_round_trip(run: Run, bundle: Path) -> None:
    """Poses, scans and camera read back exactly (to file precision); frames within video tolerance."""
    up = read_bundle(bundle)
    assert up.camera == run.camera
    np.testing.assert_allclose(up.poses.stamps, run.poses.stamps, atol=1e-9)
    np.testing.assert_allclose(up.poses.poses, run.poses.poses, atol=1e-6)
    np.testing.assert_array_equal(up.scans.ranges, run.scans.ranges)
    np.testing.assert_allclose(up.scans.angles, run.scans.angles)
    assert (up.scans.range_min, up.scans.range_max) == (run.scans.range_min, run.scans.range_max)
    assert up.frame_count == run.n_frames and up.metadata["metadata"] == {"seed": 3}
    got = list(up.frames())
    assert [f.index for f in got] == list(range(run.n_frames))
    for f, g in zip(got, run.frames(), strict=True):
        assert f.stamp == pytest.approx(g.stamp, abs=1e-9)
        assert f.image.shape == g.image.shape and f.image.dtype == np.uint8
        assert np.abs(f.image.astype(int) - g.image).mean() < 4.0
    np.testing.assert_allclose(up.frame_stamps, [f.stamp for f in got])


def test_no_temporary_files_left(bundle: Path) -> None:
    """A finished bundle holds exactly its files, no temporary names."""
    names = sorted(p.name for p in bundle.iterdir())
    assert names == ["bundle.json", "camera.yaml", "frames.csv", "poses.csv", "scans.npz", "video.mp4"]


def test_frames_stream_is_restartable(bundle: Path) -> None:
    """Each call of Upload.frames() starts a new stream from the first frame."""
    up = read_bundle(bundle)
    first = next(up.frames())
    again = next(up.frames())
    assert first.index == again.index == 0
    np.testing.assert_array_equal(first.image, again.image)


def test_missing_files_are_named(bundle: Path, tmp_path: Path) -> None:
    """A bundle without poses.csv and video.mp4 names both."""
    b = _copy(bundle, tmp_path)
    (b / "poses.csv").unlink()
    (b / "video.mp4").unlink()
    with pytest.raises(UploadError, match=r"missing file\(s\) poses\.csv, video\.mp4"):
        read_bundle(b)


def test_video_with_fewer_frames_than_frames_csv(run: Run, bundle: Path, tmp_path: Path) -> None:
    """A video holding 5 frames where frames.csv lists 12 is refused, both counts named."""
    short = make_run(n_frames=5)
    write_bundle(tmp_path / "short", short.frames(), short.poses, short.scans, short.camera, fps=4.0)
    b = _copy(bundle, tmp_path)
    shutil.copy(tmp_path / "short" / "video.mp4", b / "video.mp4")
    with pytest.raises(UploadError, match=r"video\.mp4: holds 5 frames but frames\.csv lists 12"):
        read_bundle(b)
    with pytest.raises(UploadError, match="holds 5 frames"):
        read_bundle(b, verify_frames=True)


def test_byte_truncated_video(bundle: Path, tmp_path: Path) -> None:
    """A video file cut in half (an interrupted upload) is refused with a message naming it."""
    b = _copy(bundle, tmp_path)
    data = (b / "video.mp4").read_bytes()
    (b / "video.mp4").write_bytes(data[: len(data) // 2])
    with pytest.raises(UploadError, match=r"video\.mp4: (cannot be opened|holds \d+ frames)"):
        up = read_bundle(b)
        list(up.frames())


def test_poses_backwards_in_time(bundle: Path, tmp_path: Path) -> None:
    """poses.csv whose timestamps go backwards is refused, naming the line."""
    b = _copy(bundle, tmp_path)
    lines = (b / "poses.csv").read_text().splitlines()
    lines[5], lines[6] = lines[6], lines[5]
    (b / "poses.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(UploadError, match=r"poses\.csv: poses go backwards in time at line 7"):
        read_bundle(b)


def test_camera_yaml_missing_fields(bundle: Path, tmp_path: Path) -> None:
    """camera.yaml without its mount is refused, naming the field."""
    b = _copy(bundle, tmp_path)
    doc = yaml.safe_load((b / "camera.yaml").read_text())
    del doc["mount"]
    (b / "camera.yaml").write_text(yaml.safe_dump(doc))
    with pytest.raises(UploadError, match=r"camera\.yaml: missing field\(s\) mount"):
        read_bundle(b)


def test_bad_csv_header(bundle: Path, tmp_path: Path) -> None:
    """frames.csv with the wrong header is refused."""
    b = _copy(bundle, tmp_path)
    text = (b / "frames.csv").read_text().replace("index,timestamp", "frame,t")
    (b / "frames.csv").write_text(text)
    with pytest.raises(UploadError, match="header must be 'index,timestamp'"):
        read_bundle(b)


def test_empty_pose_file(bundle: Path, tmp_path: Path) -> None:
    """A poses.csv with only its header is refused: frames without poses cannot be placed."""
    b = _copy(bundle, tmp_path)
    (b / "poses.csv").write_text("timestamp,x,y,yaw\n")
    with pytest.raises(UploadError, match=r"poses\.csv: holds no rows"):
        read_bundle(b)
