"""``change_map.png``: what changed, drawn on the store map and listed beside it.

Every change is a numbered badge on the map where it is, and a line of plain text under that number in the
panel on the right (department, product names, side, stretch, metres), so the map never carries overlapping
sentences and every mark can be looked up:

- department changes of one stretch are one band in front of the shelf face, filled with the colour of the
  department that now holds it and outlined in the colour of the one that lost it ("Skin care replaces
  Seasonal flu"), or outlined only where a department was removed;
- out of stock: a red cross; a confirmed move: an arrow from the old place (an exchange of two products is one
  double-headed line and one number); a possible move (not confirmed): a thin grey dashed arrow and a number
  in the panel's "check" list; a new or unknown product: a hollow teal circle; not filmed: a dark band; filmed
  but not seen (a row of facings hidden, e.g. by the box, or a facing not shown empty): a light dark band and
  a number, one for all such items of a side within half a metre of each other
  (:func:`~retailmap.memory.change_groups.not_seen_groups`: the facings are listed under the number), so a
  short side with several to check is not a heap of labels;
  first seen (no earlier run confirmed it, not a change): a thin pale band in front of the face, no number,
  one panel line with the count.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from ..maps import OccupancyGrid
from ..render.canvas import FONT, Canvas, Colour, Image, choose_scale
from ..render.labels import Label, place_labels
from .change_files import ChangesDocument
from .change_groups import department_groups, exchange_pairs, group_text, not_seen_groups, not_seen_text, place_text
from .run_docs import SideRecord

GAP_BGR: Colour = (0, 0, 220)
MOVE_BGR: Colour = (160, 0, 160)
POSSIBLE_BGR: Colour = (130, 130, 130)
NEW_BGR: Colour = (140, 120, 0)
SIDE_BGR: Colour = (170, 170, 170)
NOT_FILMED_BGR: Colour = (60, 60, 60)
FIRST_SEEN_BGR: Colour = (200, 200, 200)
MAX_PANEL_LINES = 40


def _aisle(side: SideRecord) -> np.ndarray:
    d = np.subtract(side.end, side.start)
    normal: np.ndarray = np.array([-d[1], d[0]]) / max(float(np.hypot(*d)), 1e-12)
    return normal


def _band(side: SideRecord, start_m: float, end_m: float, depth_m: float) -> tuple[np.ndarray, np.ndarray]:
    """The ``(4, 2)`` map quad of a side's stretch drawn ``depth_m`` deep into the aisle, and the aisle normal."""
    n = _aisle(side)
    a, b = np.array(side.point(start_m)), np.array(side.point(end_m))
    return np.array([a + n * 0.05, b + n * 0.05, b + n * depth_m, a + n * depth_m]), n


def _dashed(canvas: Canvas, a: np.ndarray, b: np.ndarray, colour: Colour, dash_m: float = 0.1) -> None:
    n = max(1, int(float(np.hypot(*(b - a))) / dash_m))
    for k in range(0, n, 2):
        canvas.polyline(np.array([a + (b - a) * k / n, a + (b - a) * min(k + 1, n) / n]), colour, thickness=2)
    canvas.arrow(a + (b - a) * max(0.0, 1 - 1.5 / n), b, colour, thickness=2)


def _panel(image: Image, lines: Sequence[tuple[str, Colour | None, bool]], scale: float) -> Image:
    """``image`` with a white panel on its right holding ``(text, swatch colour or None, heading)`` lines."""
    th = max(1, round(2 * scale))
    sizes = [cv2.getTextSize(t, FONT, scale, th + (1 if head else 0))[0] for t, _, head in lines]
    line = max((h for _, h in sizes), default=10) + 12
    sw = line - 6
    width = max((w for w, _ in sizes), default=100) + sw + 40
    height = max(image.shape[0], line * len(lines) + 20)
    out = np.full((height, image.shape[1] + width, 3), 255, np.uint8)
    out[: image.shape[0], : image.shape[1]] = image
    x0 = image.shape[1] + 12
    for i, (text, colour, head) in enumerate(lines):
        y = 10 + i * line
        x = x0
        if colour is not None:
            cv2.rectangle(out, (x, y + 3), (x + sw, y + sw), colour, -1)
            x += sw + 8
        cv2.putText(out, text, (x, y + sw - 2), FONT, scale, (0, 0, 0), th + (1 if head else 0), cv2.LINE_AA)
    return out


def render_change_map(
    grid: OccupancyGrid, sides: tuple[SideRecord, ...], doc: ChangesDocument, colours: dict[str, tuple[int, int, int]]
) -> Image:  # fmt: skip
    """The store map with every change numbered where it is and listed by number beside it (module notes)."""
    canvas = Canvas(grid, choose_scale(grid))
    by_id = {s.side_id: s for s in sides}
    for s in sides:
        canvas.polyline(np.array([s.start, s.end]), SIDE_BGR, thickness=2)
    badges: list[tuple[np.ndarray, str, Colour, np.ndarray]] = []  # at, number, colour, direction away from shelf
    panel: list[tuple[str, Colour | None, bool]] = []

    def item(at: np.ndarray, colour: Colour, text: str, away: np.ndarray, beside_m: float = 0.22) -> None:
        number = str(len(badges) + 1)
        badges.append((at + away * beside_m, number, colour, away))  # in the aisle beside its mark
        panel.append((f"{number}  {text}", colour, False))

    for nf in doc["not_filmed"]:
        side = by_id.get(nf["side_id"])
        if side is not None:
            quad, _ = _band(side, nf["start_m"], nf["end_m"], 0.2)
            canvas.polygon(quad, NOT_FILMED_BGR, fill_alpha=0.6, thickness=1)
    first = doc.get("first_seen", [])
    for f in first:  # quiet: not a change, no number
        side = by_id.get(f["side_id"])
        if side is not None and f["kind"] == "department":
            canvas.polygon(_band(side, f["start_m"], f["end_m"], 0.12)[0], FIRST_SEEN_BGR, fill_alpha=0.5, thickness=1)
    hidden = doc.get("not_seen", [])
    unseen = [(g, by_id[g["side_id"]]) for g in not_seen_groups(hidden) if g["side_id"] in by_id]
    for g, side in unseen:  # drawn under the other marks (a gap's cross on the same stretch stays whole)
        canvas.polygon(_band(side, g["start_m"], g["end_m"], 0.2)[0], NOT_FILMED_BGR, fill_alpha=0.35, thickness=1)
    groups = department_groups(doc)
    if groups:
        panel.append((f"Departments changed: {len(groups)} stretch(es)", None, True))
    for g in groups:
        side = by_id.get(g["side_id"])
        if side is None:
            continue
        quad, n = _band(side, g["start_m"], g["end_m"], 0.35)
        grey = (120, 120, 120)
        fill = colours.get(g["gained"][0]["department_id"], grey) if g["gained"] else None
        edge = colours.get(g["lost"][0]["department_id"], grey) if g["lost"] else fill or grey
        if fill is not None:
            canvas.polygon(quad, fill, fill_alpha=0.9, thickness=0)
        canvas.polygon(quad, edge, thickness=4)
        item((quad[2] + quad[3]) / 2, fill or edge, group_text(g), n, beside_m=0.12)
    if doc["gaps"]:
        panel.append((f"Out of stock: {len(doc['gaps'])} facing(s)", None, True))
    for gap in doc["gaps"]:
        c = np.array(gap["position"])
        r = 0.12
        canvas.polyline(np.array([c - r, c + r]), GAP_BGR, thickness=3)
        canvas.polyline(np.array([c + np.array([-r, r]), c + np.array([r, -r])]), GAP_BGR, thickness=3)
        away = _aisle(by_id[gap["side_id"]]) if gap["side_id"] in by_id else np.zeros(2)
        name = gap.get("name", gap["expected_product_id"])
        item(c, GAP_BGR, f"{name} out of stock, {place_text(gap)}", away)
    moves = exchange_pairs(doc["products_moved"])
    if moves:
        panel.append((f"Products moved: {len(doc['products_moved'])} (confirmed)", None, True))
    for m, other in moves:
        to = np.array(m["position"])
        src = None if m["from"] is None else np.array(m["from"]["position"])
        if src is not None:
            canvas.arrow(src, to, MOVE_BGR, thickness=3)
            if other is not None:
                canvas.arrow(to, src, MOVE_BGR, thickness=3)
        for end in [to] if src is None else [to, src]:
            canvas.polygon(_square(end, 0.06), MOVE_BGR, fill_alpha=1.0, thickness=1)
        away = _aisle(by_id[m["side_id"]]) if m["side_id"] in by_id else np.zeros(2)
        if other is not None:
            text = f"{m['name']} and {other['name']} exchanged ({place_text(m)} / {place_text(other)})"
        else:
            text = f"{m['name']} now {place_text(m)}" + ("" if m["from"] is None else f", was {place_text(m['from'])}")
        item(to, MOVE_BGR, text, away)
    if doc["possible_moves"]:
        panel.append((f"Possible moves, not confirmed (check): {len(doc['possible_moves'])}", None, True))
    for m in doc["possible_moves"]:
        to = np.array(m["position"])
        if m["from"] is not None:
            _dashed(canvas, np.array(m["from"]["position"]), to, POSSIBLE_BGR)
        away = _aisle(by_id[m["side_id"]]) if m["side_id"] in by_id else np.zeros(2)
        was = "" if m["from"] is None else f", had been {place_text(m['from'])}"
        why = " (its old place is empty)" if m["evidence"] == "emptied" else ""
        text = f"{m['name']}? read instead of {m['replaced_product_id']}, {place_text(m)}{was}{why}"
        item(to, POSSIBLE_BGR, text, away)
    if doc["new_products"]:
        panel.append((f"New / unknown products: {len(doc['new_products'])}", None, True))
    for p in doc["new_products"]:
        c = canvas.px(np.array(p["position"]))[0]
        radius = max(6, round(0.07 * canvas.scale / grid.frame.resolution))
        cv2.circle(canvas.image, (int(c[0]), int(c[1])), radius, NEW_BGR, 3, cv2.LINE_AA)
        away = _aisle(by_id[p["side_id"]]) if p["side_id"] in by_id else np.zeros(2)
        what = "unknown product" if p["reason"] == "unsure" else f"{p['name']} (new to the store)"
        item(np.array(p["position"]), NEW_BGR, f"{what}, {place_text(p)}", away)
    if doc["not_filmed"]:
        panel.append((f"Not filmed, not compared: {len(doc['not_filmed'])} stretch(es)", NOT_FILMED_BGR, True))
    if first:
        panel.append((f"First seen, not compared (no earlier run confirmed them): {len(first)}", None, False))
    if hidden:
        panel.append((f"Not seen (box in front?) or not shown empty, check: {len(hidden)}", None, True))
    for grp, side in unseen:
        quad, n = _band(side, grp["start_m"], grp["end_m"], 0.2)
        texts = [not_seen_text(u) for u in grp["items"]]
        if len(texts) == 1:
            item((quad[2] + quad[3]) / 2, NOT_FILMED_BGR, f"side {grp['side_id']} {texts[0]}", n, beside_m=0.12)
            continue
        head = f"side {grp['side_id']}, {grp['start_m']:.2f}-{grp['end_m']:.2f} m: {len(texts)} to check"
        item((quad[2] + quad[3]) / 2, NOT_FILMED_BGR, head, n, beside_m=0.12)
        panel.extend((f"      {t}", None, False) for t in texts)  # under its number, one mark on the map
    if not panel:
        panel.append(("No change against the confirmed state", None, True))
    if len(panel) > MAX_PANEL_LINES:
        more = len(panel) - MAX_PANEL_LINES + 1
        panel = [*panel[: MAX_PANEL_LINES - 1], (f"... {more} more lines in changes.csv", None, True)]
    flip = np.array([1.0, -1.0])  # map y up, image y down
    place_labels(
        canvas.image,
        [Label(tuple(map(float, canvas.px(at)[0])), num, col, tuple(map(float, away * flip)))  # type: ignore[arg-type]
         for at, num, col, away in badges],
        font_scale=canvas.text_scale * 0.8,
    )  # fmt: skip
    canvas.image = _panel(canvas.image, panel, canvas.text_scale * 0.7)
    sm = doc["summary"]
    canvas.title(
        f"{doc['store']}: run {doc['run']['seq']} vs confirmed state - {len(groups)} department stretch(es) "
        f"changed, {sm['gaps']} out of stock, {sm['products_moved']} moved"
        + (f", {sm.get('possible_moves', 0)} to check" if sm.get("possible_moves") else "")
    )
    return canvas.image


def _square(c: np.ndarray, r: float) -> np.ndarray:
    return np.asarray(c + np.array([[-r, -r], [r, -r], [r, r], [-r, r]]), dtype=np.float64)
