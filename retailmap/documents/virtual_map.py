"""The virtual map document ``virtual_map.json`` of a processed run (``RUN_DIR``), version 1.

Schema (map metres; written by :func:`retailmap.processing.run_files.virtual_map_dict`)::

    {
      "products": [product ids in catalog order],
      "objects": [{"id", "side_id", "start_m", "end_m", "along_m", "level", "position": [x, y], "label",
                   "confidence", "probs": {product_id: p} (top 5, summing to at most 1), "observations"}]
    }

Version 1 carries no ``version`` key (see :mod:`retailmap.documents.departments`).
"""

from __future__ import annotations

from typing import TypedDict

VERSION = 1


class VirtualObjectDoc(TypedDict):
    """One soft object: its stretch of a side, shelf level, map position, label and probabilities."""

    id: int
    side_id: int
    start_m: float
    end_m: float
    along_m: float
    level: int
    position: list[float]
    label: str
    confidence: float
    probs: dict[str, float]
    observations: int


class VirtualMapDocument(TypedDict):
    """A ``virtual_map.json``."""

    products: list[str]
    objects: list[VirtualObjectDoc]
