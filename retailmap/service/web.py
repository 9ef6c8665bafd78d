"""The web pages: log in with a token, the stores, a store (department map, metres, changes, finder), a run.

Server-rendered with Jinja2 (templates in ``templates/``, autoescaped) and a little plain JavaScript in
``static/app.js`` for hover, click, the finder and live progress; no build step. The token from the login form is
kept in an HttpOnly, SameSite=Strict cookie, which also authorises the page's calls to the JSON API.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any
from urllib.parse import parse_qs

from fastapi import APIRouter, HTTPException, Request
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from fastapi.staticfiles import StaticFiles
from jinja2 import Environment, FileSystemLoader, select_autoescape

from ..catalog import load_catalog
from ..errors import RetailmapError
from . import bridge, jobs, tokens
from .api import COOKIE, MAP_SCALE, Conn, State, checked_store, job_document, principal_of, readable_job
from .auth import Principal
from .svg import department_map_svg

_HERE = Path(__file__).parent
_ENV = Environment(loader=FileSystemLoader(_HERE / "templates"), autoescape=select_autoescape(["html"]))

router = APIRouter()


def static_files() -> StaticFiles:
    """The page assets (CSS, JavaScript)."""
    return StaticFiles(directory=_HERE / "static")


def _page(name: str, status: int = 200, **context: Any) -> HTMLResponse:
    return HTMLResponse(_ENV.get_template(name).render(**context), status_code=status)


def _viewer(request: Request, conn: Any) -> Principal | None:
    try:
        return principal_of(request, conn)
    except HTTPException:
        return None


@router.get("/login", response_class=HTMLResponse, include_in_schema=False)
def login_form() -> HTMLResponse:
    """The token form."""
    return _page("login.html")


@router.post("/login", include_in_schema=False)
async def login(request: Request, conn: Conn) -> Response:
    """Check the token and keep it in a cookie."""
    body = (await request.body())[:4096].decode("utf-8", "replace")
    token = (parse_qs(body).get("token") or [""])[0].strip()
    if not token or tokens.lookup(conn, token) is None:
        return _page("login.html", status=401, error="unknown or revoked token")
    resp = RedirectResponse("/", status_code=303)
    resp.set_cookie(COOKIE, token, httponly=True, samesite="strict", max_age=30 * 24 * 3600)
    return resp


@router.get("/logout", include_in_schema=False)
def logout() -> Response:
    """Forget the cookie."""
    resp = RedirectResponse("/login", status_code=303)
    resp.delete_cookie(COOKIE)
    return resp


@router.get("/", response_class=HTMLResponse, include_in_schema=False)
def home(request: Request, conn: Conn) -> Response:
    """The stores this token may see, with their latest run."""
    who = _viewer(request, conn)
    if who is None:
        return RedirectResponse("/login", status_code=303)
    stores = []
    for s in bridge.stores(conn):
        if who.may_read(s["name"]):
            recent = jobs.list_jobs(conn, s["name"], limit=1)
            stores.append({**s, "latest": recent[0] if recent else None})
    return _page("stores.html", stores=stores, role=who.role.value)


def _latest_done(conn: Any, store: str) -> jobs.Job | None:
    return next((j for j in jobs.list_jobs(conn, store, limit=200) if j.status is jobs.JobStatus.DONE), None)


def _not_filmed(deps: Any, report: Any) -> list[dict[str, Any]]:
    """Sides the run's coverage says were not filmed (below the filmed threshold), as whole-side stretches."""
    coverage = report.get("coverage") if isinstance(report, dict) else None
    if not isinstance(coverage, dict):
        return []
    threshold = float(coverage.get("filmed_threshold", 0.9))
    low = {int(c["side_id"]) for c in coverage.get("per_side", []) if float(c["filmed_fraction"]) < threshold}
    return [
        {"side_id": s["side_id"], "start_m": 0.0, "end_m": float(s.get("length_m", 0.0))}
        for s in deps.get("sides", [])
        if int(s["side_id"]) in low
    ]


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


@router.get("/stores/{store}", response_class=HTMLResponse, include_in_schema=False)
def store_page(store: str, request: Request, st: State, conn: Conn) -> Response:
    """A store: its latest department map (SVG), metres per department, changes, finder, recent runs."""
    who = _viewer(request, conn)
    if who is None:
        return RedirectResponse("/login", status_code=303)
    checked_store(store, conn)
    if not who.may_read(store):
        return _page("error.html", status=403, message="this token may not read that store")
    map_yaml, catalog_dir = bridge.store_inputs(conn, store)
    catalog = load_catalog(catalog_dir, verify_images=False)
    colours = {d.id: d.colour for d in catalog.departments}
    latest = _latest_done(conn, store)
    svg, totals, objects, report = None, [], [], None
    if latest is not None:
        run_dir = st.job_folder(latest.id) / "run"
        deps = _read_json(run_dir / "departments.json")
        vm = _read_json(run_dir / "virtual_map.json") or {}
        report = _read_json(run_dir / "report.json")
        if deps is not None:
            grid = bridge.store_map(conn, store)
            svg = department_map_svg(
                grid, deps, colours, f"/stores/{store}/map.png", scale=MAP_SCALE, not_filmed=_not_filmed(deps, report)
            )
            totals = [
                {"id": k, "name": v["name"], "metres": v["length_m"], "colour": colours.get(k, "#9e9e9e")}
                for k, v in deps.get("totals", {}).items()
            ]
            names = {p.id: p.name for p in catalog.products}
            objects = [
                {
                    "side": o["side_id"],
                    "along": o["along_m"],
                    "label": o["label"],
                    "name": names.get(o["label"], o["label"]),
                    "confidence": o.get("confidence"),
                }
                for o in vm.get("objects", [])
            ]
    try:
        changes = bridge.changes(conn, store)
    except RetailmapError as exc:
        changes = {"error": str(exc)}
    runs = [job_document(j, st) for j in jobs.list_jobs(conn, store, limit=10)]
    return _page(
        "store.html",
        store=store,
        svg=svg,
        totals=totals,
        objects_json=json.dumps(objects),
        changes=changes,
        runs=runs,
        latest=latest,
        warnings=(report or {}).get("warnings", []) if report else [],
        grid_scale=MAP_SCALE,
        map_yaml=map_yaml.name,
    )


@router.get("/stores/{store}/map.png", include_in_schema=False)
def store_map_png(store: str, request: Request, st: State, conn: Conn) -> Response:
    """The store's map drawn at :data:`MAP_SCALE` pixels per cell (the SVG's background)."""
    who = principal_of(request, conn)
    checked_store(store, conn)
    if not who.may_read(store):
        raise HTTPException(403, "this token may not read that store")
    return Response(bridge.map_png(conn, store, MAP_SCALE), media_type="image/png")


@router.get("/runs/{run_id}", response_class=HTMLResponse, include_in_schema=False)
def run_page(run_id: str, request: Request, st: State, conn: Conn) -> Response:
    """One run with live progress (the page polls the JSON API)."""
    who = _viewer(request, conn)
    if who is None:
        return RedirectResponse("/login", status_code=303)
    job = readable_job(run_id, conn, who)
    return _page("run.html", run=job_document(job, st))
