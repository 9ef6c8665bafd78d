"""Where the text tags of an annotated image go: one name tag per run of facings, a confidence per box, no overlaps.

A wide shelf photo holds 30-40 products 60-110 px wide, most of them in runs of 2-3 facings of one product; a
name tag per box either truncates the name to a few letters or covers its neighbours' tags. So boxes of one
label standing side by side in one row share one name tag, wrapped to the run's width, and each box keeps its
own small confidence tag inside its bottom edge. Name tags are placed strongest run first at the first of a few
candidate positions (inside the top, above, below, inside the middle) that overlaps no tag placed before.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import cv2

from ..recognition.records import Detection

FONT = cv2.FONT_HERSHEY_SIMPLEX
MAX_LINES = 2
"""Lines a name is wrapped to before it is shortened (``~`` marks a cut)."""
MIN_TAG_CHARS = 10
"""A name tag is at least as wide as this many characters, even over a narrow box."""


@dataclass(frozen=True, slots=True)
class Tag:
    """One text tag: its rectangle in image pixels, its text lines, and which detections it belongs to."""

    x: int
    y: int
    w: int
    h: int
    lines: tuple[str, ...]
    members: tuple[int, ...]
    """Indices (into the detections) of the boxes the tag names."""

    def overlap(self, other: Tag) -> int:
        """Area shared with ``other`` (pixels)."""
        dx = min(self.x + self.w, other.x + other.w) - max(self.x, other.x)
        dy = min(self.y + self.h, other.y + other.h) - max(self.y, other.y)
        return max(0, dx) * max(0, dy)


def text_style(shape: tuple[int, ...]) -> tuple[float, int]:
    """Font scale and stroke width for an image of ``shape``: legible from 320 px to 4K frames."""
    scale = max(0.4, min(shape[0], shape[1]) / 1100.0)
    return scale, max(1, round(2 * scale))


def facing_runs(detections: Sequence[Detection]) -> list[list[int]]:
    """Group detections of one catalog label standing side by side in one row (unknowns stay alone).

    Two boxes are neighbours when they overlap vertically by at least half the lower one and the gap between
    them is at most a quarter of the wider one; a run is a connected set of neighbours.
    """
    parent = list(range(len(detections)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, a in enumerate(detections):
        for j in range(i + 1, len(detections)):
            b = detections[j]
            if a.label is None or a.label != b.label:
                continue
            v = min(a.y + a.h, b.y + b.h) - max(a.y, b.y)
            gap = max(a.x, b.x) - min(a.x + a.w, b.x + b.w)
            if v >= 0.5 * min(a.h, b.h) and gap <= 0.25 * max(a.w, b.w):
                parent[root(j)] = root(i)
    runs: dict[int, list[int]] = {}
    for i in range(len(detections)):
        runs.setdefault(root(i), []).append(i)
    return list(runs.values())


def wrap(text: str, width: int, scale: float, thick: int, max_lines: int = MAX_LINES) -> tuple[str, ...]:
    """Break ``text`` at spaces into at most ``max_lines`` lines of at most ``width`` pixels; cut with ``~``."""

    def fits(s: str) -> bool:
        return cv2.getTextSize(s, FONT, scale, thick)[0][0] <= width

    def cut(s: str) -> str:
        while len(s) > 1 and not fits(s + "~"):
            s = s[:-1]
        return s + "~"

    lines: list[str] = []
    words = text.split()
    while words:
        line = words.pop(0)
        while words and fits(f"{line} {words[0]}"):
            line = f"{line} {words.pop(0)}"
        if words and len(lines) == max_lines - 1:  # the last line: the rest of the name, shortened
            line, words = cut(" ".join([line, *words])), []
        elif not fits(line):  # one word wider than the tag
            line = cut(line)
        lines.append(line)
    return tuple(lines) or ("",)


def _size(lines: Sequence[str], scale: float, thick: int) -> tuple[int, int, int]:
    """Width, height of a tag holding ``lines`` (4 px padding) and the height of one line."""
    sizes = [cv2.getTextSize(s, FONT, scale, thick) for s in lines]
    line_h = max(th + base for (_, th), base in sizes) + 2
    return max(tw for (tw, _), _ in sizes) + 4, line_h * len(lines) + 2, line_h


def confidence_tags(detections: Sequence[Detection], shape: tuple[int, ...]) -> list[Tag]:
    """One tag per box with its confidence (``? 0.45`` for an unknown product), inside the box's bottom edge."""
    scale, thick = text_style(shape)
    small = 0.85 * scale
    out = []
    for i, d in enumerate(detections):
        text = f"{'? ' if d.label is None else ''}{d.confidence:.2f}"
        tw, th, _ = _size([text], small, thick)
        x = _clip(round(d.x + (d.w - tw) / 2), tw, shape[1])
        y = _clip(round(d.y + d.h - th - 1), th, shape[0])
        out.append(Tag(x, y, tw, th, (text,), (i,)))
    return out


def name_tags(
    detections: Sequence[Detection],
    shape: tuple[int, ...],
    names: Mapping[str, str] | None = None,
    taken: Sequence[Tag] = (),
) -> list[Tag]:
    """Place one name tag per run of facings (:func:`facing_runs`), strongest run first, avoiding ``taken``.

    Each tag is wrapped to the run's width (at least :data:`MIN_TAG_CHARS` characters) and put at the first of
    inside-top, above, below and inside-middle of the run's box that overlaps no tag placed before (the least
    overlapping one if every candidate does), always inside the image.
    """
    scale, thick = text_style(shape)
    char_w = cv2.getTextSize("n", FONT, scale, thick)[0][0]
    runs = facing_runs(detections)
    runs.sort(key=lambda r: -max(detections[i].confidence for i in r))
    placed: list[Tag] = list(taken)
    out = []
    for run in runs:
        ds = [detections[i] for i in run]
        x0, y0 = min(d.x for d in ds), min(d.y for d in ds)
        x1, y1 = max(d.x + d.w for d in ds), max(d.y + d.h for d in ds)
        label = ds[0].label
        title = "? unknown" if label is None else (names or {}).get(label, label)
        lines = wrap(title, max(round(x1 - x0) - 4, MIN_TAG_CHARS * char_w), scale, thick)
        tw, th, _ = _size(lines, scale, thick)
        cx = round((x0 + x1 - tw) / 2) if tw > x1 - x0 else round(x0)
        spots = [(cx, round(y0)), (cx, round(y0) - th), (cx, round(y1)), (cx, round((y0 + y1 - th) / 2))]
        best: Tag | None = None
        best_cost = -1
        for sx, sy in spots:
            tag = Tag(_clip(sx, tw, shape[1]), _clip(sy, th, shape[0]), tw, th, lines, tuple(run))
            cost = sum(tag.overlap(p) for p in placed)
            if best is None or cost < best_cost:
                best, best_cost = tag, cost
            if cost == 0:
                break
        assert best is not None
        placed.append(best)
        out.append(best)
    return out


def _clip(v: int, size: int, limit: int) -> int:
    return int(min(max(v, 0), max(0, limit - size)))
