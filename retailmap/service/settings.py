"""Settings of the upload service (TOML table ``[service]``; ``retailmap serve`` options override them)."""

from __future__ import annotations

import ipaddress
import math
from dataclasses import dataclass

from ..config import check


@dataclass(frozen=True, slots=True)
class ServiceParams:
    """How the service listens, how much it accepts, and how many jobs it runs at once.

    Attributes
    ----------
    host, port
        Where to listen; loopback by default. Any other address needs ``allow_remote``.
    allow_remote
        Set (``--allow-remote``) to listen on a non-loopback address; the server then warns at start.
    workers
        Jobs processed at once (local process pool); ignored with a Dask scheduler, where the cluster decides.
    max_upload_mb
        Largest upload body accepted (HTTP 413 past it).
    chunk_kb
        Size of the chunks an upload is written in (memory per upload stays about this).
    """

    host: str = "127.0.0.1"
    port: int = 8000
    allow_remote: bool = False
    workers: int = 1
    max_upload_mb: float = 2048.0
    chunk_kb: int = 1024

    def __post_init__(self) -> None:
        check(isinstance(self.port, int) and 0 <= self.port <= 65535, "port must be an integer in 0..65535")
        check(isinstance(self.workers, int) and self.workers >= 1, "workers must be an integer >= 1")
        check(math.isfinite(self.max_upload_mb) and self.max_upload_mb > 0, "max_upload_mb must be > 0")
        check(isinstance(self.chunk_kb, int) and 1 <= self.chunk_kb <= 65536, "chunk_kb must be in 1..65536")
        check(self.allow_remote or is_loopback(self.host), f"host {self.host} is not loopback: pass --allow-remote")

    @property
    def max_upload_bytes(self) -> int:
        """``max_upload_mb`` in bytes."""
        return int(self.max_upload_mb * 1024 * 1024)


def is_loopback(host: str) -> bool:
    """Whether ``host`` names only this machine (``localhost``, 127.0.0.0/8, ``::1``)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False
