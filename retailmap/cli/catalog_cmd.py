"""``retailmap catalog build CATALOG``: build (or refresh) the template-library cache of a catalog."""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from ..catalog import load_catalog
from ..catalog_writer import add_product
from ..config import params_from_config, params_from_table
from ..errors import InputError
from ..recognition import RecognitionParams, build_library
from ..recognition.cache import CACHE_ENV
from ..recognition.photo_preset import PHOTO_PRESET
from .args import positive_float


def add_library_options(p: argparse.ArgumentParser) -> None:
    """Add the options that shape a template library (shared with ``recognize``)."""
    p.add_argument("--config", help="TOML file; its [recognition] table overrides RecognitionParams defaults")
    p.add_argument(
        "--pixels-per-metre",
        type=positive_float,
        default=None,
        help="frame pixels per metre at the shelf (fx / shelf distance); omit for photos of unknown scale "
        "(then templates are tried at 3 scales x 3 rotations)",
    )
    p.add_argument("--no-cache", action="store_true", help="neither read nor write the library cache")
    add_cache_option(p)


def add_cache_option(p: argparse.ArgumentParser) -> None:
    """Add ``--cache DIR`` (where template libraries are cached)."""
    p.add_argument(
        "--cache",
        metavar="DIR",
        help="folder for the template library cache (default: $RETAILMAP_CACHE_DIR, $XDG_CACHE_HOME/retailmap "
        "or ~/.cache/retailmap; never the catalog folder)",
    )


def use_cache_option(args: argparse.Namespace) -> None:
    """Apply ``--cache DIR``: through the environment, so worker processes use the same folder."""
    folder = getattr(args, "cache", None)
    if folder is None:
        return
    path = Path(folder)
    if path.exists() and not path.is_dir():
        raise InputError(f"--cache {path}: is a file, not a folder")
    os.environ[CACHE_ENV] = str(path.resolve())


def params_from_args(args: argparse.Namespace) -> RecognitionParams:
    """Return RecognitionParams from ``--config`` (table ``[recognition]``) over the defaults.

    Without ``--pixels-per-metre`` the scale is unknown and :data:`PHOTO_PRESET` applies first (several
    template scales and rotations); keys in the config file still win.
    """
    base = (
        RecognitionParams() if args.pixels_per_metre is not None else params_from_table(RecognitionParams, PHOTO_PRESET)
    )
    return params_from_config(RecognitionParams, getattr(args, "config", None), "recognition", base=base)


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

    use_cache_option(args)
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
