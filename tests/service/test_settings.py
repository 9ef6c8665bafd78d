"""Service parameters: loopback only unless remote access is allowed."""

import pytest

from retailmap.errors import ConfigError
from retailmap.service.settings import ServiceParams, is_loopback


@pytest.mark.parametrize(
    "host,ok",
    [
        ("127.0.0.1", True),
        ("localhost", True),
        ("::1", True),
        ("127.3.4.5", True),
        ("0.0.0.0", False),
        ("10.0.0.1", False),
        ("example.org", False),
    ],
)
def test_loopback_by_default(host, ok):
    """A non-loopback host needs allow_remote."""
    assert is_loopback(host) is ok
    if ok:
        ServiceParams(host=host)
    else:
        with pytest.raises(ConfigError, match="allow-remote"):
            ServiceParams(host=host)
        ServiceParams(host=host, allow_remote=True)
