"""``retailmap history add RUN_DIR --db DB --store NAME`` and ``retailmap history list --db DB``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..catalog import load_catalog
from ..config import params_from_config
from ..errors import InputError, RetailmapError
from ..maps import load_map
from ..memory.change_report import judge_new_run
from ..memory.changes import ChangeParams
from ..memory.confidence import ConfidenceParams
from ..memory.db import connect
from ..memory.history import add_run, list_runs
from ..memory.run_docs import read_run


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``history`` subcommand with ``add`` and ``list``."""
    p = sub.add_parser(
        "history",
        help="record processed runs in a store database; list them",
        description="The store database (one SQLite file) keeps every run of a store and its confirmed state.",
    )
    hs = p.add_subparsers(dest="history_command", metavar="ACTION", required=True)
    a = hs.add_parser(
        "add",
        help="record a processed run (adding the same run twice changes nothing)",
        description=(
            "Record RUN_DIR (written by `retailmap process`) as the latest run of store NAME and fold it into "
            "the store's confirmed state (labels kept with confidence counters across runs). The first run "
            "registers the store with its map, shelf layer and catalog; a run of another map or shelf layer is "
            "refused. The same run (same documents) added again changes nothing. From the second run on, the "
            "run's gap candidates are looked at in its frames once and the verdicts kept in DB, so `changes` "
            "does not decode the video again."
        ),
    )
    a.add_argument("run_dir", type=Path, help="a processed run folder")
    a.add_argument("--db", required=True, type=Path, help="store database file (created if missing)")
    a.add_argument("--store", required=True, help="store name")
    a.add_argument("--map", type=Path, help="map YAML (default: the one named in RUN_DIR/report.json)")
    a.add_argument("--catalog", type=Path, help="catalog folder (default: the one named in RUN_DIR/report.json)")
    a.add_argument(
        "--config", type=Path, help="TOML file: [confidence] sets the counters, [changes] how gaps are judged"
    )
    a.set_defaults(func=run_add)
    ls = hs.add_parser("list", help="list recorded runs", description="List the runs recorded in DB.")
    ls.add_argument("--db", required=True, type=Path, help="store database file")
    ls.add_argument("--store", help="only this store")
    ls.set_defaults(func=run_list)


def run_add(args: argparse.Namespace) -> int:
    """Add one run."""
    params = params_from_config(ConfidenceParams, args.config, "confidence")
    change_params = params_from_config(ChangeParams, args.config, "changes")
    docs = read_run(args.run_dir)
    map_path = args.map or docs.map_path
    catalog_path = args.catalog or docs.catalog_path
    if map_path is None or catalog_path is None:
        raise InputError(f"{args.run_dir}: report.json names no map or catalog; give --map and --catalog")
    grid = load_map(map_path)
    catalog = load_catalog(catalog_path, verify_images=False)
    with connect(args.db) as conn:
        res = add_run(conn, docs, args.store, grid, catalog, params)
        if res.added:
            print(f"store {res.store}: run {res.seq} added ({len(docs.objects)} objects, {res.events} state changes)")
        else:
            print(f"store {res.store}: run already recorded as run {res.seq}; nothing changed")
            return 0
        try:
            report = judge_new_run(conn, args.store, change_params, params)
        except RetailmapError as exc:  # the run is recorded; only the stored verdicts are missing
            print(f"retailmap history: warning: gap verdicts not stored ({exc}); `changes` will look at the frames",
                  file=sys.stderr)  # fmt: skip
            return 0
    if report is not None:
        print(f"store {res.store}: run {res.seq}'s gap candidates judged, {report.facings_looked_at} facing(s) "
              "looked at in its frames (kept for `changes`)")  # fmt: skip
    return 0


def run_list(args: argparse.Namespace) -> int:
    """Print the recorded runs as a table."""
    if not args.db.exists():
        raise InputError(f"{args.db}: database not found")
    with connect(args.db) as conn:
        rows = list_runs(conn, args.store)
    print("| store | run | added (UTC) | objects | frames | state changes | hash | run dir |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        frames = "-" if r.frames_used is None else r.frames_used
        print(
            f"| {r.store} | {r.seq} | {r.added_at} | {r.objects} | {frames} | {r.changes} | {r.content_hash[:12]} "
            f"| {r.run_dir} |"
        )
    if not rows:
        print("(no runs)" if args.store is None else f"(no runs of store {args.store})")
    return 0
