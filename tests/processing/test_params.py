"""Processing parameters: paper / measured defaults, validated values, loadable from a TOML table."""

import dataclasses

import pytest

from retailmap.config import params_from_table
from retailmap.errors import ConfigError
from retailmap.processing.params import ProcessParams, StageParams
from retailmap.recognition.params import RecognitionParams


def test_defaults_bundle_every_stage_with_its_own_defaults():
    p = StageParams()
    assert p.process == ProcessParams()
    assert p.recognition == RecognitionParams()
    assert (p.process.workers, p.process.pool, p.process.min_views) == (2, "threads", 0.0)
    assert {f.name for f in dataclasses.fields(StageParams)} >= {"process", "recognition", "virtual_map", "coverage"}


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"workers": 0}, "workers must be >= 1"),
        ({"pool": "fork"}, "pool must be 'processes' or 'threads'"),
        ({"edge_margin_frac": 0.5}, r"edge_margin_frac must be in \[0, 0.5\)"),
        ({"max_rescale": 0.5}, "max_rescale must be >= 1"),
        ({"min_views": -1.0}, r"min_views must be in \[0, 100\]"),
    ],
)
def test_bad_values_are_refused_with_the_reason(values, message):
    with pytest.raises(ConfigError, match=message):
        ProcessParams(**values)


def test_a_toml_table_sets_fields_and_unknown_keys_are_named():
    p = params_from_table(ProcessParams, {"workers": 3, "pool": "processes"}, where="[process]")
    assert (p.workers, p.pool) == (3, "processes")
    with pytest.raises(ConfigError, match="worker"):
        params_from_table(ProcessParams, {"worker": 3}, where="[process]")
