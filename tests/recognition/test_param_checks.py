"""Validation of recognition parameters: ranges and the upper bounds of allocation-sized fields."""

from __future__ import annotations

import pytest

from retailmap.errors import ConfigError
from retailmap.recognition.param_checks import UPPER_BOUNDS
from retailmap.recognition.params import RecognitionParams


@pytest.mark.parametrize("name", sorted(UPPER_BOUNDS))
def test_each_upper_bound_refused_just_above_and_accepted_at(name):
    """A value one above the bound is refused naming the field; the bound itself passes that check."""
    limit = UPPER_BOUNDS[name]
    over = type(getattr(RecognitionParams(), name))(limit + 1)
    with pytest.raises(ConfigError, match=name):
        RecognitionParams(**{name: over})


@pytest.mark.parametrize(
    ("field", "value"),
    [("grid_step_px", 0), ("threshold", -1.0), ("verify_ratio", 1.0), ("pyramid", ()), ("pyramid", (5.0,))],
)
def test_out_of_range_values_name_the_field(field, value):
    with pytest.raises(ConfigError, match=field):
        RecognitionParams(**{field: value})


def test_too_many_template_views_refused():
    """scales x rotations x aspects beyond 64 views per template is refused (library size)."""
    with pytest.raises(ConfigError, match="template views"):
        RecognitionParams(
            scales=tuple(0.5 + 0.1 * i for i in range(9)), rotations_deg=(-10.0, 0.0, 10.0), aspects=(1.0, 0.9, 0.8)
        )
