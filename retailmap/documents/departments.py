"""The department document ``departments.json`` of a processed run (``RUN_DIR``), version 1.

Schema (metres along each side from its ``face_start``; written by
:func:`retailmap.processing.run_files.departments_dict`)::

    {
      "sides": [{"side_id", "shelf_id", "face_start": [x, y], "face_end": [x, y], "length_m",
                 "departments": [{"department_id", "department_name", "start_m", "end_m", "length_m"}]}],
      "totals": {department_id: {"name", "length_m"}},     every catalog department, 0 when absent
      "not_filmed_m"                                       with coverage measured; each side then also has
    }                                                      "filmed_fraction" and "not_filmed": [{"start_m",
                                                           "end_m", "length_m"}]

Version 1 carries no ``version`` key (the files are hashed by the store memory, so adding one is a format
change); a future incompatible change adds ``"version": 2`` as ``report.json`` did.
"""

from __future__ import annotations

from typing import NotRequired, TypedDict

VERSION = 1


class DepartmentSpanDoc(TypedDict):
    """One department's stretch of a side."""

    department_id: str
    department_name: str
    start_m: float
    end_m: float
    length_m: float


class NotFilmedDoc(TypedDict):
    """A stretch of a side no usable frame saw (cut out of the departments)."""

    start_m: float
    end_m: float
    length_m: float


class SideDoc(TypedDict):
    """A shelf side with its departments in order along it (empty when nothing was seen there)."""

    side_id: int
    shelf_id: int
    face_start: list[float]
    face_end: list[float]
    length_m: float
    departments: list[DepartmentSpanDoc]
    filmed_fraction: NotRequired[float]
    not_filmed: NotRequired[list[NotFilmedDoc]]


class DepartmentTotal(TypedDict):
    """Metres of shelving one department takes over the whole store."""

    name: str
    length_m: float


class DepartmentsDocument(TypedDict):
    """A ``departments.json``."""

    sides: list[SideDoc]
    totals: NotRequired[dict[str, DepartmentTotal]]
    not_filmed_m: NotRequired[float]
