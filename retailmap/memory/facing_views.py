"""Gap verdicts kept with the run: what its frames showed of each facing a change report looked at.

Judging a gap candidate means decoding the run's video and looking at the facing in every frame that shows
it (:func:`retailmap.memory.shelf_view.look_at_facings`: tens of seconds per run). The verdict depends only on
the run (its frames and processed poses), the facing's rectangle (side, interval, height range) and the view
parameters, so it is computed once and kept in the store database (table ``run_facing_views``, schema 3):
``history add`` makes the new run's change report right away, which looks at its candidates and stores what it
saw; a later ``changes`` (or the upload service) finds every verdict there and opens no video.

:class:`StoredViews` is that cache for one run: :meth:`StoredViews.views` returns the stored view of every
facing it has and looks at the others in the frames (opened only then), storing what it saw. A facing is
found again by its rectangle in whole micrometres and the canonical text of the :class:`ViewParams` (``verify``
left out): other parameters, a changed tolerance or a changed prior state give other rectangles, which are
simply looked at. Looking at a facing does not depend on the other facings looked at with it, so a report
made from stored verdicts is the report made from the frames.

Notes
-----
Storing is best effort: a database that cannot be written (read-only file, locked past the busy timeout)
only costs the next report the decoding again, logged as a warning.
"""

from __future__ import annotations

import json
import logging
import sqlite3
from collections.abc import Callable, Sequence
from dataclasses import asdict
from typing import Protocol

from ..upload.records import PoseTrack, Upload
from .db import write_transaction
from .shelf_view import Facing, FacingView, ViewParams, look_at_facings

log = logging.getLogger(__name__)

#: A facing's key in ``run_facing_views``: side, start, end, z_min, z_max (the last four in micrometres).
FacingKey = tuple[int, int, int, int, int]

#: Opens the run's frames once: ``(upload, poses)``, or None when they cannot be looked at.
FrameOpener = Callable[[], tuple[Upload, PoseTrack] | None]


class ViewSource(Protocol):
    """Where a run's facing views come from (:class:`StoredViews`, :class:`FreshViews`)."""

    def views(self, facings: Sequence[Facing], frames: FrameOpener) -> tuple[dict[int, FacingView], bool]:
        """The view of every facing (by ``Facing.key``) and whether every facing has one."""
        ...


class FreshViews:
    """Views looked at in the frames every time (the :class:`StoredViews` interface, nothing kept)."""

    def __init__(self, params: ViewParams) -> None:
        self.params = params

    def views(self, facings: Sequence[Facing], frames: FrameOpener) -> tuple[dict[int, FacingView], bool]:
        """The facings looked at in ``frames()`` (opened only when there are facings)."""
        opened = frames() if facings else None
        if opened is None:
            return {}, not facings
        return look_at_facings(opened[0], opened[1], facings, self.params), True


def _um(v: float) -> int:
    return round(v * 1e6)


def facing_key(f: Facing) -> FacingKey:
    """The facing's rectangle as ``run_facing_views`` keys it (whole micrometres)."""
    return (f.side.side_id, _um(f.start_m), _um(f.end_m), _um(f.z_min_m), _um(f.z_max_m))


def params_key(params: ViewParams) -> str:
    """The view parameters a verdict depends on, as canonical text (``verify`` is not one of them)."""
    doc = asdict(params)
    doc.pop("verify")
    return json.dumps(doc, sort_keys=True, separators=(",", ":"))


class StoredViews:
    """The stored facing views of one run (module notes), read once when made.

    Parameters
    ----------
    conn
        The store database.
    run_id
        The run (``runs.id``).
    params
        The view parameters the run's facings are looked at with.
    """

    def __init__(self, conn: sqlite3.Connection, run_id: int, params: ViewParams) -> None:
        self.conn, self.run_id, self.params = conn, run_id, params
        self.params_text = params_key(params)
        self.known: dict[FacingKey, FacingView] = {}
        rows = conn.execute(
            "SELECT side_id, start_um, end_um, z_min_um, z_max_um, in_view, clear_views, edge_fraction, verdict "
            "FROM run_facing_views WHERE run_id = ? AND params = ?",
            (run_id, self.params_text),
        )
        for r in rows:
            key = (int(r[0]), int(r[1]), int(r[2]), int(r[3]), int(r[4]))
            frac = None if r[7] is None else float(r[7])
            self.known[key] = FacingView(int(r[5]), int(r[6]), frac, str(r[8]))
        self.looked_at = 0  # facings this object looked at in the frames (not found stored)

    def views(self, facings: Sequence[Facing], frames: FrameOpener) -> tuple[dict[int, FacingView], bool]:
        """The view of every facing (by ``Facing.key``): stored, or looked at in the frames and stored.

        Returns
        -------
        tuple
            The views and whether every facing has one (False: some needed the frames and ``frames()`` gave
            None; those have no view).
        """
        out: dict[int, FacingView] = {}
        todo: list[Facing] = []
        for f in facings:
            got = self.known.get(facing_key(f))
            if got is None:
                todo.append(f)
            else:
                out[f.key] = got
        if not todo:
            return out, True
        opened = frames()
        if opened is None:
            return out, False
        upload, poses = opened
        seen = look_at_facings(upload, poses, todo, self.params)
        self.looked_at += len(todo)
        out.update(seen)
        self._store({facing_key(f): seen[f.key] for f in todo if f.key in seen})
        return out, True

    def _store(self, views: dict[FacingKey, FacingView]) -> None:
        rows = [
            (self.run_id, self.params_text, *key, v.in_view, v.clear, v.edge_fraction, v.verdict)
            for key, v in views.items()
            if key not in self.known
        ]
        if not rows:
            return
        try:
            with write_transaction(self.conn):
                self.conn.executemany(
                    "INSERT INTO run_facing_views (run_id, params, side_id, start_um, end_um, z_min_um, z_max_um, "
                    "in_view, clear_views, edge_fraction, verdict) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) "
                    "ON CONFLICT DO NOTHING",
                    rows,
                )
        except sqlite3.Error as exc:
            log.warning("run %d: facing views not stored (%s); the next report looks at them again", self.run_id, exc)
            return
        self.known.update(views)
        log.info("run %d: %d facing view(s) stored", self.run_id, len(rows))
