import math

import pytest

from retailmap.config import params_from_table
from retailmap.errors import ConfigError
from retailmap.recognition.params import RecognitionParams


@pytest.mark.parametrize("floor", [-0.1, 1.0, 1.5])
def test_vote_floor_outside_unit_interval_rejected(floor):
    """vote_floor must lie in [0, 1): above 1 it could prune a class able to make a detection."""
    with pytest.raises(ConfigError, match="vote_floor"):
        RecognitionParams(vote_floor=floor)


def test_vote_floor_default_and_zero():
    """The default prunes (0 < floor < 1), and 0 (no pruning) is accepted."""
    assert 0 < RecognitionParams().vote_floor < 1
    assert RecognitionParams(vote_floor=0.0).vote_floor == 0.0


def test_vote_floor_not_in_library_key():
    """The floor is a per-frame setting: changing it does not invalidate the template library cache."""
    assert RecognitionParams(vote_floor=0.0).library_key() == RecognitionParams(vote_floor=0.5).library_key()


def test_vote_floor_from_toml_table():
    """vote_floor loads from a config table like the other recognition parameters."""
    assert params_from_table(RecognitionParams, {"vote_floor": 0.5}).vote_floor == 0.5


def test_default_frame_and_template_meshes_do_not_alias():
    """Frame and template mesh steps are coprime, so a product's frame descriptors meet every sub-mesh offset.

    With equal steps (the paper's 5 / 5) the offset is one constant per product and decides between a brand's
    variants (benchmarks/RESULTS.md, "Accuracy at 1,000 products").
    """
    p = RecognitionParams()
    assert math.gcd(p.frame_step_px, p.grid_step_px) == 1


def test_threshold_goes_with_the_frame_mesh_density():
    """A product's heat grows as 1 / step^2: the default threshold is 40 at the 6 px mesh scaled to the default."""
    p = RecognitionParams()
    assert p.threshold == pytest.approx(40.0 * (6 / p.frame_step_px) ** 2, rel=0.01)


def test_frame_min_contrast_is_per_frame_and_checked():
    """The frame contrast test does not shape the library (no cache rebuild) and must be >= 0."""
    assert RecognitionParams(frame_min_contrast=0.0).library_key() == RecognitionParams().library_key()
    with pytest.raises(ConfigError, match="frame_min_contrast"):
        RecognitionParams(frame_min_contrast=-1.0)
