"""Tokens in the store database: created (stored as digests), listed, looked up and revoked.

A set ``revoked_at`` disables a token at once: every request looks its holder up again.
"""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass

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


@dataclass(frozen=True, slots=True)
class TokenInfo:
    """A token's row, without its digest: ``store`` is ``None`` for an admin, ``revoked_at`` while it works."""

    id: int
    store: str | None
    role: Role
    label: str | None
    created_at: str
    revoked_at: str | None


def list_tokens(conn: sqlite3.Connection) -> list[TokenInfo]:
    """Every token ever created, oldest first (revoked ones included)."""
    rows = conn.execute("SELECT id, store, role, label, created_at, revoked_at FROM tokens ORDER BY id").fetchall()
    return [TokenInfo(int(r[0]), r[1], Role(r[2]), r[3], str(r[4]), r[5]) for r in rows]


def token_id(conn: sqlite3.Connection, token: str) -> int | None:
    """The id of ``token`` (revoked or not), or ``None`` when it was never created here."""
    row = conn.execute("SELECT id FROM tokens WHERE digest = ?", (token_digest(token),)).fetchone()
    return None if row is None else int(row[0])


def revoke(conn: sqlite3.Connection, token_id: int) -> TokenInfo | None:
    """Revoke the token with id ``token_id`` (from then on every request with it is refused).

    Returns its row as it now is (``revoked_at`` set; a token revoked earlier keeps its first time), or ``None``
    when there is no such token.
    """
    with conn:
        conn.execute("UPDATE tokens SET revoked_at = ? WHERE id = ? AND revoked_at IS NULL", (jobs.now(), token_id))
    return next((t for t in list_tokens(conn) if t.id == token_id), None)
