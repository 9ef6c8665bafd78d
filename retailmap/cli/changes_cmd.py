"""``retailmap changes --db DB --store NAME --out DIR [--truth truth.json]``: what changed since the last runs."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..config import params_from_config
from ..documents.truth import read_truth
from ..errors import InputError
from ..memory.change_files import changes_document, write_changes_csv, write_changes_json
from ..memory.change_map import render_change_map
from ..memory.change_metrics import change_metrics
from ..memory.change_report import store_changes
from ..memory.changes import ChangeParams
from ..memory.confidence import ConfidenceParams
from ..memory.db import connect
from ..memory.history import store_id, store_map
from ..out_paths import check_output_dir
from ..render import save_image


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``changes`` subcommand."""
    p = sub.add_parser(
        "changes",
        help="what changed in a store: its latest run against the confirmed state of the runs before",
        description=(
            "Compare store NAME's latest recorded run with the confirmed state of its earlier runs: department "
            "changes (moved, grown, shrunk, added, removed, with metres and where), products moved, gaps (empty "
            "facings: out of stock) and new or unknown products. Writes DIR/changes.json, DIR/changes.csv and "
            "DIR/change_map.png; with --truth (a revisit's truth.json) also DIR/metrics.json."
        ),
    )
    p.add_argument("--db", required=True, type=Path, help="store database file")
    p.add_argument("--store", required=True, help="store name")
    p.add_argument("--out", required=True, type=Path, help="output folder (created)")
    p.add_argument("--truth", type=Path, help="truth.json of the latest run (from `simulate --revisit`)")
    p.add_argument("--config", type=Path, help="TOML file with [changes] and [confidence] tables")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Build the report, write its files, print a summary."""
    params = params_from_config(ChangeParams, args.config, "changes")
    conf = params_from_config(ConfidenceParams, args.config, "confidence")
    check_output_dir(args.out, [args.db, args.truth])
    truth = read_truth(args.truth) if args.truth else None
    if not args.db.exists():
        raise InputError(f"{args.db}: database not found")
    with connect(args.db) as conn:
        report = store_changes(conn, args.store, params, conf)
        sid = store_id(conn, args.store)
        if sid is None:
            raise InputError(f"{args.db}: store {args.store!r} not found")
        grid = store_map(conn, sid)
        dnames = {
            r[0]: r[1] for r in conn.execute("SELECT department_id, name FROM departments WHERE store_id = ?", (sid,))
        }
        colours = {
            r[0]: (int(r[1][5:7], 16), int(r[1][3:5], 16), int(r[1][1:3], 16))
            for r in conn.execute("SELECT department_id, colour FROM departments WHERE store_id = ?", (sid,))
        }
        pnames = {r[0]: r[1] for r in conn.execute("SELECT product_id, name FROM products WHERE store_id = ?", (sid,))}
    doc = changes_document(report, dnames, pnames)
    args.out.mkdir(parents=True, exist_ok=True)
    write_changes_json(doc, args.out / "changes.json")
    write_changes_csv(doc, args.out / "changes.csv")
    save_image(render_change_map(grid, report.sides, doc, colours), args.out / "change_map.png")
    s = doc["summary"]
    print(
        f"store {args.store}: run {report.run_seq} vs runs {', '.join(map(str, report.base_seqs))}: "
        f"{s['department_changes']} department changes, {s['products_moved']} products moved, {s['gaps']} gaps, "
        f"{s['new_products']} new/unknown products"
        + (f" ({s['possible_moves']} possible moves, unconfirmed: check them)" if s["possible_moves"] else "")
        + (f"; {s['not_seen_facings']} facing(s) not seen clearly: check them" if s["not_seen_facings"] else "")
        + (f"; {s['first_seen']} first seen (no earlier run confirmed them: not changes)" if s["first_seen"] else "")
    )
    for d in doc["departments"]:
        print(f"  {d['department_name']} {d['kind']} on side {d['side_id']} {d['start_m']:.2f}-{d['end_m']:.2f} m "
              f"({d['change_m']:+.2f} m)")  # fmt: skip
    for w in doc["warnings"]:
        print(f"retailmap changes: warning: {w}", file=sys.stderr)
    print(f"wrote {args.out / 'changes.json'}, changes.csv, change_map.png")
    if truth is not None:
        m = change_metrics(doc, report.sides, truth)
        (args.out / "metrics.json").write_text(json.dumps(m, indent=1) + "\n", encoding="utf-8")
        print(
            f"department changes: precision {m['department_change_precision_pct']} %, recall "
            f"{m['department_change_recall_pct']} %; gaps: precision {m['gap_precision_pct']} %, recall "
            f"{m['gap_recall_pct']} %"
        )
    return 0
