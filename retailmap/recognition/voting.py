"""Gaussian vote stamps into one heat map per product, and soft detections from the maxima.

A sum of Gaussian stamps centred at the vote positions is the impulse image of the votes blurred once by the
Gaussian, so votes are accumulated as weighted impulses on a coarse grid (``heat_cell_px``) and each map is
blurred a single time. Classes whose summed vote weight cannot reach the detection threshold get no map
(``vote_floor``).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import maximum_filter

from .nbnn import Matches
from .params import RecognitionParams
from .records import Detection, TemplateLibrary


@dataclass(frozen=True, slots=True)
class HeatMaps:
    """Blurred vote maps of the classes that received enough votes.

    Attributes
    ----------
    classes
        ``(A,)`` int class of each map, ascending: the classes with votes whose summed vote weight is at least
        ``vote_floor x threshold`` (all classes with votes when ``vote_floor`` is 0).
    heat
        ``(A, S, Hc, Wc)`` float32 per class and scale; a cell is ``cell`` x ``cell`` frame pixels. A stamp of
        weight w has peak w, so heat values are summed vote weights of coherent votes.
    cell
        Cell side in frame pixels.
    """

    classes: NDArray[np.int64]
    heat: NDArray[np.float32]
    cell: int

    def class_heat(self) -> NDArray[np.float32]:
        """Return ``(A, Hc, Wc)`` heat summed over scales."""
        return np.asarray(self.heat.sum(axis=1), np.float32)


def heat_maps(
    positions: NDArray[np.float32],
    matches: Matches,
    library: TemplateLibrary,
    frame_shape: tuple[int, ...],
    params: RecognitionParams,
) -> HeatMaps:
    """Accumulate the votes of ``matches`` into blurred per-class heat maps.

    Parameters
    ----------
    positions
        ``(N, 2)`` float32 ``(x, y)`` frame positions of the frame descriptors.
    matches
        Matches of those descriptors (:mod:`.nbnn`).
    library
        The library the matches index into.
    frame_shape
        ``(H, W, ...)`` of the frame.
    params
        ``sigma_px``, ``heat_cell_px``, ``threshold`` and ``vote_floor`` are used.

    Notes
    -----
    A match of frame descriptor i (position p_i) to library descriptor j (offset v_j, class S) votes at
    p_i + v_j with weight w_ij into H_S: H_S(x) = sum w_ij exp(-||x - p_i - v_j||^2 / (2 sigma^2)).
    With ``scale_invariant`` (photos of unknown scale) sigma is ``sigma_px`` times the view's scale and each map is
    divided by the number of frame descriptors its product box holds, (w h) / frame_step^2: heat is then coherent
    vote weight per descriptor of the product, comparable between a 60 px and a 600 px product, and ``threshold`` is
    in those units. Each stamp peaks at its weight (the discretized kernel overshoots by < 1e-4 for sigma >= 1
    cell), so max_x H_S(x) <= W_S = sum_ij w_ij over the votes of S inside the frame, summed over scales too. A
    class with W_S < threshold can never make a detection; it could only add a small probability to another class's
    detection. Classes with W_S < ``vote_floor`` x ``threshold`` are therefore dropped before any map is made: with
    ``vote_floor`` < 1 the detections' peaks, labels and scores are those without pruning (the sub-cell refinement
    could only move if a dropped class were the strongest next to a peak), and at 1,000 products
    most voted classes fall below the floor.
    """
    cell = params.heat_cell_px
    hc, wc = -(-frame_shape[0] // cell), -(-frame_shape[1] // cell)
    n_s = len(library.scales)
    at = positions[matches.query] + library.offsets[matches.neighbour]
    col = np.floor(at[:, 0] / cell).astype(np.int64)
    row = np.floor(at[:, 1] / cell).astype(np.int64)
    inside = np.flatnonzero((col >= 0) & (col < wc) & (row >= 0) & (row < hc))
    nb, weight = matches.neighbour[inside], matches.weight[inside]
    cls = library.labels[nb].astype(np.int64)
    classes, dense = _kept_classes(cls, weight, library.n_classes, params.vote_floor * params.threshold)
    keep = dense >= 0
    if not keep.all():
        inside, nb, weight, dense = inside[keep], nb[keep], weight[keep], dense[keep]
    n_maps = len(classes) * n_s
    slot = dense * n_s + library.scale_index[nb]
    flat = (slot * hc + row[inside]) * wc + col[inside]
    impulses = np.bincount(flat, weights=weight, minlength=n_maps * hc * wc).astype(np.float32)
    per_map = impulses.reshape(n_maps, hc, wc)
    sig = _sigmas(library, params) / cell
    for k in np.flatnonzero(np.bincount(slot, minlength=n_maps)):
        s = float(sig[k % n_s])
        cv2.GaussianBlur(per_map[k], (0, 0), s, dst=per_map[k], borderType=cv2.BORDER_CONSTANT)  # in place
        per_map[k] *= np.float32(2.0 * np.pi * s * s)  # a unit impulse blurred by a unit-mass Gaussian peaks there
    heat = per_map.reshape(len(classes), n_s, hc, wc)
    if params.scale_invariant:
        heat /= _descriptor_counts(library, params)[classes][:, :, None, None]
    return HeatMaps(classes, heat, cell)


def _sigmas(library: TemplateLibrary, params: RecognitionParams) -> NDArray[np.float64]:
    """Vote stamp sigma per library scale: ``sigma_px``, times the view's scale when ``scale_invariant``."""
    s = np.asarray(library.scales, np.float64)
    if not params.scale_invariant:
        return np.full(len(s), params.sigma_px)
    return np.maximum(params.sigma_px * s, float(params.heat_cell_px))


def _descriptor_counts(library: TemplateLibrary, params: RecognitionParams) -> NDArray[np.float32]:
    """``(C, S)`` frame descriptors a product box holds at each scale: (w h) / frame_step^2, at least 1."""
    wh = library.boxes_px[:, :, 0] * library.boxes_px[:, :, 1]
    return np.asarray(np.maximum(wh / params.frame_step_px**2, 1.0), np.float32)


def _kept_classes(
    cls: NDArray[np.int64], weight: NDArray[np.float32], n_classes: int, floor: float
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Return the classes that get a map (ascending) and each vote's map index (-1: class dropped)."""
    count = np.bincount(cls, minlength=n_classes)
    kept = count > 0
    if floor > 0:
        kept &= np.bincount(cls, weights=weight, minlength=n_classes) >= floor
    classes = np.flatnonzero(kept).astype(np.int64)
    lut = np.full(n_classes, -1, np.int64)
    lut[classes] = np.arange(len(classes))
    return classes, lut[cls]


def detections(
    maps: HeatMaps, library: TemplateLibrary, params: RecognitionParams, level: float = 1.0
) -> list[Detection]:
    """Turn heat-map maxima above ``params.threshold`` into soft detections.

    ``level`` is the factor the photo was resized by (a pyramid level): view heights are divided by it to give
    the product's height in the photo for ``threshold_small_px``; an enlarged level (``level`` > 1) takes the
    full ``threshold`` for every view.

    Notes
    -----
    The maxima are taken on M(x) = max_S H_S(x); a maximum is a candidate when it reaches ``threshold`` or,
    with ``scale_invariant`` and ``threshold_small_px`` > 0, ``threshold`` x min(1, h / ``threshold_small_px``)
    for the height h of its winning view (:class:`~.params.RecognitionParams`). Going from the strongest down, a
    maximum whose centre lies within ``overlap`` x the box of an accepted detection (on both axes) is the same
    object and is dropped;
    so overlapping evidence for different classes ends as ONE object. Its probabilities are
    p_S proportional to max of H_S within one sigma of the maximum, over every class, keeping the top-k and
    renormalizing them to sum to 1.
    """
    if len(maps.classes) == 0:
        return []
    ch = maps.class_heat()
    best = ch.max(axis=0)
    r = max(1, round(params.sigma_px / maps.cell))
    # compare view heights in this level's pixels; an enlarged level (> 1) gets no ramp: it shows small products
    # larger than their descriptor windows, which is what the ramp makes up for at the photo's own scale
    ramp = params.threshold_small_px * level if params.scale_invariant and level <= 1.0 else 0.0
    lowest = params.threshold * _ramp(float(library.boxes_px[:, :, 1].min()), ramp) if ramp > 0 else params.threshold
    peaks = (best == maximum_filter(best, size=2 * r + 1, mode="constant")) & (best >= lowest)
    rows, cols = np.nonzero(peaks)
    order = np.argsort(-best[rows, cols], kind="stable")
    out: list[Detection] = []
    accepted: list[tuple[float, float, float, float]] = []
    for i in order:
        rr, cc = int(rows[i]), int(cols[i])
        a = int(np.argmax(ch[:, rr, cc]))
        c = int(maps.classes[a])
        si = int(np.argmax(maps.heat[a, :, rr, cc]))
        w, h = (float(v) for v in library.boxes_px[c, si])
        if ramp > 0 and best[rr, cc] < params.threshold * _ramp(h, ramp):
            continue  # a small view's peak below its share of the threshold: not a detection, suppresses nothing
        x, y = _refine(best, rr, cc, maps.cell)
        if any(
            abs(x - ax) < params.overlap * max(w, aw) and abs(y - ay) < params.overlap * max(h, ah)
            for ax, ay, aw, ah in accepted
        ):
            continue
        accepted.append((x, y, w, h))
        window = ch[:, max(0, rr - r) : rr + r + 1, max(0, cc - r) : cc + r + 1].max(axis=(1, 2))
        top = np.argsort(-window, kind="stable")[: params.top_k]
        top = top[window[top] > 0]
        p = window[top] / window[top].sum()
        probs = tuple((library.product_ids[int(maps.classes[t])], float(v)) for t, v in zip(top, p, strict=True))
        out.append(Detection(x - w / 2.0, y - h / 2.0, w, h, probs[0][0], float(best[rr, cc]), probs))
        if len(out) >= params.max_detections:
            break
    return out


def _ramp(h: float, ramp_px: float) -> float:
    """Share of the threshold a view ``h`` pixels high must reach: ``min(1, h / ramp_px)``."""
    return min(1.0, h / ramp_px) if h > 0 else 1.0


def _refine(m: NDArray[np.float32], r: int, c: int, cell: int) -> tuple[float, float]:
    """Sub-cell peak position (pixels): centroid of the 3 x 3 neighbourhood above its minimum."""
    r0, c0 = max(0, r - 1), max(0, c - 1)
    patch = m[r0 : r + 2, c0 : c + 2].astype(np.float64)
    patch = patch - patch.min()
    total = patch.sum()
    if total <= 0:
        return (c + 0.5) * cell, (r + 0.5) * cell
    ys, xs = np.mgrid[r0 : r0 + patch.shape[0], c0 : c0 + patch.shape[1]]
    return (float((xs * patch).sum() / total) + 0.5) * cell, (float((ys * patch).sum() / total) + 0.5) * cell
