"""The virtual map: detections from many frames merged into soft objects on shelf sides (paper IV-B, IV-C)."""

from __future__ import annotations

import logging
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace

import numpy as np

from ..catalog import Catalog
from ..config import check
from ..geometry import FloatArray
from .records import SoftObject

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True, eq=False)
class PlacedDetection:
    """One detection projected onto a shelf side.

    Attributes
    ----------
    side_id
        The side the camera was looking at.
    along_m
        Metres along the side's face (from ``face_start``) of the detection's centre.
    level
        Shelf level (0 = bottom) or -1 when unknown.
    position
        ``(2,)`` map metres of the centre on the face.
    probs
        ``(P,)`` float64 class probabilities over the catalog's products, summing to 1.
    frame
        Index of the frame it came from.
    """

    side_id: int
    along_m: float
    level: int
    position: FloatArray
    probs: FloatArray
    frame: int = -1


@dataclass(frozen=True, slots=True)
class VirtualMapParams:
    """How detections merge.

    Attributes
    ----------
    merge_fraction
        A detection merges into an object of the same side and level when their centres are closer than
        ``merge_fraction`` times the sum of their half-widths (so two neighbouring products, whose centres are
        a full sum of half-widths apart, stay separate).
    min_observations
        Objects seen fewer times are dropped from the final map (a single spurious detection is not a product).
    consolidate_fraction
        After merging, two objects of the same side, level and most likely product whose centres are closer
        than ``consolidate_fraction`` times that product's width are one product seen twice, and become one
        object (two facings of a product stand a full width apart). 0 turns this off.
    off_face_m
        Objects whose centre lies more than this beyond either end of their side's face are dropped. Detections
        are kept up to ``ProjectionParams.along_margin_m`` past the ends, so that a product at the end of a side
        is averaged whole; an *object* whose centre still lies past the end is a product of the next side seen
        at the corner. Measured on the 20 runs of the seed sweep (10 seeds x typical / harsh; offline
        re-segmentation of their saved virtual maps, nothing else tuned): 0 instead of keeping them raised the
        worst classification from 95.9 to 98.2 % and the worst object precision from 96.1 to 98.4 %, lowered the
        worst length error from 2.6 to 1.8 % and the worst department from 4.2 to 3.2 %, and lost no real
        object (recall unchanged on every run).
    """

    merge_fraction: float = 0.5
    min_observations: int = 2
    consolidate_fraction: float = 0.6
    off_face_m: float = 0.0

    def __post_init__(self) -> None:
        check(0 < self.merge_fraction <= 1, "merge_fraction must be in (0, 1]")
        check(self.min_observations >= 1, "min_observations must be >= 1")
        check(0 <= self.consolidate_fraction <= 1, "consolidate_fraction must be in [0, 1]")
        check(self.off_face_m >= 0, "off_face_m must be >= 0")


@dataclass(slots=True)
class _Acc:
    side_id: int
    level: int
    along_sum: float
    pos_sum: FloatArray
    prob_sum: FloatArray
    n: int

    @property
    def along(self) -> float:
        return self.along_sum / self.n

    @property
    def label(self) -> int:
        return int(np.argmax(self.prob_sum))

    def absorb(self, other: _Acc) -> None:
        """Take ``other``'s observations (an object of the same side)."""
        self.along_sum += other.along_sum
        self.pos_sum = self.pos_sum + other.pos_sum
        self.prob_sum = self.prob_sum + other.prob_sum
        self.n += other.n


def build_virtual_map(
    detections: Iterable[PlacedDetection],
    catalog: Catalog,
    params: VirtualMapParams | None = None,
    *,
    face_lengths: Mapping[int, float] | None = None,
) -> list[SoftObject]:
    """Merge detections into soft objects.

    Parameters
    ----------
    detections
        In frame order.
    catalog
        Gives each product's width (objects are full-size models of their most likely product).
    params
        Merge rule.
    face_lengths
        Metres of each side's face by side id; objects centred past an end (``params.off_face_m``) are dropped.
        None keeps every object.

    Returns
    -------
    list of SoftObject
        Sorted by side, then position along it; ids from 0 in that order.

    Notes
    -----
    Merging sums the class probabilities and renormalizes (each observation is one vote of confidence),
    averages the centres and counts observations. Each detection goes to the nearest compatible object of its
    side and level, else starts a new one.

    That online pass compares a detection with centres that are still moving, so pose noise can leave one
    product as two objects a fraction of its width apart. A second pass merges such pairs: same side, level
    and most likely product, centres closer than ``consolidate_fraction`` x its width, closest pair first.
    Objects on different sides are never merged: near a shelf corner nothing in the two sides' copies of a
    product tells which side it stands on.
    """
    params = params or VirtualMapParams()
    half = 0.5 * np.array([p.width_m for p in catalog.products])
    objects: dict[int, list[_Acc]] = {}
    for det in detections:
        h_det = float(half[int(np.argmax(det.probs))])
        best, best_d = None, np.inf
        for acc in objects.get(det.side_id, []):
            if acc.level != det.level and -1 not in (acc.level, det.level):
                continue
            d = abs(acc.along - det.along_m)
            h_obj = float(half[int(np.argmax(acc.prob_sum))])
            if d < params.merge_fraction * (h_det + h_obj) and d < best_d:
                best, best_d = acc, d
        if best is None:
            objects.setdefault(det.side_id, []).append(
                _Acc(det.side_id, det.level, det.along_m, det.position.astype(float), det.probs.astype(float), 1)
            )
        else:
            best.along_sum += det.along_m
            best.pos_sum = best.pos_sum + det.position
            best.prob_sum = best.prob_sum + det.probs
            best.n += 1
    kept = [a for accs in objects.values() for a in accs if a.n >= params.min_observations]
    if params.consolidate_fraction > 0:
        kept = _consolidate(kept, 2.0 * half, params.consolidate_fraction)
    if face_lengths is not None:
        kept = _on_face(kept, face_lengths, params.off_face_m)
    out: list[SoftObject] = []
    for side_id in sorted({a.side_id for a in kept}):
        for acc in sorted((a for a in kept if a.side_id == side_id), key=lambda a: a.along):
            probs = acc.prob_sum / acc.prob_sum.sum()
            out.append(
                SoftObject(
                    len(out),
                    side_id,
                    acc.along,
                    float(half[int(np.argmax(probs))]),
                    acc.level,
                    acc.pos_sum / acc.n,
                    probs,
                    acc.n,
                )
            )
    log.info("virtual map: %d objects", len(out))
    return out


def _consolidate(accs: list[_Acc], width: FloatArray, fraction: float) -> list[_Acc]:
    """Merge objects of one side, product and level whose centres are closer than ``fraction`` x its width."""
    groups: dict[tuple[int, int], list[_Acc]] = {}  # (side, most likely product) -> objects
    for a in accs:
        groups.setdefault((a.side_id, a.label), []).append(a)
    out: list[_Acc] = []
    merged = 0
    for (_, label), group in groups.items():
        limit = fraction * float(width[label])
        while len(group) > 1:
            centres = np.array([a.pos_sum / a.n for a in group])
            d = np.hypot(*(centres[:, None, :] - centres[None, :, :]).transpose(2, 0, 1))
            levels = np.array([a.level for a in group])
            clash = (levels[:, None] != levels[None, :]) & (levels[:, None] >= 0) & (levels[None, :] >= 0)
            d[clash] = np.inf
            np.fill_diagonal(d, np.inf)
            i, j = np.unravel_index(int(np.argmin(d)), d.shape)
            if not d[i, j] < limit:
                break
            keep, gone = (group[i], group[j]) if group[i].n >= group[j].n else (group[j], group[i])
            keep.absorb(gone)
            group.remove(gone)
            merged += 1
        out += group
    if merged:
        log.debug("virtual map: %d objects were one product seen twice", merged)
    return out


def _on_face(accs: list[_Acc], face_lengths: Mapping[int, float], margin: float) -> list[_Acc]:
    """The objects whose centre lies on their side's face, within ``margin`` of its ends."""
    out = [a for a in accs if -margin <= a.along <= face_lengths.get(a.side_id, np.inf) + margin]
    if len(out) < len(accs):
        log.debug("virtual map: %d objects centred past the end of their side dropped", len(accs) - len(out))
    return out


def renumber(objects: Iterable[SoftObject]) -> list[SoftObject]:
    """Objects with ids ``0 .. n-1`` in the given order."""
    return [replace(o, id=i) for i, o in enumerate(objects)]
