"""Schema migrations of the store database, one module per schema version.

A migration is a module ``vNNNN_<what>.py`` in this package with two names:

``VERSION``
    Its schema version, ``int``, equal to ``NNNN``; versions are consecutive from 1.
``STATEMENTS``
    A tuple of SQL statements (plain SQL that PostgreSQL also runs: ``INTEGER``, ``REAL``, ``TEXT``, ``BLOB``,
    primary and foreign keys, ``CREATE INDEX``; no SQLite pragmas or ``AUTOINCREMENT``).

:func:`retailmap.memory.db.open_db` applies every migration newer than the database's version, each in its
own ``BEGIN IMMEDIATE`` transaction together with its row in ``schema_migrations``. Adding a table (e.g. the
upload service's tokens and jobs) is therefore one new file here; never edit a migration that has shipped.
"""

from __future__ import annotations

import importlib
import pkgutil
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Migration:
    """One schema step: its ``version``, module ``name`` and SQL ``statements``."""

    version: int
    name: str
    statements: tuple[str, ...]


def all_migrations() -> tuple[Migration, ...]:
    """Every migration of this package, by version.

    Raises
    ------
    RuntimeError
        If the versions are not 1, 2, ... or a module's ``VERSION`` does not match its file name (a packaging
        mistake, not a user error).
    """
    found = []
    for info in pkgutil.iter_modules(__path__):
        if not info.name.startswith("v"):
            continue
        mod = importlib.import_module(f"{__name__}.{info.name}")
        version = int(mod.VERSION)
        if info.name[1:5] != f"{version:04d}":
            raise RuntimeError(f"migration {info.name} declares VERSION {version}")
        found.append(Migration(version, info.name, tuple(mod.STATEMENTS)))
    found.sort(key=lambda m: m.version)
    if [m.version for m in found] != list(range(1, len(found) + 1)):
        raise RuntimeError(f"migration versions not consecutive: {[m.version for m in found]}")
    return tuple(found)
