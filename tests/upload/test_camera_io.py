"""Camera calibration files: camera.yaml round trip and named missing fields, the CameraInfo layout."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from retailmap.camera import CameraModel, MountPose
from retailmap.errors import UploadError
from retailmap.upload.camera_io import camera_info_arrays, load_camera_yaml, save_camera_yaml


def test_camera_yaml_round_trip(tmp_path: Path) -> None:
    """save_camera_yaml then load_camera_yaml returns the same camera."""
    cam = CameraModel(
        fx=500.0,
        fy=501.0,
        cx=300.0,
        cy=250.0,
        distortion=(-0.1, 0.01, 0.001, -0.002, 0.0),
        mount=MountPose(0.1, -0.2, 0.5, 0.0, 0.05, -1.5),
    )
    assert load_camera_yaml(save_camera_yaml(tmp_path / "camera.yaml", cam)) == cam


def test_camera_yaml_missing_fields_are_named(tmp_path: Path) -> None:
    """A camera.yaml without the mount's z and without distortion names both in one error."""
    doc = yaml.safe_load(
        yaml.safe_dump(
            {
                "image_width": 640,
                "image_height": 480,
                "camera_matrix": {"data": [500, 0, 320, 0, 500, 240, 0, 0, 1]},
                "mount": {"x": 0, "y": 0, "roll": 0, "pitch": 0, "yaw": 0},
            }
        )
    )
    p = tmp_path / "camera.yaml"
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(UploadError, match=r"camera\.yaml: missing field\(s\) distortion_coefficients, mount\.z"):
        load_camera_yaml(p)


def test_camera_info_layout() -> None:
    """CameraInfo K is row-major [fx 0 cx; 0 fy cy; 0 0 1], P = [K | 0], R the identity."""
    k, d, r, p = camera_info_arrays(CameraModel(fx=500.0, fy=510.0, cx=320.0, cy=240.0))
    assert k.tolist() == [500.0, 0.0, 320.0, 0.0, 510.0, 240.0, 0.0, 0.0, 1.0]
    assert p.tolist() == [500.0, 0.0, 320.0, 0.0, 0.0, 510.0, 240.0, 0.0, 0.0, 0.0, 1.0, 0.0]
    assert r.tolist() == np.eye(3).reshape(9).tolist() and d.shape == (5,)
