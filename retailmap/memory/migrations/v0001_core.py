"""Schema 1: stores, their map and shelf layer, runs with objects and department spans, confirmed state, history.

Units: metres in the map frame; ``*_m`` along a shelf side from its ``face_start``; times are ISO 8601 UTC text.
"""

VERSION = 1

STATEMENTS = (
    """CREATE TABLE stores (
        id INTEGER PRIMARY KEY,
        name TEXT NOT NULL UNIQUE,
        map_hash TEXT NOT NULL,
        shelf_hash TEXT NOT NULL,
        map_yaml TEXT NOT NULL,
        map_image BLOB NOT NULL,
        map_image_name TEXT NOT NULL,
        created_at TEXT NOT NULL
    )""",
    """CREATE TABLE shelf_sides (
        store_id INTEGER NOT NULL REFERENCES stores (id),
        side_id INTEGER NOT NULL,
        shelf_id INTEGER NOT NULL,
        start_x REAL NOT NULL,
        start_y REAL NOT NULL,
        end_x REAL NOT NULL,
        end_y REAL NOT NULL,
        length_m REAL NOT NULL,
        PRIMARY KEY (store_id, side_id)
    )""",
    """CREATE TABLE departments (
        store_id INTEGER NOT NULL REFERENCES stores (id),
        department_id TEXT NOT NULL,
        name TEXT NOT NULL,
        colour TEXT NOT NULL,
        PRIMARY KEY (store_id, department_id)
    )""",
    """CREATE TABLE products (
        store_id INTEGER NOT NULL REFERENCES stores (id),
        product_id TEXT NOT NULL,
        name TEXT NOT NULL,
        brand TEXT NOT NULL,
        width_m REAL NOT NULL,
        departments TEXT NOT NULL,
        PRIMARY KEY (store_id, product_id)
    )""",
    """CREATE TABLE runs (
        id INTEGER PRIMARY KEY,
        store_id INTEGER NOT NULL REFERENCES stores (id),
        seq INTEGER NOT NULL,
        content_hash TEXT NOT NULL,
        run_dir TEXT NOT NULL,
        added_at TEXT NOT NULL,
        frames_used INTEGER,
        objects INTEGER NOT NULL,
        UNIQUE (store_id, content_hash),
        UNIQUE (store_id, seq)
    )""",
    """CREATE TABLE run_objects (
        run_id INTEGER NOT NULL REFERENCES runs (id),
        object_id INTEGER NOT NULL,
        side_id INTEGER NOT NULL,
        level INTEGER NOT NULL,
        start_m REAL NOT NULL,
        end_m REAL NOT NULL,
        x REAL NOT NULL,
        y REAL NOT NULL,
        product_id TEXT NOT NULL,
        probability REAL NOT NULL,
        observations INTEGER NOT NULL,
        PRIMARY KEY (run_id, object_id)
    )""",
    """CREATE TABLE run_object_probs (
        run_id INTEGER NOT NULL,
        object_id INTEGER NOT NULL,
        product_id TEXT NOT NULL,
        probability REAL NOT NULL,
        PRIMARY KEY (run_id, object_id, product_id),
        FOREIGN KEY (run_id, object_id) REFERENCES run_objects (run_id, object_id)
    )""",
    """CREATE TABLE run_departments (
        run_id INTEGER NOT NULL REFERENCES runs (id),
        side_id INTEGER NOT NULL,
        start_m REAL NOT NULL,
        end_m REAL NOT NULL,
        department_id TEXT NOT NULL,
        PRIMARY KEY (run_id, side_id, start_m)
    )""",
    """CREATE TABLE confirmed_stretches (
        store_id INTEGER NOT NULL REFERENCES stores (id),
        side_id INTEGER NOT NULL,
        cell INTEGER NOT NULL,
        start_m REAL NOT NULL,
        end_m REAL NOT NULL,
        department_id TEXT NOT NULL,
        confidence INTEGER NOT NULL,
        last_run_id INTEGER NOT NULL REFERENCES runs (id),
        PRIMARY KEY (store_id, side_id, cell)
    )""",
    """CREATE TABLE confirmed_products (
        store_id INTEGER NOT NULL REFERENCES stores (id),
        slot INTEGER NOT NULL,
        side_id INTEGER NOT NULL,
        level INTEGER NOT NULL,
        start_m REAL NOT NULL,
        end_m REAL NOT NULL,
        x REAL NOT NULL,
        y REAL NOT NULL,
        product_id TEXT NOT NULL,
        confidence INTEGER NOT NULL,
        probability REAL NOT NULL,
        last_seen_run_id INTEGER NOT NULL REFERENCES runs (id),
        PRIMARY KEY (store_id, slot)
    )""",
    """CREATE TABLE history (
        id INTEGER PRIMARY KEY,
        store_id INTEGER NOT NULL REFERENCES stores (id),
        run_id INTEGER NOT NULL REFERENCES runs (id),
        kind TEXT NOT NULL,
        side_id INTEGER NOT NULL,
        level INTEGER,
        start_m REAL NOT NULL,
        end_m REAL NOT NULL,
        old_value TEXT,
        new_value TEXT,
        confidence INTEGER NOT NULL
    )""",
    "CREATE INDEX runs_by_store ON runs (store_id, seq)",
    "CREATE INDEX history_by_run ON history (store_id, run_id)",
    "CREATE INDEX objects_by_product ON run_objects (product_id)",
)
