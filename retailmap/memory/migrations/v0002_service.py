"""Schema 2: the upload service's tables: the stores it serves, its jobs and its access tokens.

See :mod:`retailmap.service.jobs` for the life of a job and :mod:`retailmap.service.auth` for tokens (stored as
SHA-256 digests, never in the clear).
"""

VERSION = 2

STATEMENTS = (
    """CREATE TABLE service_stores (
        name TEXT PRIMARY KEY,
        map_path TEXT NOT NULL,
        catalog_path TEXT NOT NULL,
        created_at TEXT NOT NULL
    )""",
    """CREATE TABLE jobs (
        id TEXT PRIMARY KEY,
        store TEXT NOT NULL REFERENCES service_stores (name),
        status TEXT NOT NULL CHECK (status IN ('queued', 'running', 'done', 'failed')),
        folder TEXT NOT NULL,
        upload TEXT NOT NULL,
        upload_sha256 TEXT NOT NULL,
        upload_bytes INTEGER NOT NULL,
        attempts INTEGER NOT NULL DEFAULT 0,
        error TEXT,
        created_at TEXT NOT NULL,
        started_at TEXT,
        finished_at TEXT,
        history_run TEXT
    )""",
    "CREATE INDEX jobs_by_status ON jobs (status, created_at)",
    "CREATE INDEX jobs_by_store ON jobs (store, created_at)",
    """CREATE TABLE tokens (
        id INTEGER PRIMARY KEY,
        digest TEXT NOT NULL UNIQUE,
        store TEXT,
        role TEXT NOT NULL CHECK (role IN ('robot', 'viewer', 'admin')),
        label TEXT,
        created_at TEXT NOT NULL,
        revoked_at TEXT
    )""",
)
