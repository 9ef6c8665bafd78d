"""Score detections on shelf scenes with products outside the catalog (open set), per product size band.

A labelled detection is right when its centre lies in a fully visible catalog product of its label (at most one
per product); it is wrong when the centre lies on background, on another product or on a product outside the
catalog. Detections centred on a partly visible product are ignored. ``unknown`` detections claim no label: on
a product outside the catalog they are right, on a catalog product they count against it ("called unknown").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from .records import Detection
from .scenes import SceneBox

BANDS_PX: tuple[tuple[float, float], ...] = ((50.0, 110.0), (110.0, 250.0), (250.0, 600.0))
"""Product height bands (pixels) reported separately."""


def band_of(h: float) -> int:
    """Index of the band of a product ``h`` pixels high (the nearest band outside 50-600 px)."""
    for i, (_, hi) in enumerate(BANDS_PX):
        if h < hi:
            return i
    return len(BANDS_PX) - 1


@dataclass(slots=True)
class BandCounts:
    """Counts of one size band (mutable accumulator)."""

    products: int = 0
    found: int = 0
    located: int = 0
    labelled_right: int = 0
    called_unknown: int = 0


@dataclass(slots=True)
class OpenSetScore:
    """Counts over scenes: per band for catalog products, and for the products outside the catalog."""

    bands: list[BandCounts] = field(default_factory=lambda: [BandCounts() for _ in BANDS_PX])
    tp: int = 0
    fp: int = 0
    others: int = 0
    others_labelled: int = 0
    others_unknown: int = 0
    unknown_background: int = 0

    @property
    def precision(self) -> float:
        """Right labelled detections / all labelled detections (1 when there are none)."""
        return self.tp / (self.tp + self.fp) if self.tp + self.fp else 1.0

    @property
    def recall(self) -> float:
        """Catalog products found with the right label / catalog products fully in view."""
        n = sum(b.products for b in self.bands)
        return sum(b.found for b in self.bands) / n if n else 1.0

    @property
    def others_labelled_rate(self) -> float:
        """Share of products outside the catalog that got a catalog label."""
        return self.others_labelled / self.others if self.others else 0.0

    @property
    def called_unknown_rate(self) -> float:
        """Share of catalog products whose strongest detection was ``unknown``."""
        n = sum(b.products for b in self.bands)
        return sum(b.called_unknown for b in self.bands) / n if n else 0.0

    def add(self, found: Sequence[Detection], truth: Sequence[SceneBox]) -> None:
        """Score the detections of one scene (strongest first) against its true boxes."""
        full = [b for b in truth if b.full]
        first: dict[int, Detection] = {}
        hit: set[int] = set()
        labelled_on_other: set[int] = set()
        for d in found:
            cx, cy = d.centre
            inside = [i for i, b in enumerate(full) if b.contains(cx, cy)]
            for i in inside:
                first.setdefault(i, d)
            if d.unknown:
                if not inside and not any(b.contains(cx, cy) for b in truth):
                    self.unknown_background += 1
                continue
            right = [i for i in inside if full[i].in_catalog and full[i].product_id == d.label and i not in hit]
            if right:
                self.tp += 1
                hit.add(right[0])
                continue
            labelled_on_other.update(i for i in inside if not full[i].in_catalog)
            if inside or not any(not b.full and b.product_id == d.label and b.contains(cx, cy) for b in truth):
                self.fp += 1
        for i, b in enumerate(full):
            if not b.in_catalog:
                self.others += 1
                self.others_labelled += i in labelled_on_other
                self.others_unknown += i in first and first[i].unknown
                continue
            c = self.bands[band_of(b.h)]
            c.products += 1
            c.found += i in hit
            if i in first:
                c.located += 1
                c.labelled_right += (not first[i].unknown) and first[i].label == b.product_id
                c.called_unknown += first[i].unknown
