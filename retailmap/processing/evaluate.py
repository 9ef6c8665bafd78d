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
from .object_metrics import object_metrics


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
    end_tolerance_m
        A run span may run this far beyond a truth face's end without the excess being charged as off-face
        (the run's faces come from the map, the truth's from the store's geometry).
    """

    side_match_m: float = 0.35
    sample_step_m: float = 0.01
    object_match_m: float = 0.10
    end_tolerance_m: float = 0.10

    def __post_init__(self) -> None:
        check(
            self.side_match_m > 0 and self.sample_step_m > 0 and self.object_match_m >= 0 and self.end_tolerance_m >= 0,
            "bad EvalParams",
        )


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
    """Compute the metrics of docs/design.md section 8, charging everything the run reports.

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
        ``department_length_error_pct`` (mean over departments, see Notes), ``department_length_error_cm``
        (mean of the same errors in cm), ``per_department`` (true, placed, misplaced, off-face and measured
        metres, errors), ``invented_departments`` (reported, not in the truth), ``misplaced_length_m`` and
        ``off_face_length_m`` (totals), ``shelf_labelling_error_pct`` (department id -> % of its true shelf
        length labelled otherwise), and the object metrics of :func:`~.object_metrics.object_metrics`.

    Notes
    -----
    A run span is mapped onto the truth face it lies on. Its length is *placed* where the truth has its
    department somewhere on that face, *misplaced* where the face has no such department, and *off-face* when
    the run side matches no truth face or the span runs beyond the face's ends by more than
    ``end_tolerance_m``. A department's length error is ``|placed - true| + misplaced + off_face``, so
    length reported in the wrong place never makes up for length missing in the right one; its percentage is
    of the true length, and a department the truth does not have at all counts as 100 %.

    Labelling error samples each true face every ``sample_step_m``; a sample counts as right when the run's
    department at the same map point (via the matched run side) equals the true one. Unfilmed or unmatched
    stretches count as wrong, so skipping shelves is never rewarded.
    """
    params = params or EvalParams()
    truth_faces = [_face(s) for s in truth["sides"]]
    by_id = {f.id: f for f in truth_faces}
    # run spans re-expressed in truth-side coordinates; what lies on no truth face is off-face
    mapped: dict[int, list[tuple[float, float, str]]] = {}
    off_face: dict[str, float] = {}
    for side in departments.get("sides", []):
        rf = _face(side)
        tf = _match_face(rf, truth_faces, params.side_match_m)
        for span in side.get("departments", []):
            dep = str(span["department_id"])
            length = abs(float(span["end_m"]) - float(span["start_m"]))
            if tf is None:
                off_face[dep] = off_face.get(dep, 0.0) + length
                continue
            p0 = rf.a + rf.unit * float(span["start_m"])
            p1 = rf.a + rf.unit * float(span["end_m"])
            s0, s1 = sorted((tf.along(p0), tf.along(p1)))
            c0, c1 = max(s0, 0.0), min(s1, tf.length)
            beyond = max(0.0, -s0 - params.end_tolerance_m) + max(0.0, s1 - tf.length - params.end_tolerance_m)
            if beyond > 0:
                off_face[dep] = off_face.get(dep, 0.0) + beyond
            if c1 > c0:
                mapped.setdefault(tf.id, []).append((c0, c1, dep))

    true_len: dict[str, float] = {}
    wrong_len: dict[str, float] = {}
    placed: dict[str, float] = {}
    misplaced: dict[str, float] = {}
    for tside in truth["sides"]:
        tf = by_id[int(tside["id"])]
        spans = mapped.get(tf.id, [])
        here = {str(d["department_id"]) for d in tside["departments"]}
        for s0, s1, dep in spans:
            bucket = placed if dep in here else misplaced
            bucket[dep] = bucket.get(dep, 0.0) + (s1 - s0)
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
    invented: list[str] = []
    for dep in sorted(set(true_len) | set(placed) | set(misplaced) | set(off_face)):
        t = true_len.get(dep, 0.0)
        ok, bad, off = placed.get(dep, 0.0), misplaced.get(dep, 0.0), off_face.get(dep, 0.0)
        err_m = abs(ok - t) + bad + off
        if t <= 0:
            invented.append(dep)
        per_dep[dep] = {
            "true_m": round(t, 4),
            "measured_m": round(ok + bad + off, 4),
            "placed_m": round(ok, 4),
            "misplaced_m": round(bad, 4),
            "off_face_m": round(off, 4),
            "length_error_pct": round(100.0 * err_m / t, 3) if t > 0 else 100.0,
            "length_error_cm": round(100.0 * err_m, 2),
            "labelling_error_pct": round(100.0 * wrong_len[dep] / t, 3) if t > 0 else None,
        }
    errs = [v["length_error_pct"] for v in per_dep.values()]
    cms = [v["length_error_cm"] for v in per_dep.values()]
    result: dict[str, Any] = {
        "department_length_error_pct": round(float(np.mean(errs)), 3) if errs else None,
        "department_length_error_cm": round(float(np.mean(cms)), 2) if cms else None,
        "shelf_labelling_error_pct": {k: v["labelling_error_pct"] for k, v in per_dep.items() if k in true_len},
        "invented_departments": invented,
        "misplaced_length_m": round(sum(misplaced.values()), 4),
        "off_face_length_m": round(sum(off_face.values()), 4),
        "per_department": per_dep,
    }
    result.update(object_metrics(objects, truth, params.object_match_m))
    return result
