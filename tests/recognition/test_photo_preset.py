"""The photo preset: valid overrides of RecognitionParams, re-exported where it used to live, photos only."""

from __future__ import annotations

from dataclasses import fields

from retailmap.recognition import params
from retailmap.recognition.params import RecognitionParams
from retailmap.recognition.photo_preset import PHOTO_PRESET


def test_every_override_is_a_field_and_the_preset_validates():
    """Each key names a RecognitionParams field; the preset builds valid params that differ from the defaults."""
    names = {f.name for f in fields(RecognitionParams)}
    assert set(PHOTO_PRESET) <= names
    p = RecognitionParams(**PHOTO_PRESET)
    d = RecognitionParams()
    assert all(getattr(p, k) != getattr(d, k) for k in PHOTO_PRESET)


def test_photos_search_many_scales_robot_frames_one():
    """Photos of unknown scale: several template heights, scale-invariant heat, verification, open set; the
    robot defaults (known scale) keep one scale and no verification."""
    p, d = RecognitionParams(**PHOTO_PRESET), RecognitionParams()
    assert len(p.scales) >= 4 and p.scale_invariant and p.verify_top > 0 and p.open_set
    assert d.scales == (1.0,) and not d.scale_invariant and d.verify_top == 0 and not d.open_set


def test_reexported_from_params():
    """``recognition.params.PHOTO_PRESET`` (where it was defined before) is the same object."""
    assert params.PHOTO_PRESET is PHOTO_PRESET
