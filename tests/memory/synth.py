"""Synthetic processed runs: RUN_DIR documents made from a store's truth (perfect or seeded-noisy perception)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np


def write_synthetic_run(
    truth: dict[str, Any],
    out: Path,
    *,
    map_path: Path,
    catalog_path: Path,
    seed: int = 0,
    drop: float = 0.0,
    jitter_m: float = 0.0,
    skip_sides: tuple[int, ...] = (),
    occlude: tuple[int, int, float, float] | None = None,
    edge_noise_m: float = 0.0,
) -> Path:
    """Write ``virtual_map.json``, ``departments.json`` and ``report.json`` as ``retailmap process`` would.

    Every true facing becomes an object (label = truth, probability 0.9) unless dropped with probability
    ``drop``; each side's objects are shifted alike by up to ``jitter_m`` (localization drift) plus 5 mm each;
    sides in ``skip_sides`` were not filmed (no objects, no spans);
    ``occlude = (side, level, a, b)`` hides the facings centred in ``[a, b]`` there (the box in front);
    ``edge_noise_m`` adds independent Gaussian noise of that standard deviation to every object's two ends.
    """
    rng = np.random.default_rng(seed)
    shift = {s["id"]: float(rng.uniform(-jitter_m, jitter_m)) for s in truth["sides"]}
    out.mkdir(parents=True, exist_ok=True)
    objects: list[dict[str, Any]] = []
    for q in truth["products"]:
        if q["side_id"] in skip_sides or rng.random() < drop:
            continue
        c = (q["start_m"] + q["end_m"]) / 2
        if occlude is not None and (q["side_id"], q["level"]) == occlude[:2] and occlude[2] <= c <= occlude[3]:
            continue
        d = shift[q["side_id"]] + (float(rng.uniform(-0.005, 0.005)) if jitter_m else 0.0)
        a, b = q["start_m"] + d, q["end_m"] + d
        if edge_noise_m:
            a, b = a + float(rng.normal(0, edge_noise_m)), b + float(rng.normal(0, edge_noise_m))
        objects.append(
            {
                "id": len(objects),
                "side_id": q["side_id"],
                "start_m": round(a, 4),
                "end_m": round(b, 4),
                "along_m": round((a + b) / 2, 4),
                "level": q["level"],
                "position": q["position"],
                "label": q["product_id"],
                "confidence": 0.9,
                "probs": {q["product_id"]: 0.9},
                "observations": 3,
            }
        )
    sides = [
        {
            "side_id": s["id"],
            "shelf_id": s["shelf_id"],
            "face_start": s["face_start"],
            "face_end": s["face_end"],
            "length_m": s["length_m"],
            "departments": []
            if s["id"] in skip_sides
            else [
                {
                    "department_id": d["department_id"],
                    "department_name": d["department_id"],
                    "start_m": d["start_m"],
                    "end_m": d["end_m"],
                    "length_m": round(d["end_m"] - d["start_m"], 4),
                }
                for d in s["departments"]
            ],
        }
        for s in truth["sides"]
    ]
    (out / "virtual_map.json").write_text(json.dumps({"products": [], "objects": objects}, indent=1))
    (out / "departments.json").write_text(json.dumps({"sides": sides, "totals": {}}, indent=1))
    report = {"inputs": {"map": str(map_path), "catalog": str(catalog_path)}, "frames": {"used": 100}}
    (out / "report.json").write_text(json.dumps(report, indent=1))
    return out


def detections_only(tmp: Path) -> Path:
    """A ``--config`` file for ``changes`` on synthetic runs (no upload to look at): gaps on detections alone."""
    cfg = tmp / "detections_only.toml"
    cfg.write_text("[changes.views]\nverify = false\n")
    return cfg
