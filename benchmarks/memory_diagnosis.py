"""Why a store-memory change report missed or invented something, read from the runs (diagnoses, not scores).

Used by ``bench_memory.py`` for its findings: each emptied facing the report missed (:func:`missed_gaps`), gap
reported where none was emptied (:func:`false_gaps`), department change reported wrong or missed
(:func:`department_misses`) and item reported on an unchanged store (:func:`unchanged_items`), each named with
what the base run left unconfirmed there, or which candidate rule kept it out.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any


def _objects_near(run: Path, pos: list[float], level: int, radius: float) -> list[dict[str, Any]]:
    objs = json.loads((run / "virtual_map.json").read_text())["objects"]
    return [
        o for o in objs
        if int(o["level"]) == level and math.hypot(o["position"][0] - pos[0], o["position"][1] - pos[1]) <= radius
    ]  # fmt: skip


def _outside_extent(base_obj: dict[str, Any], latest: Path) -> str | None:
    """Whether a facing (the base run's object of it) lies outside, or within the gap rules' edge margin of, the
    stretch the latest run's objects cover on its side: such a facing is never a gap candidate."""
    from retailmap.memory.gaps import GapParams

    side = int(base_obj["side_id"])
    objs = [o for o in json.loads((latest / "virtual_map.json").read_text())["objects"] if int(o["side_id"]) == side]
    if not objs:
        return None
    lo, hi = min(o["start_m"] for o in objs), max(o["end_m"] for o in objs)
    centre, margin = (base_obj["start_m"] + base_obj["end_m"]) / 2, GapParams().edge_margin_m
    length = next(
        sd["length_m"] for sd in json.loads((latest / "departments.json").read_text())["sides"] if sd["side_id"] == side
    )
    where = f"its centre {centre:.2f} m along run side {side} ({length:.2f} m long)"
    if not lo + margin <= centre <= hi - margin:
        return (
            f"not a candidate: {where} is not {margin:g} m inside the stretch the latest run's objects cover there "
            f"({lo:.2f}-{hi:.2f} m): the last facing of a side, once empty, shortens that stretch"
        )
    level = [o for o in objs if int(o["level"]) == int(base_obj["level"])]
    lv_lo, lv_hi = min(o["start_m"] for o in level), max(o["end_m"] for o in level)
    if centre > lv_hi or centre < lv_lo:
        return (
            f"dropped, not listed: {where}; the latest run saw nothing on level {base_obj['level']} beyond it "
            f"(its objects there cover {lv_lo:.2f}-{lv_hi:.2f} m), so the facing has no product seen next to it "
            "on that side and the facings past it lie outside the stretch judged"
        )
    return None


def missed_gaps(truth: Path, changes: Path, base: Path, latest: Path) -> list[str]:
    """Why each emptied facing the report missed was missed, read from the runs (a diagnosis, not a score).

    ``base run did not see it``: no object of its product near it in the base run, so it was never confirmed there;
    ``latest run saw nothing within 0.3 m``: that stretch of its level was hidden in the latest run (the box in
    front, or not filmed), which the report names in a warning; ``the latest run read pXXXX there``: another
    product detected over it (looked at in the frames, not shown a gap); otherwise ``missed by the gap rules``.
    """
    emptied = json.loads(truth.read_text())["changes"]["emptied"]
    doc = json.loads((changes / "changes.json").read_text())
    gaps = doc["gaps"]
    listed = [u for u in doc["not_seen"] if "reason" in u]
    out = []
    for e in emptied:
        half = (float(e["end_m"]) - float(e["start_m"])) / 2
        found = any(
            int(g["level"]) == int(e["level"])
            and math.hypot(g["position"][0] - e["position"][0], g["position"][1] - e["position"][1]) <= half + 0.1
            for g in gaps
        )
        if found:
            continue
        check = [
            u for u in listed
            if int(u["level"]) == int(e["level"])
            and math.hypot(u["position"][0] - e["position"][0], u["position"][1] - e["position"][1]) <= half + 0.1
        ]  # fmt: skip
        if check:
            ev = check[0]["evidence"] or {}
            where = f"truth side {e['side_id']} level {e['level']} {e['start_m']:.2f} m"
            head = f"{e['product_id']} ({where}): listed not seen"
            if check[0]["reason"] == "hidden" and not ev.get("frames_in_view"):
                out.append(f"{head}, {_never_in_view(truth, latest, e['position'])}")
                continue
            what = {"hidden": "hidden from the camera (clear views",
                    "stocked": "print or colour seen there (edge share", "no_frames": "no frames to look at (",
                    "bare_before": "bare in the confirming run too (edge share"}[check[0]["reason"]]  # fmt: skip
            val = ev.get("clear_views", 0) if check[0]["reason"] == "hidden" else ev.get("edge_fraction")
            out.append(f"{head}, {what} {val}, in view {ev.get('frames_in_view', 0)})")
            continue
        seen = [
            o for o in _objects_near(base, e["position"], int(e["level"]), half + 0.1) if o["label"] == e["product_id"]
        ]
        if not seen:
            why = "base run did not see it"
            blind = _blind_at(base, e["position"])
            why += f": {blind}" if blind else ""
        elif not _objects_near(latest, e["position"], int(e["level"]), 0.3):
            why = "latest run saw nothing within 0.3 m"
        else:
            here = min(
                seen, key=lambda o: math.hypot(o["position"][0] - e["position"][0], o["position"][1] - e["position"][1])
            )
            why = _outside_extent(here, latest) or _read_as_other(latest, e, half) or "missed by the gap rules"
        out.append(f"{e['product_id']} (truth side {e['side_id']} level {e['level']} {e['start_m']:.2f} m): {why}")
    return out


def _read_as_other(latest: Path, e: dict[str, Any], half: float) -> str | None:
    """Whether the latest run read another product over the emptied facing (a phantom naming a lookalike)."""
    other = [
        o for o in _objects_near(latest, e["position"], int(e["level"]), half) if o["label"] != e["product_id"]
    ]  # fmt: skip
    if not other:
        return None
    o = min(other, key=lambda o: math.hypot(o["position"][0] - e["position"][0], o["position"][1] - e["position"][1]))
    return (
        f"the latest run read {o['label']} there (probability {o['confidence']:.2f}, {o['observations']} frames): "
        "a detection, a gap only where its frames show the shelf back and the confirming run's the pack"
    )


def _never_in_view(truth: Path, latest: Path, pos: list[float]) -> str:
    """Why a facing was in view of no frame within the view limits: the camera's closest approach to it over
    the latest run's frames (processed poses) and, if the box stands within 1 m of it, how far."""
    import numpy as np

    from retailmap.memory.gap_evidence import run_inputs
    from retailmap.memory.shelf_view import ViewParams, read_processed_poses
    from retailmap.upload.any_upload import read_upload

    upload = read_upload(run_inputs(latest)["upload"])
    poses = read_processed_poses(latest / "poses.csv")
    at = [p for t in upload.frame_stamps if (p := poses.interpolate(float(t))) is not None]
    near = min(float(np.hypot(*(np.asarray(pos) - upload.camera.optical_in_map(p)[1][:2]))) for p in at)
    why = f"never in view within {ViewParams().max_view_m:g} m (the camera came no closer than {near:.2f} m"
    box = json.loads(truth.read_text()).get("obstacle")
    if box and math.hypot(box["center"][0] - pos[0], box["center"][1] - pos[1]) <= 1.0:
        d = math.hypot(box["center"][0] - pos[0], box["center"][1] - pos[1])
        why += f": the robot drove round the box, its centre {d:.2f} m from the facing"
    return why + ")"


def false_gaps(truth: Path, changes: Path, latest: Path) -> list[str]:
    """What the shelf really held at each reported gap that is not an emptied facing (a diagnosis, not a score)."""
    t = json.loads(truth.read_text())
    emptied, moved = t["changes"]["emptied"], t["changes"]["products_moved"]
    out = []
    for g in json.loads((changes / "changes.json").read_text())["gaps"]:

        def here(q: dict[str, Any], g: dict[str, Any] = g) -> bool:
            half = (float(q["end_m"]) - float(q["start_m"])) / 2
            d = math.hypot(g["position"][0] - q["position"][0], g["position"][1] - q["position"][1])
            return int(q["level"]) == int(g["level"]) and d <= half + 0.1

        if any(here(e) for e in emptied):
            continue

        def dist(q: dict[str, Any], g: dict[str, Any] = g) -> float:
            return math.hypot(g["position"][0] - q["position"][0], g["position"][1] - q["position"][1])

        there = [q for q in t["products"] if here(q)]
        what = min(there, key=dist)["product_id"] if there else None
        if what is not None and any(here(m) and m["product_id"] == what for m in moved):
            why = f"{what} moved in here, not detected by the latest run"
        elif what == g["expected_product_id"]:
            why = "still on the shelf, not detected by the latest run"
        else:
            why = f"truth has {what or 'nothing'} here"
        out.append(
            f"{g['expected_product_id']} (run side {g['side_id']} level {g['level']} {g['start_m']:.2f} m): {why}"
        )
    return out


def _base_gaps(base_run: Path) -> dict[int, str]:
    """Per run side, what the base run left unconfirmed there: no department at all, or stretches not filmed."""
    out = {}
    for sd in json.loads((base_run / "departments.json").read_text())["sides"]:
        holes = ", ".join(f"{h['start_m']:.2f}-{h['end_m']:.2f} m" for h in sd.get("not_filmed", []))
        if not sd["departments"]:
            out[sd["side_id"]] = (
                f"the base run segmented nothing on side {sd['side_id']} ({sd['length_m']:.2f} m, "
                f"filmed {100 * sd['filmed_fraction']:.0f} %): no confirmed department there"
            )
        elif holes:
            out[sd["side_id"]] = (
                f"the base run filmed {100 * sd['filmed_fraction']:.0f} % of side {sd['side_id']} "
                f"(not {holes}): nothing confirmed there"
            )
    return out


def _blind_at(base_run: Path, position: list[float], side_id: int | None = None) -> str | None:
    """What the base run left unconfirmed at a map position (on run side ``side_id``, else the nearest side):
    its side segmented nothing, or that stretch was not filmed."""
    best: tuple[float, dict[str, Any], float] | None = None
    for sd in json.loads((base_run / "departments.json").read_text())["sides"]:
        if side_id is not None and sd["side_id"] != side_id:
            continue
        (ax, ay), (bx, by) = sd["face_start"], sd["face_end"]
        length = math.hypot(bx - ax, by - ay)
        ux, uy = (bx - ax) / length, (by - ay) / length
        along = (position[0] - ax) * ux + (position[1] - ay) * uy
        off = abs((position[0] - ax) * uy - (position[1] - ay) * ux)
        if off <= 0.35 and -0.05 <= along <= length + 0.05 and (best is None or off < best[0]):
            best = (off, sd, along)
    if best is None:
        return None
    _off, sd, along = best
    if not sd["departments"]:
        return _base_gaps(base_run)[sd["side_id"]]
    if any(h["start_m"] - 0.05 <= along <= h["end_m"] + 0.05 for h in sd.get("not_filmed", [])):
        return f"at {along:.2f} m along side {sd['side_id']}, {_base_gaps(base_run)[sd['side_id']]}"
    return None


def department_misses(truth: Path, changes: Path, base_run: Path, latest: Path) -> list[str]:
    """Why each wrong or missed department change happened, read from the runs (a diagnosis, not a score).

    A report is wrong when no true change of its department on its face overlaps it; a true change is missed
    when no right report overlaps it. Each names what the base run left unconfirmed on that side, if anything.
    """
    from retailmap.memory.change_metrics import _truth_face
    from retailmap.memory.run_docs import read_run

    t = json.loads(truth.read_text())
    true_deps = t["changes"]["departments"]
    sides = read_run(latest).sides
    placed = {s.side_id: m for s in sides if (m := _truth_face(s, t["sides"])) is not None}
    blind = _base_gaps(base_run)
    out, hit = [], set()
    for d in json.loads((changes / "changes.json").read_text())["departments"]:
        m = placed.get(d["side_id"])
        if m is None:
            continue
        face, s0, s1 = m
        length = next(s.length_m for s in sides if s.side_id == d["side_id"])
        a, b = sorted((s0 + (s1 - s0) / length * d["start_m"], s0 + (s1 - s0) / length * d["end_m"]))
        hits = [
            i
            for i, q in enumerate(true_deps)
            if q["side_id"] == face["id"]
            and q["department_id"] == d["department_id"]
            and min(b, q["end_m"]) - max(a, q["start_m"]) > 0.1
        ]
        hit.update(hits)
        if not hits:
            why = blind.get(d["side_id"], "the base and latest runs segmented it differently")
            out.append(
                f"reported {d['department_id']} {d['kind']} on side {d['side_id']} {d['start_m']:.2f}-"
                f"{d['end_m']:.2f} m, no such change: {why}"
            )
    for i, q in enumerate(true_deps):
        if i in hit:
            continue
        run_sides = [sid for sid, (f, _a, _b) in placed.items() if f["id"] == q["side_id"]]
        why = "; ".join(blind[sid] for sid in run_sides if sid in blind) or "missed by the department rules"
        out.append(
            f"missed {q['department_id']} {q['kind']} (truth side {q['side_id']} {q['start_m']:.2f}-"
            f"{q['end_m']:.2f} m, run side {', '.join(map(str, run_sides)) or '?'}): {why}"
        )
    return out


def unchanged_items(changes: Path, base_run: Path) -> list[str]:
    """Each item reported on an unchanged store, with what the base run left unconfirmed there (if anything)."""
    doc = json.loads((changes / "changes.json").read_text())
    blind = _base_gaps(base_run)
    base_labels = {o["label"] for o in json.loads((base_run / "virtual_map.json").read_text())["objects"]}
    out = []
    for d in doc["departments"]:
        why = blind.get(d["side_id"], "the base and latest runs segmented it differently")
        out.append(
            f"{d['department_id']} {d['kind']} on side {d['side_id']} {d['start_m']:.2f}-{d['end_m']:.2f} m: {why}"
        )
    for key in ("gaps", "products_moved", "new_products"):
        for x in doc[key]:
            what = x.get("product_id") or x.get("expected_product_id")
            why = _blind_at(base_run, x["position"], x["side_id"])
            if why is None and key == "new_products" and what not in base_labels:
                why = f"the base run recognized no {what} anywhere, so the store never held it"
            out.append(
                f"{key[:-1].replace('_', ' ')} {what} on side {x['side_id']} level {x['level']} {x['start_m']:.2f} m"
                + (f" ({x['reason']})" if "reason" in x else "")
                + (f": {why}" if why else "")
            )
    return out
