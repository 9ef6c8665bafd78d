"""Schema 3: what a run's frames showed of the facings its change report looked at (gap verdicts).

One row per facing rectangle looked at in a run's frames (:mod:`retailmap.memory.facing_views`): its side,
its interval along the side and its height range in whole micrometres (the key: integers compare exactly in
every database), the view parameters it was looked at with (``params``, canonical text), and the verdict with
its evidence. ``history add`` fills it, so ``changes`` and the service do not decode the video again.
"""

VERSION = 3

STATEMENTS = (
    """CREATE TABLE run_facing_views (
        run_id INTEGER NOT NULL REFERENCES runs (id),
        params TEXT NOT NULL,
        side_id INTEGER NOT NULL,
        start_um INTEGER NOT NULL,
        end_um INTEGER NOT NULL,
        z_min_um INTEGER NOT NULL,
        z_max_um INTEGER NOT NULL,
        in_view INTEGER NOT NULL,
        clear_views INTEGER NOT NULL,
        edge_fraction REAL,
        verdict TEXT NOT NULL CHECK (verdict IN ('empty', 'stocked', 'not_seen')),
        PRIMARY KEY (run_id, params, side_id, start_um, end_um, z_min_um, z_max_um)
    )""",
)
