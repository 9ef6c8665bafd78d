"""Tokens in the store database: created (stored as digests) and looked up (a set ``revoked_at`` disables one)."""

from __future__ import annotations

import sqlite3

from . import jobs
from .auth import Principal, Role, new_token, token_digest


def create(conn: sqlite3.Connection, store: str | None, role: Role, label: str | None = None) -> str:
    """Store a new token's digest and return the token itself (the only time it is seen)."""
    token = new_token()
    with conn:
        conn.execute(
            "INSERT INTO tokens (digest, store, role, label, created_at) VALUES (?, ?, ?, ?, ?)",
            (token_digest(token), store, role.value, label, jobs.now()),
        )
    return token


def lookup(conn: sqlite3.Connection, token: str) -> Principal | None:
    """The holder of ``token``, or ``None`` when it is unknown or revoked."""
    row = conn.execute(
        "SELECT id, store, role FROM tokens WHERE digest = ? AND revoked_at IS NULL", (token_digest(token),)
    ).fetchone()
    if row is None:
        return None
    return Principal(int(row[0]), None if row[1] is None else str(row[1]), Role(row[2]))
