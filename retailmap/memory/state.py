"""The confirmed state of a store in the database: load it, save it, rebuild it from the recorded runs."""

from __future__ import annotations

import sqlite3

from .confidence import ConfidenceParams, Slot, StoreState, Stretch, fold_run
from .run_docs import ObjectRecord, SideRecord, SpanRecord


def load_state(conn: sqlite3.Connection, store_id: int) -> StoreState:
    """The confirmed stretches and product slots of a store."""
    stretches = {
        (int(r[0]), int(r[1])): Stretch(int(r[0]), int(r[1]), r[2], r[3], r[4], int(r[5]), int(r[6]))
        for r in conn.execute(
            "SELECT side_id, cell, start_m, end_m, department_id, confidence, last_run_id "
            "FROM confirmed_stretches WHERE store_id = ?",
            (store_id,),
        )
    }
    slots = {
        int(r[0]): Slot(int(r[0]), int(r[1]), int(r[2]), r[3], r[4], (r[5], r[6]), r[7], int(r[8]), r[9], int(r[10]))
        for r in conn.execute(
            "SELECT slot, side_id, level, start_m, end_m, x, y, product_id, confidence, probability, "
            "last_seen_run_id FROM confirmed_products WHERE store_id = ?",
            (store_id,),
        )
    }
    return StoreState(stretches, slots)


def save_state(conn: sqlite3.Connection, store_id: int, state: StoreState) -> None:
    """Replace a store's confirmed state (call inside a write transaction)."""
    conn.execute("DELETE FROM confirmed_stretches WHERE store_id = ?", (store_id,))
    conn.execute("DELETE FROM confirmed_products WHERE store_id = ?", (store_id,))
    conn.executemany(
        "INSERT INTO confirmed_stretches (store_id, side_id, cell, start_m, end_m, department_id, confidence, "
        "last_run_id) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
        [
            (store_id, s.side_id, s.cell, s.start_m, s.end_m, s.department_id, s.confidence, s.last_run)
            for s in state.stretches.values()
        ],
    )
    conn.executemany(
        "INSERT INTO confirmed_products (store_id, slot, side_id, level, start_m, end_m, x, y, product_id, "
        "confidence, probability, last_seen_run_id) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        [
            (store_id, s.slot, s.side_id, s.level, s.start_m, s.end_m, *s.position, s.product_id, s.confidence,
             s.probability, s.last_seen_run)
            for s in state.slots.values()
        ],
    )  # fmt: skip


def store_sides(conn: sqlite3.Connection, store_id: int) -> tuple[SideRecord, ...]:
    """The shelf sides a store was registered with."""
    return tuple(
        SideRecord(int(r[0]), int(r[1]), (r[2], r[3]), (r[4], r[5]), r[6])
        for r in conn.execute(
            "SELECT side_id, shelf_id, start_x, start_y, end_x, end_y, length_m FROM shelf_sides "
            "WHERE store_id = ? ORDER BY side_id",
            (store_id,),
        )
    )


def run_records(conn: sqlite3.Connection, run_id: int) -> tuple[tuple[SpanRecord, ...], tuple[ObjectRecord, ...]]:
    """A recorded run's department spans and objects (top-1 label only)."""
    spans = tuple(
        SpanRecord(int(r[0]), r[1], r[2], r[3])
        for r in conn.execute(
            "SELECT side_id, start_m, end_m, department_id FROM run_departments WHERE run_id = ? "
            "ORDER BY side_id, start_m",
            (run_id,),
        )
    )
    objects = tuple(
        ObjectRecord(int(r[0]), int(r[1]), int(r[2]), r[3], r[4], (r[5], r[6]), r[7], r[8], int(r[9]))
        for r in conn.execute(
            "SELECT object_id, side_id, level, start_m, end_m, x, y, product_id, probability, observations "
            "FROM run_objects WHERE run_id = ? ORDER BY object_id",
            (run_id,),
        )
    )
    return spans, objects


def run_ids(conn: sqlite3.Connection, store_id: int) -> list[int]:
    """A store's run ids in the order they were added."""
    return [int(r[0]) for r in conn.execute("SELECT id FROM runs WHERE store_id = ? ORDER BY seq", (store_id,))]


def replay_state(
    conn: sqlite3.Connection, store_id: int, runs: list[int], params: ConfidenceParams | None = None
) -> StoreState:
    """The confirmed state after folding ``runs`` (ids, in order) from scratch."""
    sides = store_sides(conn, store_id)
    state = StoreState()
    for rid in runs:
        spans, objects = run_records(conn, rid)
        state, _ = fold_run(state, rid, sides, spans, objects, params)
    return state
