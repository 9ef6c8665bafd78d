"""Metrics of a processed run against a ground-truth file (docs/design.md section 8; paper Tables II, III).

The truth file is a ``truth.json`` (schema in :mod:`retailmap.documents.truth`), as the simulator writes it; a
surveyed store can write the same ``sides`` / ``products`` lists. Sides of the run and of the truth are matched
by geometry (a run's side is the truth side whose face line it lies on), so the run may have extracted its
shelves itself.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config import check
from ..documents.departments import DepartmentsDocument
from ..documents.truth import TruthDocument
from ..documents.virtual_map import VirtualObjectDoc
from ..geometry import FloatArray


@dataclass(frozen=True, slots=True)
class EvalParams:
    """Tolerances of the evaluation.

    Attributes
    ----------
    side_match_m
        Largest distance between a run side's face and a truth face for them to be the same face.
    sample_step_m
        Spacing of the samples along each true face when measuring labelling error.
    object_match_m
        Largest distance between a virtual object and a true product's centre for them to be matched, added to
        the product's half width.
    """

    side_match_m: float = 0.35
    sample_step_m: float = 0.01
    object_match_m: float = 0.10

    def __post_init__(self) -> None:
        check(self.side_match_m > 0 and self.sample_step_m > 0 and self.object_match_m >= 0, "bad EvalParams")


@dataclass(frozen=True, slots=True)
class _Face:
    id: int
    a: FloatArray
    b: FloatArray

    @property
    def length(self) -> float:
        return float(np.hypot(*(self.b - self.a)))

    @property
    def unit(self) -> FloatArray:
        return (self.b - self.a) / max(self.length, 1e-12)

    def along(self, p: FloatArray) -> float:
        return float((p - self.a) @ self.unit)

    def offset(self, p: FloatArray) -> float:
        d = p - self.a
        return abs(float(d[0] * self.unit[1] - d[1] * self.unit[0]))


def _face(d: Mapping[str, Any]) -> _Face:
    return _Face(
        int(d["id"] if "id" in d else d["side_id"]),
        np.asarray(d["face_start"], float),
        np.asarray(d["face_end"], float),
    )


def _match_face(run: _Face, truth: Sequence[_Face], tol: float) -> _Face | None:
    mid = 0.5 * (run.a + run.b)
    best, best_d = None, math.inf
    for t in truth:
        if float(run.unit @ t.unit) < math.cos(math.radians(20)):
            continue
        s = t.along(mid)
        if not (-tol <= s <= t.length + tol):
            continue
        d = t.offset(mid)
        if d < tol and d < best_d:
            best, best_d = t, d
    return best


def evaluate_run(
    departments: DepartmentsDocument,
    objects: Sequence[VirtualObjectDoc],
    truth: TruthDocument,
    params: EvalParams | None = None,
) -> dict[str, Any]:
    """Compute the metrics of docs/design.md section 8.

    Parameters
    ----------
    departments
        The run's ``departments.json`` (:mod:`retailmap.documents.departments`).
    objects
        The run's virtual objects (``virtual_map.json`` ``objects``, :mod:`retailmap.documents.virtual_map`).
    truth
        The truth document (:func:`~retailmap.documents.truth.read_truth`).
    params
        Tolerances.

    Returns
    -------
    dict
        ``department_length_error_pct`` (mean over departments of ``|measured - true| / true``),
        ``department_length_error_cm`` (mean absolute difference), ``per_department`` (true and measured metres,
        errors), ``shelf_labelling_error_pct`` (department id -> % of its true shelf length labelled otherwise),
        ``classification_accuracy_pct``, ``recognized_objects_ratio``, ``localization_error_m``.

    Notes
    -----
    Labelling error samples each true face every ``sample_step_m``; a sample counts as right when the run's
    department at the same map point (via the matched run side) equals the true one. Unfilmed or unmatched
    stretches count as wrong, so skipping shelves is never rewarded.
    """
    params = params or EvalParams()
    truth_faces = [_face(s) for s in truth["sides"]]
    by_id = {f.id: f for f in truth_faces}
    # run spans re-expressed in truth-side coordinates
    mapped: dict[int, list[tuple[float, float, str]]] = {}
    for side in departments.get("sides", []):
        rf = _face(side)
        tf = _match_face(rf, truth_faces, params.side_match_m)
        if tf is None:
            continue
        for span in side.get("departments", []):
            p0 = rf.a + rf.unit * float(span["start_m"])
            p1 = rf.a + rf.unit * float(span["end_m"])
            s0, s1 = sorted((tf.along(p0), tf.along(p1)))
            s0, s1 = max(s0, 0.0), min(s1, tf.length)
            if s1 > s0:
                mapped.setdefault(tf.id, []).append((s0, s1, str(span["department_id"])))

    true_len: dict[str, float] = {}
    wrong_len: dict[str, float] = {}
    measured: dict[str, float] = {}
    for tside in truth["sides"]:
        tf = by_id[int(tside["id"])]
        spans = mapped.get(tf.id, [])
        for s0, s1, dep in spans:
            measured[dep] = measured.get(dep, 0.0) + (s1 - s0)
        n = max(1, math.ceil(tf.length / params.sample_step_m))
        s = (np.arange(n) + 0.5) * (tf.length / n)
        pred = np.full(n, "", dtype=object)
        for s0, s1, dep in spans:
            pred[(s >= s0) & (s < s1)] = dep
        for d in tside["departments"]:
            m = (s >= float(d["start_m"])) & (s < float(d["end_m"]))
            dep = str(d["department_id"])
            true_len[dep] = true_len.get(dep, 0.0) + float(d["end_m"]) - float(d["start_m"])
            wrong_len[dep] = wrong_len.get(dep, 0.0) + float((pred[m] != dep).sum()) * (tf.length / n)

    per_dep: dict[str, dict[str, Any]] = {}
    for dep in sorted(true_len):
        t, got = true_len[dep], measured.get(dep, 0.0)
        per_dep[dep] = {
            "true_m": round(t, 4),
            "measured_m": round(got, 4),
            "length_error_pct": round(100.0 * abs(got - t) / t, 3) if t > 0 else None,
            "length_error_cm": round(100.0 * abs(got - t), 2),
            "labelling_error_pct": round(100.0 * wrong_len[dep] / t, 3) if t > 0 else None,
        }
    errs = [v["length_error_pct"] for v in per_dep.values() if v["length_error_pct"] is not None]
    cms = [v["length_error_cm"] for v in per_dep.values()]
    result: dict[str, Any] = {
        "department_length_error_pct": round(float(np.mean(errs)), 3) if errs else None,
        "department_length_error_cm": round(float(np.mean(cms)), 2) if cms else None,
        "shelf_labelling_error_pct": {k: v["labelling_error_pct"] for k, v in per_dep.items()},
        "per_department": per_dep,
    }
    result.update(_object_metrics(objects, truth, params))
    return result


def _object_metrics(objects: Sequence[VirtualObjectDoc], truth: TruthDocument, params: EvalParams) -> dict[str, Any]:
    """Classification accuracy, recognized-objects ratio (seed 002) and localization error of the objects."""
    products = truth["products"]
    if not products:
        return {"classification_accuracy_pct": None, "recognized_objects_ratio": None, "localization_error_m": None}
    centres = np.array([p["position"] for p in products], dtype=float)
    half = np.array([0.5 * (float(p["end_m"]) - float(p["start_m"])) for p in products])
    levels = np.array([int(p.get("level", -1)) for p in products])
    correct = matched = 0
    errors: list[float] = []
    recognized = np.zeros(len(products), dtype=bool)
    for o in objects:
        pos = np.asarray(o["position"], dtype=float)
        d = np.hypot(*(centres - pos).T)
        lvl = int(o.get("level", -1))
        ok = d <= half + params.object_match_m
        if lvl >= 0:
            ok &= (levels == lvl) | (levels < 0)
        if not ok.any():
            continue
        k = int(np.argmin(np.where(ok, d, np.inf)))
        matched += 1
        errors.append(float(d[k]))
        if str(o["label"]) == str(products[k]["product_id"]):
            correct += 1
            recognized[k] = True
    return {
        "classification_accuracy_pct": round(100.0 * correct / matched, 3) if matched else None,
        "recognized_objects_ratio": round(float(recognized.mean()), 4),
        "localization_error_m": round(float(np.mean(errors)), 4) if errors else None,
        "objects_matched": matched,
        "objects_total": len(objects),
        "products_total": len(products),
    }
