"""``retailmap serve``, ``retailmap token create | list | revoke`` and ``retailmap store add``: the upload service."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from ..config import params_from_config


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``serve``, ``token`` and ``store`` subcommands."""
    p = sub.add_parser(
        "serve",
        help="run the upload service: robots upload runs, jobs process them, a web app shows each store",
        description="Serve the JSON API (/docs for its OpenAPI page) and the web pages. Binds loopback unless "
        "--allow-remote is given. Jobs run in a local process pool, or on a Dask cluster with --dask-scheduler.",
    )
    p.add_argument("--db", required=True, type=Path, help="the store database (SQLite file; created if missing)")
    p.add_argument("--data", required=True, type=Path, help="data folder for uploads and RUN_DIRs")
    p.add_argument("--host", help="address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=int, help="port (default 8000)")
    p.add_argument("--workers", type=int, help="jobs processed at once (default 1)")
    p.add_argument("--max-upload-mb", type=float, help="largest upload accepted (default 2048)")
    p.add_argument("--allow-remote", action="store_true", default=None, help="allow a non-loopback --host")
    p.add_argument("--dask-scheduler", metavar="ADDR", help="run jobs on this Dask scheduler (tcp://host:port)")
    p.add_argument("--config", type=Path, help="TOML with a [service] table")
    p.set_defaults(func=run_serve)

    t = sub.add_parser("token", help="create, list and revoke access tokens of the upload service")
    tsub = t.add_subparsers(dest="token_command", metavar="ACTION", required=True)
    c = tsub.add_parser("create", help="print a new token (stored hashed; shown only now)")
    c.add_argument("--db", required=True, type=Path, help="the store database")
    c.add_argument("--store", help="the store the token is for (not needed for --role admin)")
    c.add_argument("--role", required=True, choices=("robot", "viewer", "admin"))
    c.add_argument("--label", help="a note on who holds it")
    c.set_defaults(func=run_token_create)
    ls = tsub.add_parser("list", help="list the tokens (id, store, role, label, created, revoked; never the token)")
    ls.add_argument("--db", required=True, type=Path, help="the store database")
    ls.set_defaults(func=run_token_list)
    r = tsub.add_parser("revoke", help="revoke a token: every request with it is refused from then on")
    r.add_argument("--db", required=True, type=Path, help="the store database")
    which = r.add_mutually_exclusive_group(required=True)
    which.add_argument("--id", type=int, help="the token's id (see `retailmap token list`)")
    which.add_argument("--token", help="the token itself")
    r.set_defaults(func=run_token_revoke)

    s = sub.add_parser("store", help="register the stores the upload service processes runs for")
    ssub = s.add_subparsers(dest="store_command", metavar="ACTION", required=True)
    a = ssub.add_parser("add", help="register a store (or change its map / catalog)")
    a.add_argument("--db", required=True, type=Path, help="the store database")
    a.add_argument("--store", required=True, help="store name (letters, digits, _ and -)")
    a.add_argument("--map", required=True, type=Path, help="the store's map_server YAML")
    a.add_argument("--catalog", required=True, type=Path, help="the store's catalog folder")
    a.set_defaults(func=run_store_add)


def run_serve(args: argparse.Namespace) -> int:
    """Run the service until Ctrl-C."""
    from ..service.serve import serve
    from ..service.settings import ServiceParams

    params = params_from_config(
        ServiceParams,
        args.config,
        "service",
        {
            "host": args.host,
            "port": args.port,
            "workers": args.workers,
            "max_upload_mb": args.max_upload_mb,
            "allow_remote": args.allow_remote,
        },
    )

    def ready(url: str) -> None:
        print(f"retailmap serve: listening on {url} (API docs at {url}docs)", file=sys.stderr, flush=True)

    serve(args.db, args.data, params, args.dask_scheduler, on_ready=ready)
    return 0


def run_token_create(args: argparse.Namespace) -> int:
    """Create a token and print it once."""
    from ..errors import InputError
    from ..service import bridge, tokens
    from ..service.auth import Role
    from ..service.state import STORE_NAME

    role = Role(args.role)
    if role is not Role.ADMIN and not args.store:
        raise InputError(f"--store is required for a {role.value} token")
    if args.store and not STORE_NAME.match(args.store):
        raise InputError(f"store name {args.store!r}: use letters, digits, _ and - (at most 64)")
    bridge.prepare(args.db)
    conn = bridge.connect(args.db)
    try:
        token = tokens.create(conn, args.store, role, args.label)
    finally:
        conn.close()
    print(token)
    return 0


def _existing_db(db: Path) -> Any:
    """A connection to an existing database (listing or revoking must not create one)."""
    from ..errors import InputError
    from ..service import bridge

    if not db.is_file():
        raise InputError(f"{db}: no such database")
    bridge.prepare(db)
    return bridge.connect(db)


def run_token_list(args: argparse.Namespace) -> int:
    """Print one line per token: id, store, role, label, created, revoked."""
    from ..service import tokens

    conn = _existing_db(args.db)
    try:
        rows = tokens.list_tokens(conn)
    finally:
        conn.close()
    print("id\tstore\trole\tlabel\tcreated\trevoked")
    for t in rows:
        print(f"{t.id}\t{t.store or '*'}\t{t.role.value}\t{t.label or ''}\t{t.created_at}\t{t.revoked_at or ''}")
    return 0


def run_token_revoke(args: argparse.Namespace) -> int:
    """Revoke a token by id or by the token itself."""
    from ..errors import InputError
    from ..service import tokens

    conn = _existing_db(args.db)
    try:
        tid = args.id if args.token is None else tokens.token_id(conn, args.token)
        info = None if tid is None else tokens.revoke(conn, tid)
    finally:
        conn.close()
    if info is None:
        which = f"with id {args.id}" if args.token is None else "like the one given"
        raise InputError(f"{args.db}: no token {which}")
    print(f"token {info.id} ({info.role.value}, {info.store or 'every store'}) revoked at {info.revoked_at}")
    return 0


def run_store_add(args: argparse.Namespace) -> int:
    """Register a store."""
    from ..errors import InputError
    from ..service import bridge
    from ..service.state import STORE_NAME

    if not STORE_NAME.match(args.store):
        raise InputError(f"store name {args.store!r}: use letters, digits, _ and - (at most 64)")
    bridge.prepare(args.db)
    conn = bridge.connect(args.db)
    try:
        bridge.add_store(conn, args.store, args.map, args.catalog)
    finally:
        conn.close()
    print(f"store {args.store}: map {args.map}, catalog {args.catalog}")
    return 0
