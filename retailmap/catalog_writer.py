"""Writing planogram catalogs: a catalog's CSV files, and products added to a catalog folder.

The reader and the records are in :mod:`retailmap.catalog`; this module only writes, in the same layout.
"""

from __future__ import annotations

import csv
import logging
import shutil
from collections.abc import Iterable
from pathlib import Path

from .catalog import DEFAULT_SIZE_M, IMAGE_SUFFIXES, Catalog, check_images, check_product_id, load_catalog
from .errors import CatalogError

log = logging.getLogger(__name__)


def save_catalog(catalog: Catalog, root: str | Path) -> Path:
    """Write ``departments.csv`` and ``products.csv`` of ``catalog`` into ``root``.

    Template images are not copied: the caller writes them under ``root/templates/<product_id>/``.
    """
    base = Path(root)
    base.mkdir(parents=True, exist_ok=True)
    with (base / "departments.csv").open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["id", "name", "colour"])
        for d in catalog.departments:
            w.writerow([d.id, d.name, d.colour])
    with (base / "products.csv").open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["id", "name", "brand", "width_m", "height_m", "departments"])
        for p in catalog.products:
            w.writerow([p.id, p.name, p.brand, f"{p.width_m:.4f}", f"{p.height_m:.4f}", ";".join(p.departments)])
    return base


def add_product(
    root: str | Path,
    product_id: str,
    images: Iterable[str | Path],
    *,
    name: str = "",
    brand: str = "",
    size_m: tuple[float, float] | None = None,
    departments: tuple[str, ...] = (),
) -> Catalog:
    """Add a product (or more template images of an existing one) to the catalog folder ``root``.

    The images are copied to ``templates/<product_id>/`` (numbered after any already there). A catalog with a
    ``products.csv`` gets a new row (size default :data:`DEFAULT_SIZE_M`, department default the first one);
    a templates-only catalog needs only the images. Returns the reloaded catalog.

    Raises
    ------
    CatalogError
        The id is empty or not a plain name, an image is missing or unreadable, a department is unknown.
    """
    base = Path(root)
    cat = load_catalog(base)
    check_product_id(product_id, "catalog add")
    if not product_id or any(c in product_id for c in ",;"):
        raise CatalogError(f"catalog add: product id {product_id!r} must be a non-empty name without , or ;")
    paths = [Path(p) for p in images]
    if not paths:
        raise CatalogError("no template image given")
    for p in paths:
        if p.suffix.lower() not in IMAGE_SUFFIXES or not p.is_file():
            raise CatalogError(f"{p}: not a .png/.jpg image file")
    check_images(paths, "catalog add")
    known = [p.id for p in cat.products]
    prod_csv = base / "products.csv"
    if product_id not in known and prod_csv.exists():
        depts = departments or (cat.departments[0].id,)
        known_depts = [d.id for d in cat.departments]
        for d in depts:
            if d not in known_depts:
                raise CatalogError(f"unknown department '{d}' (known: {', '.join(known_depts)})")
        w, h = size_m or DEFAULT_SIZE_M
        if not (w > 0 and h > 0):
            raise CatalogError(f"product size must be positive, got {w} x {h}")
        with prod_csv.open("a", newline="", encoding="utf-8") as fh:
            csv.writer(fh, lineterminator="\n").writerow(
                [product_id, name or product_id, brand, f"{w:.4f}", f"{h:.4f}", ";".join(depts)]
            )
    folder = base / "templates" / product_id
    folder.mkdir(parents=True, exist_ok=True)
    start = len(list(folder.iterdir()))
    for i, p in enumerate(paths):
        shutil.copyfile(p, folder / f"{product_id}_{start + i:03d}{p.suffix.lower()}")
    log.info("catalog %s: %d image(s) added to %s", base, len(paths), product_id)
    return load_catalog(base)
