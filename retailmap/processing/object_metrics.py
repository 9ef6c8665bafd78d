"""Object metrics of a run against the truth: classification accuracy, object precision and recall.

Split from :mod:`.evaluate` (which scores departments and lengths per side); both read the same truth file.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..documents.truth import TruthDocument
from ..documents.virtual_map import VirtualObjectDoc


def object_metrics(
    objects: Sequence[VirtualObjectDoc], truth: TruthDocument, object_match_m: float = 0.10
) -> dict[str, Any]:
    """Classification accuracy over every reported object, object precision and recall, localization error.

    Parameters
    ----------
    objects
        The run's virtual objects: each ``{"label", "position": [x, y], "level"}``.
    truth
        The parsed truth file (its ``products``).
    object_match_m
        Largest distance (m) between an object and a true product's centre for them to match, added to the
        product's half width (``EvalParams.object_match_m``).

    Returns
    -------
    dict
        ``classification_accuracy_pct`` (objects matched to a true product *and* labelled with it, over all
        reported objects), ``object_precision_pct`` (objects matched to a product, over all objects),
        ``object_recall_pct`` (products with a matched object, over all products), ``recognized_objects_ratio``
        (products whose matched object carries their label, seed 002), ``localization_error_m`` (mean distance
        of matched objects to their product), and the counts ``objects_total``, ``objects_matched``,
        ``objects_unmatched`` (near no true product), ``objects_duplicate`` (a second object on a product
        already matched), ``products_total``.

    Notes
    -----
    An object matches the nearest true product on its level whose centre lies within the product's half
    width plus ``object_match_m``. Each product keeps only its nearest object; every other object on it is a
    duplicate. Unmatched and duplicate objects count as classification errors, so reporting more objects
    never raises the accuracy.
    """
    products = list(truth.get("products", []))
    n_obj = len(objects)
    empty = {
        "classification_accuracy_pct": None,
        "object_precision_pct": None,
        "object_recall_pct": None,
        "recognized_objects_ratio": None,
        "localization_error_m": None,
        "objects_total": n_obj,
        "objects_matched": 0,
        "objects_unmatched": n_obj,
        "objects_duplicate": 0,
        "products_total": len(products),
    }
    if not products:
        return empty
    centres = np.array([p["position"] for p in products], dtype=float)
    half = np.array([0.5 * (float(p["end_m"]) - float(p["start_m"])) for p in products])
    levels = np.array([int(p.get("level", -1)) for p in products])
    nearest: dict[int, tuple[int, float]] = {}  # product -> (object, distance) of its nearest object
    matched_any = 0
    for oi, o in enumerate(objects):
        pos = np.asarray(o["position"], dtype=float)
        d = np.hypot(*(centres - pos).T)
        lvl = int(o.get("level", -1))
        ok = d <= half + object_match_m
        if lvl >= 0:
            ok &= (levels == lvl) | (levels < 0)
        if not ok.any():
            continue
        matched_any += 1
        k = int(np.argmin(np.where(ok, d, np.inf)))
        if k not in nearest or d[k] < nearest[k][1]:
            nearest[k] = (oi, float(d[k]))
    correct = sum(str(objects[oi]["label"]) == str(products[k]["product_id"]) for k, (oi, _) in nearest.items())
    matched = len(nearest)
    return {
        "classification_accuracy_pct": round(100.0 * correct / n_obj, 3) if n_obj else None,
        "object_precision_pct": round(100.0 * matched / n_obj, 3) if n_obj else None,
        "object_recall_pct": round(100.0 * matched / len(products), 3),
        "recognized_objects_ratio": round(correct / len(products), 4),
        "localization_error_m": round(float(np.mean([d for _, d in nearest.values()])), 4) if nearest else None,
        "objects_total": n_obj,
        "objects_matched": matched,
        "objects_unmatched": n_obj - matched_any,
        "objects_duplicate": matched_any - matched,
        "products_total": len(products),
    }
