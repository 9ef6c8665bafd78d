"""``retailmap catalog build CATALOG``: build (or refresh) the template-library cache of a catalog."""

from __future__ import annotations

import argparse
import json
from typing import Any

from ..catalog import add_product, load_catalog
from ..config import load_toml, params_from_table
from ..recognition import RecognitionParams, build_library
from ..recognition.params import UNKNOWN_SCALE


def add_library_options(p: argparse.ArgumentParser) -> None:
    """Add the options that shape a template library (shared with ``recognize``)."""
    p.add_argument("--config", help="TOML file; its [recognition] table overrides RecognitionParams defaults")
    p.add_argument(
        "--pixels-per-metre",
        type=float,
        default=None,
        help="frame pixels per metre at the shelf (fx / shelf distance); omit for photos of unknown scale "
        "(then templates are tried at 3 scales x 3 rotations)",
    )
    p.add_argument("--no-cache", action="store_true", help="neither read nor write the library cache")


def params_from_args(args: argparse.Namespace) -> RecognitionParams:
    """Return RecognitionParams from ``--config`` (table ``[recognition]``) over the defaults.

    Without ``--pixels-per-metre`` the scale is unknown and :data:`UNKNOWN_SCALE` applies first (several
    template scales and rotations); keys in the config file still win.
    """
    table: dict[str, Any] = {}
    if args.pixels_per_metre is None:
        table.update(UNKNOWN_SCALE)
    if getattr(args, "config", None):
        table.update(load_toml(args.config).get("recognition") or {})
    return params_from_table(RecognitionParams, table, where=f"{getattr(args, 'config', '')} [recognition]")


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``catalog`` subcommand."""
    p = sub.add_parser(
        "catalog",
        help="work with a planogram catalog (build its template library cache, add products)",
        description="Catalog tools. `catalog build CATALOG` loads and validates the catalog folder, builds the "
        "dense-SIFT template library (or finds it up to date in the cache) and prints a JSON summary. "
        "`catalog add CATALOG --id ID --name NAME IMAGE...` adds a product (e.g. from the crops `recognize` "
        "saves for unknown products) or more images of an existing one.",
    )
    csub = p.add_subparsers(dest="catalog_command", metavar="ACTION", required=True)
    b = csub.add_parser("build", help="build or refresh the template library cache and print a summary")
    b.add_argument("catalog", help="catalog folder (products.csv + templates/, or only templates/<id>/)")
    add_library_options(b)
    b.set_defaults(func=run_build)
    a = csub.add_parser("add", help="add a product (or more template images of one) to the catalog")
    a.add_argument("catalog", help="catalog folder")
    a.add_argument("images", nargs="+", metavar="IMAGE", help="template images (png/jpg) of the product's front")
    a.add_argument("--id", dest="product_id", required=True, help="product id (a plain name)")
    a.add_argument("--name", default="", help="display name (default: the id)")
    a.add_argument("--brand", default="")
    a.add_argument("--size-m", nargs=2, type=float, metavar=("W", "H"), help="front face size in metres")
    a.add_argument("--department", action="append", default=[], help="department id (repeat; default: the first one)")
    a.set_defaults(func=run_add)


def run_build(args: argparse.Namespace) -> int:
    """Build the library and print its summary."""
    from tqdm import tqdm

    catalog = load_catalog(args.catalog)
    params = params_from_args(args)
    with tqdm(total=len(catalog.products), desc="templates", unit="product", leave=False) as bar:

        def progress(done: int, total: int) -> None:
            bar.n = done
            bar.refresh()

        lib = build_library(
            catalog, params, pixels_per_metre=args.pixels_per_metre, cache=not args.no_cache, progress=progress
        )
    summary = {"catalog": str(args.catalog), "departments": len(catalog.departments), **lib.summary()}
    print(json.dumps(summary, indent=2))
    return 0


def run_add(args: argparse.Namespace) -> int:
    """Add the product and print the catalog's product count; the library is rebuilt on next use."""
    cat = add_product(
        args.catalog,
        args.product_id,
        args.images,
        name=args.name,
        brand=args.brand,
        size_m=tuple(args.size_m) if args.size_m else None,
        departments=tuple(args.department),
    )
    product = cat.product(args.product_id)
    print(
        json.dumps(
            {
                "catalog": str(args.catalog),
                "product": product.id,
                "templates": len(product.templates),
                "products": len(cat.products),
            },
            indent=2,
        )
    )
    return 0
