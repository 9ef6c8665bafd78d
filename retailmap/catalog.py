"""Planogram catalogs: departments, products and their template images, as a folder a retailer could produce.

Folder layout (``planogram_db/<name>/``)::

    departments.csv   id,name,colour              colour as #rrggbb
    products.csv      id,name,brand,width_m,height_m,departments
                      departments: the ids of every department the product may appear in, separated by ';'
    templates/<product_id>/*.png|*.jpg            one or more images of the product's front face

A folder holding only ``templates/<product_id>/`` images loads too: every product gets the default size and
the single department ``all``.
"""

from __future__ import annotations

import csv
import logging
import math
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from .errors import CatalogError
from .inputs import MAX_IMAGE_PIXELS, MAX_TEXT_BYTES, check_image_pixels

log = logging.getLogger(__name__)

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")
DEFAULT_SIZE_M = (0.15, 0.20)
DEFAULT_DEPARTMENT = "all"
_COLOUR = re.compile(r"^#[0-9a-fA-F]{6}$")
#: Largest product front face accepted, metres (a pallet display is about 1.2 m).
MAX_PRODUCT_SIZE_M = 5.0


def check_product_id(pid: str, where: str) -> None:
    """Refuse a product id that is not a plain name: ids name folders under ``templates/``, never paths.

    Raises
    ------
    CatalogError
        If ``pid`` is ``.`` / ``..``, holds a path separator, a NUL or a control character, or starts with ``.``.
    """
    bad = (
        pid in (".", "..")
        or pid.startswith(".")
        or any(c in pid for c in ("/", "\\", "\0", ":"))
        or any(ord(c) < 32 for c in pid)
    )
    if bad:
        raise CatalogError(f"{where}: product id {pid!r} is not a plain name (no '/', '\\', ':' or leading '.')")


@dataclass(frozen=True, slots=True)
class Department:
    """A department: ``id`` (short, unique), display ``name`` and ``colour`` as ``#rrggbb``."""

    id: str
    name: str
    colour: str

    @property
    def bgr(self) -> tuple[int, int, int]:
        """The colour as an OpenCV BGR triple."""
        h = self.colour.lstrip("#")
        return int(h[4:6], 16), int(h[2:4], 16), int(h[0:2], 16)


@dataclass(frozen=True, slots=True)
class Product:
    """A product type: physical front-face size in metres and the departments it may appear in."""

    id: str
    name: str
    brand: str
    width_m: float
    height_m: float
    departments: tuple[str, ...]
    templates: tuple[Path, ...] = ()


@dataclass(frozen=True, slots=True)
class Catalog:
    """A loaded catalog. ``departments`` and ``products`` keep file order."""

    root: Path
    departments: tuple[Department, ...]
    products: tuple[Product, ...]

    def department(self, dept_id: str) -> Department:
        """Return the department with id ``dept_id``."""
        for d in self.departments:
            if d.id == dept_id:
                return d
        raise KeyError(dept_id)

    def product(self, product_id: str) -> Product:
        """Return the product with id ``product_id``."""
        for p in self.products:
            if p.id == product_id:
                return p
        raise KeyError(product_id)


def _templates(root: Path, product_id: str) -> tuple[Path, ...]:
    folder = root / "templates" / product_id
    if not folder.is_dir():
        return ()
    return tuple(sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES))


def check_images(paths: Iterable[Path], where: str) -> None:
    """Raise if any image cannot be decoded (a truncated file, a text file named .jpg...)."""
    import cv2  # local: catalog loading without verification must not need OpenCV

    for path in paths:
        check_image_pixels(path, MAX_IMAGE_PIXELS, error=CatalogError, what="template image")
        try:
            ok = cv2.imread(str(path), cv2.IMREAD_REDUCED_GRAYSCALE_8) is not None
        except cv2.error:
            ok = False
        if not ok:
            raise CatalogError(f"{where}: template image {path} cannot be read (not an image or corrupt)")


def _read_csv(path: Path, required: Iterable[str]) -> list[tuple[int, dict[str, str]]]:
    try:
        if path.stat().st_size > MAX_TEXT_BYTES:
            raise CatalogError(f"{path}: larger than {MAX_TEXT_BYTES // 2**20} MB")
        with path.open(newline="", encoding="utf-8-sig") as fh:  # -sig: a spreadsheet's byte-order mark
            reader = csv.DictReader(fh)
            missing = [c for c in required if c not in (reader.fieldnames or [])]
            if missing:
                raise CatalogError(f"{path}: missing column(s) {', '.join(missing)}")
            return [
                (i + 2, {k: v.strip() if isinstance(v, str) else "" for k, v in row.items() if k})
                for i, row in enumerate(reader)
            ]
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise CatalogError(f"{path}: cannot read ({exc})") from None


def load_catalog(root: str | Path, *, verify_images: bool = True) -> Catalog:
    """Load a catalog folder.

    Parameters
    ----------
    root
        The catalog folder (``departments.csv``, ``products.csv``, ``templates/``), or a folder holding only
        ``templates/<product_id>/`` images.
    verify_images
        Decode every template image once so that a corrupt file is reported here, naming it, rather than in
        the middle of a library build.

    Raises
    ------
    CatalogError
        Naming the file and line: a missing folder or column, an empty or duplicate id, a bad colour, an
        unknown department, a bad size, a product without template images, an unreadable image.
    """
    base = Path(root)
    if not base.is_dir():
        raise CatalogError(f"{base}: catalog folder not found")
    dept_csv, prod_csv = base / "departments.csv", base / "products.csv"
    if not prod_csv.exists():
        return _load_plain_folder(base, verify_images)
    departments: list[Department] = []
    if dept_csv.exists():
        for line, row in _read_csv(dept_csv, ("id", "name", "colour")):
            if not row["id"]:
                raise CatalogError(f"{dept_csv}:{line}: empty department id")
            if any(d.id == row["id"] for d in departments):
                raise CatalogError(f"{dept_csv}:{line}: duplicate department id '{row['id']}'")
            colour = row["colour"] or "#808080"
            if not _COLOUR.match(colour):
                raise CatalogError(f"{dept_csv}:{line}: colour '{colour}' is not #rrggbb")
            departments.append(Department(row["id"], row["name"] or row["id"], colour))
        if not departments:
            raise CatalogError(f"{dept_csv}: no departments")
    else:
        departments.append(Department(DEFAULT_DEPARTMENT, "All products", "#808080"))
    known = {d.id for d in departments}
    products: list[Product] = []
    seen: set[str] = set()
    for line, row in _read_csv(prod_csv, ("id", "width_m", "height_m", "departments")):
        where = f"{prod_csv}:{line}"
        pid = row["id"]
        if not pid:
            raise CatalogError(f"{where}: empty product id")
        check_product_id(pid, where)
        if pid in seen:
            raise CatalogError(f"{where}: duplicate product id '{pid}'")
        seen.add(pid)
        try:
            w, h = float(row["width_m"]), float(row["height_m"])
        except ValueError:
            raise CatalogError(f"{where}: width_m/height_m must be numbers") from None
        if not (math.isfinite(w) and math.isfinite(h) and 0 < w <= MAX_PRODUCT_SIZE_M and 0 < h <= MAX_PRODUCT_SIZE_M):
            raise CatalogError(
                f"{where}: product size must be positive, finite and at most {MAX_PRODUCT_SIZE_M} m, got "
                f"{row['width_m']} x {row['height_m']}"
            )
        depts = tuple(d for d in (x.strip() for x in row["departments"].split(";")) if d)
        if not depts:
            raise CatalogError(f"{where}: product '{pid}' has no department")
        for d in depts:
            if d not in known:
                raise CatalogError(f"{where}: unknown department '{d}' (known: {', '.join(sorted(known))})")
        templates = _templates(base, pid)
        if not templates:
            raise CatalogError(f"{where}: no template images in {base / 'templates' / pid}")
        if verify_images:
            check_images(templates, where)
        products.append(Product(pid, row.get("name") or pid, row.get("brand", ""), w, h, depts, templates))
    if not products:
        raise CatalogError(f"{prod_csv}: no products")
    tdir = base / "templates"
    if tdir.is_dir():
        stray = sorted(p.name for p in tdir.iterdir() if p.is_dir() and p.name not in seen)
        if stray:
            log.warning("%s: template folder(s) not in products.csv, ignored: %s", tdir, ", ".join(stray))
    log.info("catalog %s: %d departments, %d products", base, len(departments), len(products))
    return Catalog(base, tuple(departments), tuple(products))


def _load_plain_folder(base: Path, verify_images: bool) -> Catalog:
    folder = base / "templates"
    if not folder.is_dir():
        raise CatalogError(f"{base}: neither products.csv nor a templates/ folder")
    products = []
    for sub in sorted(p for p in folder.iterdir() if p.is_dir() and not p.name.startswith(".")):
        check_product_id(sub.name, str(sub))
        templates = _templates(base, sub.name)
        if not templates:
            log.warning("%s: no images, folder ignored", sub)
        else:
            if verify_images:
                check_images(templates, str(sub))
            w, h = DEFAULT_SIZE_M
            products.append(Product(sub.name, sub.name, "", w, h, (DEFAULT_DEPARTMENT,), templates))
    if not products:
        raise CatalogError(f"{folder}: no template images found")
    return Catalog(base, (Department(DEFAULT_DEPARTMENT, "All products", "#808080"),), tuple(products))
