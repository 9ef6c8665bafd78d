"""Records of the virtual map and the department map."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import FloatArray


@dataclass(frozen=True, slots=True, eq=False)
class SoftObject:
    """A product on a shelf side, with a probability for every catalog product.

    Attributes
    ----------
    id
        Object number, unique within a run.
    side_id
        The shelf side it stands on.
    along_m
        Centre position in metres along the side's face (from ``face_start``).
    half_width_m
        Half the catalog width of its most likely product: its extent is ``along_m ± half_width_m``.
    level
        Shelf level (0 = bottom), or -1 when unknown.
    position
        ``(2,)`` map metres of its centre on the shelf face.
    probs
        ``(P,)`` float64 probabilities over the catalog's products (catalog order), summing to 1.
    observations
        How many detections were merged into it.
    """

    id: int
    side_id: int
    along_m: float
    half_width_m: float
    level: int
    position: FloatArray
    probs: FloatArray
    observations: int = 1

    @property
    def start_m(self) -> float:
        """Start of the object's extent along the side."""
        return self.along_m - self.half_width_m

    @property
    def end_m(self) -> float:
        """End of the object's extent along the side."""
        return self.along_m + self.half_width_m

    @property
    def label(self) -> int:
        """Index of the most likely product."""
        return int(np.argmax(self.probs))

    @property
    def confidence(self) -> float:
        """Probability of the most likely product."""
        return float(np.max(self.probs))


@dataclass(frozen=True, slots=True)
class DepartmentSpan:
    """A stretch ``start_m .. end_m`` (metres along the side's face) of one shelf side held by one department."""

    side_id: int
    shelf_id: int
    department_id: str
    start_m: float
    end_m: float

    @property
    def length_m(self) -> float:
        """Length of the stretch in metres."""
        return self.end_m - self.start_m
