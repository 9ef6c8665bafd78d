"""Shape checks of the JSON documents read back: truth, departments, virtual map and route.

A schema is a small nested value: a type or tuple of types (``NUMBER``, ``INTEGER``, ``str``, ``bool``), a dict
of key -> schema (keys wrapped in :class:`MayLack` may be absent; other keys are ignored), a one-element list
(every element matches it), :data:`NUMBER_OR_NULL`, :data:`POINT` ``[x, y]`` or :data:`POSE` ``[x, y, yaw]``.
:func:`check_doc` walks a document against one and raises the caller's error naming the file and the path of
the first key that does not fit (``truth.json: sides[0].departments[0].start_m must be a number, got 'a'``),
instead of a ``KeyError`` or ``TypeError`` deep inside the metrics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import InputError


@dataclass(frozen=True)
class MayLack:
    """A dict key that may be absent."""

    key: str


NUMBER = "number"
NUMBER_OR_NULL = "number or null"
INTEGER = "integer"
POINT = "point"
POSE = "pose"

_DEPARTMENT = {"department_id": (str, int), "start_m": NUMBER, "end_m": NUMBER}

TRUTH = {
    "sides": [{"id": INTEGER, "face_start": POINT, "face_end": POINT, "departments": [_DEPARTMENT]}],
    MayLack("products"): [
        {"product_id": (str, int), "position": POINT, "start_m": NUMBER, "end_m": NUMBER, MayLack("level"): INTEGER}
    ],
}
DEPARTMENTS = {
    "sides": [{"side_id": INTEGER, "face_start": POINT, "face_end": POINT, "departments": [_DEPARTMENT]}],
    MayLack("totals"): dict,
}
VIRTUAL_MAP = {"objects": [{"position": POINT, "label": (str, int), MayLack("level"): INTEGER}]}
ROUTE = {
    "version": INTEGER,
    "map": str,
    "solver": str,
    "cost_m": NUMBER,
    "lower_bound_m": NUMBER_OR_NULL,
    "optimal": bool,
    "greedy_cost_m": NUMBER,
    "start": POSE,
    "segments": [{"side_id": INTEGER, "shelf_id": INTEGER, "start": POINT, "end": POINT, "length_m": NUMBER}],
    "waypoints": [POSE],
    "path": [POINT],
    "dropped_sides": [{"shelf_id": INTEGER, "edge": INTEGER, "side_id": INTEGER, "reason": str}],
}


def _describe(schema: Any) -> str:
    if schema == NUMBER:
        return "a number"
    if schema == NUMBER_OR_NULL:
        return "a number or null"
    if schema == INTEGER:
        return "an integer"
    if schema == POINT:
        return "a point [x, y]"
    if schema == POSE:
        return "a pose [x, y, yaw]"
    if isinstance(schema, dict) or schema is dict:
        return "an object"
    if isinstance(schema, list):
        return "a list"
    names = [t.__name__ for t in (schema if isinstance(schema, tuple) else (schema,))]
    return " or ".join({"str": "a string", "int": "an integer", "bool": "true or false"}.get(n, n) for n in names)


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def _fits(schema: Any, v: Any) -> bool:
    if schema == NUMBER:
        return _is_number(v)
    if schema == NUMBER_OR_NULL:
        return v is None or _is_number(v)
    if schema == INTEGER:
        return isinstance(v, int) and not isinstance(v, bool)
    if schema in (POINT, POSE):
        return isinstance(v, list) and len(v) == (2 if schema == POINT else 3) and all(_is_number(c) for c in v)
    if schema is bool:
        return isinstance(v, bool)
    if isinstance(schema, type | tuple):
        return isinstance(v, schema) and not isinstance(v, bool)
    return True


def _walk(doc: Any, schema: Any, at: str, fail: Any) -> None:
    if isinstance(schema, dict):
        if not isinstance(doc, dict):
            fail(at, schema, doc)
        for key, sub in schema.items():
            name = key.key if isinstance(key, MayLack) else key
            path = f"{at}.{name}" if at else name
            if name not in doc:
                if not isinstance(key, MayLack):
                    fail(path, None, None)
                continue
            _walk(doc[name], sub, path, fail)
    elif isinstance(schema, list):
        if not isinstance(doc, list):
            fail(at, schema, doc)
        for i, item in enumerate(doc):
            _walk(item, schema[0], f"{at}[{i}]", fail)
    elif not _fits(schema, doc):
        fail(at, schema, doc)


def check_doc(doc: Any, schema: Any, where: str | Path, *, error: type[InputError] = InputError) -> None:
    """Raise ``error`` naming ``where`` and the first key of ``doc`` that does not match ``schema``.

    Raises
    ------
    InputError
        (of class ``error``) e.g. ``truth.json: sides[2].departments must be a list, got dict``.
    """

    def fail(path: str, schema: Any, value: Any) -> None:
        label = path or "the document"
        if schema is None:
            raise error(f"{where}: missing key '{label}'")
        shown = repr(value) if isinstance(value, str | int | float | bool) or value is None else type(value).__name__
        raise error(f"{where}: {label} must be {_describe(schema)}, got {shown[:60]}")

    _walk(doc, schema, "", fail)
