"""Access tokens of the upload service: who may upload to or read which store.

A token is 32 random bytes, shown once when created (``rm_`` + URL-safe base64) and stored only as its SHA-256
digest, so a stolen database does not hand out working tokens. Roles:

``robot``
    may upload runs to its own store, and read the status of those runs;
``viewer``
    may read its own store (pages, runs, files, changes, finder);
``admin``
    may do everything on every store.

Notes
-----
A plain (unsalted, fast) hash is the right tool here: the secret is 256 bits of randomness, not a password, so
there is nothing to brute-force and a slow KDF would only slow every request. Comparison goes through
:func:`hmac.compare_digest` on the digests.
"""

from __future__ import annotations

import enum
import hashlib
import hmac
import secrets
from dataclasses import dataclass

#: Prefix of every token, so a leaked one is easy to recognize in logs and secret scanners.
TOKEN_PREFIX = "rm_"


class Role(enum.Enum):
    """What a token may do."""

    ROBOT = "robot"
    VIEWER = "viewer"
    ADMIN = "admin"


@dataclass(frozen=True, slots=True)
class Principal:
    """The holder of a valid token: its store (``None`` for an admin token of every store) and role."""

    token_id: int
    store: str | None
    role: Role

    def may_read(self, store: str) -> bool:
        """Whether this token may read ``store``'s pages, runs and results."""
        return self.role is Role.ADMIN or self.store == store

    def may_upload(self, store: str) -> bool:
        """Whether this token may upload runs to ``store``."""
        return self.role is Role.ADMIN or (self.role is Role.ROBOT and self.store == store)


def new_token() -> str:
    """A fresh random token (shown to the user once, never stored)."""
    return TOKEN_PREFIX + secrets.token_urlsafe(32)


def token_digest(token: str) -> str:
    """The hex SHA-256 digest under which a token is stored."""
    return hashlib.sha256(token.encode("utf-8")).hexdigest()


def same_digest(a: str, b: str) -> bool:
    """Constant-time comparison of two hex digests."""
    return hmac.compare_digest(a.encode("ascii"), b.encode("ascii"))
