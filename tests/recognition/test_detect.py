"""recognize's own checks: an empty image pyramid is a ConfigError, never a bare assert."""

import dataclasses

import pytest

from retailmap.errors import ConfigError
from retailmap.recognition import recognize

from .synth import PARAMS, canvas


def test_empty_pyramid_is_refused(synth_library):
    """RecognitionParams refuses an empty pyramid; one forced past validation still raises ConfigError."""
    with pytest.raises(ConfigError, match="pyramid"):
        dataclasses.replace(PARAMS, pyramid=())
    forced = dataclasses.replace(PARAMS)
    object.__setattr__(forced, "pyramid", ())
    with pytest.raises(ConfigError, match="at least one image scale"):
        recognize(canvas(), synth_library, forced)
