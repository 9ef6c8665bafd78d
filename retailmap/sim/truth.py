"""The simulator's side of the ground truth: a generated :class:`~retailmap.sim.records.Store` as a truth document.

The schema, its version and the reader / writer live in :mod:`retailmap.documents.truth` (a surveyed store
writes the same format); this module only builds the document from a simulated store.
"""

from __future__ import annotations

from ..documents.truth import VERSION, TruthDocument
from .records import Store


def truth_document(store: Store, map_name: str = "map.yaml", catalog_name: str = "planogram_db") -> TruthDocument:
    """Return the truth of ``store`` as a JSON-ready dict (schema in :mod:`retailmap.documents.truth`)."""
    p = store.params
    ob = store.obstacle
    return {
        "version": VERSION,
        "preset": p.preset,
        "seed": store.seed,
        "map": map_name,
        "catalog": catalog_name,
        "section_width_m": p.section_width_m,
        "shelf_levels": [list(lv) for lv in p.shelf_levels],
        "shelf_edge_m": p.shelf_edge_m,
        "shelves": [
            {"id": u.id, "polygon": u.polygon.tolist(), "against_wall": u.against_wall, "wall_edge": u.wall_edge}
            for u in store.units
        ],
        "sides": [
            {
                "id": f.id,
                "shelf_id": f.unit_id,
                "edge": f.edge,
                "face_start": f.face_start.tolist(),
                "face_end": f.face_end.tolist(),
                "length_m": f.length_m,
                "departments": [
                    {"department_id": d.department_id, "start_m": d.start_m, "end_m": d.end_m} for d in f.departments
                ],
            }
            for f in store.faces
        ],
        "products": [
            {
                "product_id": q.product_id,
                "side_id": q.side_id,
                "start_m": q.start_m,
                "end_m": q.end_m,
                "level": q.level,
                "z_min_m": q.z_min_m,
                "z_max_m": q.z_max_m,
                "position": list(q.position),
            }
            for q in sorted(store.placements, key=lambda q: (q.side_id, q.level, q.start_m))
        ],
        "gaps": [
            {"side_id": g.side_id, "level": g.level, "start_m": g.start_m, "end_m": g.end_m}
            for g in sorted(store.gaps, key=lambda g: (g.side_id, g.level, g.start_m))
        ],
        "glass": [
            {"side_id": g.side_id, "start_m": g.start_m, "end_m": g.end_m, "z_min_m": g.z_min_m, "z_max_m": g.z_max_m}
            for g in store.glass
        ],
        "obstacle": None
        if ob is None
        else {"center": list(ob.center), "size_m": ob.size_m, "height_m": ob.height_m, "yaw": ob.yaw},
        "run": None,
    }
