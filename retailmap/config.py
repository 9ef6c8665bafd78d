"""Parameters: validated dataclasses, loadable from a TOML file.

Each module defines its own ``XxxParams`` frozen dataclass with the paper's defaults and a ``__post_init__``
that rejects nonsense. A TOML file holds one table per params class, e.g.::

    [shelves]
    offset_m = 0.61

    [routing]
    time_limit_s = 60

:func:`params_from_config` is the one loader every command uses: defaults (or a ``base``), then the file's
table, then the command-line overrides, each applied with :func:`dataclasses.replace` so ``__post_init__``
validates the result. Before that every value is checked against the field's annotation
(:func:`check_value`): a boolean is not a number, ``1.5`` is not an integer, ``inf`` / ``nan`` are refused, a
list must hold what the tuple type says, and a field that is itself a params dataclass is read from a sub-table
(``[changes.gaps]`` for ``ChangeParams.gaps``) by the same rules. Unknown keys and unknown tables (a misspelt
``[routng]``) are refused, so a typo never silently falls back to a default.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import types
import typing
from enum import Enum
from pathlib import Path
from typing import Any, TypeVar, Union

from .errors import ConfigError
from .inputs import read_bytes

P = TypeVar("P")

#: Every table a configuration file may hold (README: Commands). A command reads the tables it needs.
KNOWN_TABLES = frozenset(
    {
        "shelves",
        "paths",
        "routing",
        "plan",
        "process",
        "ingest",
        "recognition",
        "projection",
        "virtual_map",
        "segmentation",
        "store",
        "revisit",
        "changes",
        "confidence",
        "localization",
        "scan_match",
        "coverage",
    }
)

#: Largest configuration file read (a real one is a few hundred bytes).
MAX_CONFIG_BYTES = 1_000_000


def load_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML configuration file into a dict of tables, refusing unknown tables.

    Raises
    ------
    ConfigError
        If the file is missing, a folder, not UTF-8, not valid TOML, or holds a key outside a known table.
    """
    p = Path(path)
    raw = read_bytes(p, error=ConfigError, max_bytes=MAX_CONFIG_BYTES)
    try:
        doc = tomllib.loads(raw.decode("utf-8-sig"))
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{p}: not UTF-8 text (byte {exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: not valid TOML ({exc})") from None
    for name, value in doc.items():
        if not isinstance(value, dict):
            raise ConfigError(f"{p}: key '{name}' outside a table (tables: {', '.join(sorted(KNOWN_TABLES))})")
        if name not in KNOWN_TABLES:
            raise ConfigError(f"{p}: unknown table [{name}] (known: {', '.join(sorted(KNOWN_TABLES))})")
    return doc


def _type_name(hint: Any) -> str:
    return getattr(hint, "__name__", None) or str(hint).replace("typing.", "")


def check_value(hint: Any, value: Any, key: str) -> Any:
    """Check ``value`` against the type annotation ``hint`` of field ``key``; return it (tuples for lists).

    ``float`` takes finite ints and floats, ``int`` only integers, ``bool`` only booleans, an ``Enum`` its
    values; ``X | None``, ``tuple[X, ...]`` and ``tuple[X, Y]`` are followed; a params dataclass takes a table
    (built by :func:`params_from_table`, its own keys checked); other annotations pass unchecked.

    Raises
    ------
    ConfigError
        Naming the key, the expected type and the value.
    """
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        problems = []
        for arg in (a for a in args if a is not type(None)):
            try:
                return check_value(arg, value, key)
            except ConfigError as exc:
                problems.append(str(exc))
        raise ConfigError(problems[0] if len(problems) == 1 else f"'{key}' must be {_type_name(hint)}, got {value!r}")
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"'{key}' must be true or false, got {value!r}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"'{key}' must be an integer, got {value!r}")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"'{key}' must be a number, got {value!r}")
        if not math.isfinite(value):
            raise ConfigError(f"'{key}' must be finite, got {value!r}")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"'{key}' must be a string, got {value!r}")
        return value
    if isinstance(hint, type) and issubclass(hint, Enum):
        if isinstance(value, hint):
            return value
        choices = [str(m.value) for m in hint]
        if not isinstance(value, str) or value.lower() not in choices:
            raise ConfigError(f"'{key}' must be one of {', '.join(choices)}, got {value!r}")
        return hint(value.lower())
    if _is_params(hint):
        if isinstance(value, hint):
            return value
        if not isinstance(value, dict):
            raise ConfigError(f"'{key}' must be a sub-table, got {value!r}")
        return params_from_table(hint, value, where=f"sub-table '{key}'")
    if origin is tuple and isinstance(value, list | tuple):
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(check_value(args[0], v, f"{key}[{i}]") for i, v in enumerate(value))
        if args and len(value) != len(args):
            raise ConfigError(f"'{key}' must have {len(args)} values, got {len(value)}")
        return tuple(check_value(a, v, f"{key}[{i}]") for i, (a, v) in enumerate(zip(args, value, strict=False)))
    return value


def _checked(cls: type[Any], values: dict[str, Any], where: str) -> dict[str, Any]:
    """``values`` checked against the fields of dataclass ``cls`` (unknown keys refused)."""
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"{cls!r} is not a dataclass")
    names = {f.name for f in dataclasses.fields(cls)}
    try:
        hints = typing.get_type_hints(cls)
    except (NameError, TypeError):  # an annotation that cannot be resolved: leave checking to __post_init__
        hints = {}
    unknown = sorted(set(values) - names)
    if unknown:
        nested = {k: {f.name for f in dataclasses.fields(h)} for k, h in hints.items() if _is_params(h)}
        moved = [f"'{k}' belongs in its sub-table '{t}'" for k in unknown for t, ks in nested.items() if k in ks]
        raise ConfigError(
            f"{where}: unknown key(s) {', '.join(unknown)} (known: {', '.join(sorted(names))})"
            + "".join(f"; {m}" for m in moved)
        )
    try:
        return {k: check_value(hints.get(k, Any), v, k) for k, v in values.items()}
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def _is_params(hint: Any) -> bool:
    return isinstance(hint, type) and dataclasses.is_dataclass(hint)


def _replace(params: P, values: dict[str, Any], where: str) -> P:
    if not values:
        return params
    try:
        return dataclasses.replace(params, **values)  # type: ignore[type-var]
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None
    except (TypeError, ValueError, OverflowError) as exc:
        raise ConfigError(f"{where}: {exc}") from None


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
        On an unknown key, a value of the wrong type or a value the dataclass rejects.
    """
    if table is not None and not isinstance(table, dict):
        raise ConfigError(f"{where}: expected a table of keys, got {table!r}")
    values = _checked(cls, dict(table or {}), where)
    try:
        return cls(**values)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None
    except (TypeError, ValueError, OverflowError) as exc:
        raise ConfigError(f"{where}: {exc}") from None


def check(condition: bool, message: str) -> None:
    """Raise :class:`ConfigError` with ``message`` unless ``condition`` holds (for ``__post_init__``)."""
    if not condition:
        raise ConfigError(message)


def params_from_config(
    cls: type[P],
    config: str | Path | dict[str, Any] | None,
    table: str,
    overrides: dict[str, Any] | None = None,
    *,
    base: P | None = None,
) -> P:
    """The one parameter loader: ``base`` (or the defaults), then ``[table]`` of the TOML file, then ``overrides``.

    Parameters
    ----------
    cls
        The params dataclass.
    config
        The TOML file (or its already loaded tables, or None).
    table
        The table to read.
    overrides
        Command-line values; those that are ``None`` (an option not given) are ignored.
    base
        Starting values instead of ``cls()`` (a preset); the file's keys and the overrides replace its fields.

    Raises
    ------
    ConfigError
        On a bad file, an unknown table or key, a value of the wrong type or a value the dataclass rejects.
    """
    doc = config if isinstance(config, dict) else (load_toml(config) if config else {})
    label = "config" if isinstance(config, dict) else config
    where = f"{label} [{table}]" if config else f"[{table}]"
    section = doc.get(table)
    if section is not None and not isinstance(section, dict):
        raise ConfigError(f"{where}: expected a table of keys, got {section!r}")
    values = _checked(cls, dict(section or {}), where)
    params = _replace(base, values, where) if base is not None else params_from_table(cls, values, where=where)
    given = {k: v for k, v in (overrides or {}).items() if v is not None}
    return _replace(params, _checked(cls, given, "command line"), "command line")
