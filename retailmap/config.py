"""Parameters: validated dataclasses, loadable from a TOML file.

Each module defines its own ``XxxParams`` frozen dataclass with the paper's defaults and a ``__post_init__``
that rejects nonsense. A TOML file holds one table per params class, e.g.::

    [shelves]
    offset_m = 0.61

    [routing]
    time_limit_s = 60

:func:`load_toml` reads the file, :func:`params_from_table` builds one params object from its table, refusing
unknown keys so a typo never silently falls back to a default.
"""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path
from typing import Any, TypeVar

from .errors import ConfigError

P = TypeVar("P")


def load_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML configuration file into a dict of tables.

    Raises
    ------
    ConfigError
        If the file is missing or is not valid TOML.
    """
    p = Path(path)
    try:
        with p.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ConfigError(f"{p}: configuration file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: not valid TOML ({exc})") from None


def params_from_table(cls: type[P], table: dict[str, Any] | None, *, where: str = "config") -> P:
    """Build a params dataclass from a TOML table, overriding only the keys given.

    Parameters
    ----------
    cls
        A dataclass type whose fields have defaults.
    table
        The table (may be ``None`` for all defaults).
    where
        Named in error messages (e.g. ``"store.toml [shelves]"``).

    Raises
    ------
    ConfigError
        On an unknown key or a value the dataclass rejects.
    """
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"{cls!r} is not a dataclass")
    table = dict(table or {})
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(table) - names)
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(unknown)} (known: {', '.join(sorted(names))})")
    try:
        return cls(**table)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{where}: {exc}") from None


def check(condition: bool, message: str) -> None:
    """Raise :class:`ConfigError` with ``message`` unless ``condition`` holds (for ``__post_init__``)."""
    if not condition:
        raise ConfigError(message)


def params_from_config(
    cls: type[P], config: str | Path | None, table: str, overrides: dict[str, Any] | None = None
) -> P:
    """Build params from table ``[table]`` of an optional TOML file, then apply command-line ``overrides``.

    Overrides whose value is ``None`` (an option not given) are ignored.

    Raises
    ------
    ConfigError
        On a bad file, an unknown key or a value the dataclass rejects.
    """
    doc = load_toml(config) if config else {}
    where = f"{config} [{table}]" if config else f"[{table}]"
    params = params_from_table(cls, doc.get(table), where=where)
    given = {k: v for k, v in (overrides or {}).items() if v is not None}
    if not given:
        return params
    try:
        return dataclasses.replace(params, **given)  # type: ignore[type-var]
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"command line: {exc}") from None
