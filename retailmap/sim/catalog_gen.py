"""Generated planogram catalogs: departments, brands and their product variants, packaging designs.

:func:`generate_catalog` draws the catalog of a :class:`~retailmap.sim.params.StoreParams` from a seed;
:func:`write_catalog` writes it as a ``planogram_db`` folder (``departments.csv``, ``products.csv``,
``templates/<product_id>/front.png``) that :func:`retailmap.catalog.load_catalog` reads back.
"""

from __future__ import annotations

import colorsys
import logging
import re
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import cv2
import numpy as np

from ..catalog import Catalog, Department, Product, load_catalog
from ..catalog_writer import save_catalog
from ..errors import CatalogError
from .designs import PackagingDesign, brand_design, variant_design
from .names import BRAND_SYLLABLES, BRAND_WORDS, KINDS, department_kind
from .packaging import render_packaging
from .params import StoreParams

log = logging.getLogger(__name__)

#: Legible, clearly different colours for the first departments (the model store's six come first).
PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#17becf", "#8c564b", "#e377c2", "#bcbd22",
           "#7f7f7f")  # fmt: skip
TEMPLATE_NAME = "front.png"
#: Products must leave this much head room below the shelf above.
HEAD_ROOM_M = 0.01


@dataclass(frozen=True, slots=True)
class SimCatalog:
    """A generated catalog: the records :mod:`retailmap.catalog` uses plus each product's packaging design.

    ``designs[i]`` belongs to ``catalog.products[i]``. ``catalog.root`` is a placeholder until written.
    """

    catalog: Catalog
    designs: tuple[PackagingDesign, ...]

    def design(self, product_id: str) -> PackagingDesign:
        """Return the packaging design of one product."""
        for p, d in zip(self.catalog.products, self.designs, strict=True):
            if p.id == product_id:
                return d
        raise KeyError(product_id)


def department_id(name: str) -> str:
    """Make a short id from a department name: lowercase words joined by ``_`` (``Skin care`` -> ``skin_care``)."""
    return re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")


def department_colours(n: int) -> list[str]:
    """``n`` distinct ``#rrggbb`` colours: the palette, then hues spread by the golden angle.

    Notes
    -----
    Hue ``h_k = (k * 0.618...) mod 1`` never repeats and keeps neighbours far apart; saturation and value cycle
    over three levels so that close hues still differ in strength, and value stays >= 0.55 so that white text
    and thin lines on a light map remain legible.
    """
    out = list(PALETTE[:n])
    k = 0
    while len(out) < n:
        h = (k * 0.6180339887) % 1.0
        s = (0.85, 0.6, 0.95)[k % 3]
        v = (0.8, 0.65, 0.55)[(k // 3) % 3]
        r, g, b = colorsys.hsv_to_rgb(h, s, v)
        c = f"#{round(r * 255):02x}{round(g * 255):02x}{round(b * 255):02x}"
        if c not in out:
            out.append(c)
        k += 1
    return out


def _brand_name(rng: np.random.Generator, taken: set[str]) -> str:
    while True:
        n = int(rng.integers(2, 4))
        word = "".join(str(s) for s in rng.choice(BRAND_SYLLABLES, size=n)).capitalize()
        if rng.random() < 0.35:
            word = f"{word} {rng.choice(BRAND_WORDS)}"
        if word not in taken:
            taken.add(word)
            return word


def generate_catalog(params: StoreParams, rng: np.random.Generator | int | None = None) -> SimCatalog:
    """Draw departments, brands, products and packaging designs.

    Parameters
    ----------
    params
        Department names, product counts, shared products, variants per brand.
    rng
        Seed or generator; the same seed gives the same catalog.

    Returns
    -------
    SimCatalog
        Products ``p0000, p0001, ...`` grouped by home department and brand; each product's first department
        is its home, further ones are those it is shared with.
    """
    gen = np.random.default_rng(rng)
    depts = tuple(
        Department(department_id(n), n, c)
        for n, c in zip(params.departments, department_colours(len(params.departments)), strict=True)
    )
    if len({d.id for d in depts}) != len(depts):
        raise CatalogError("department names give duplicate ids")
    max_h = params.level_clear_height_m - HEAD_ROOM_M
    max_w = params.section_width_m
    products: list[Product] = []
    designs: list[PackagingDesign] = []
    taken: set[str] = set()
    for di, (dept, n_products) in enumerate(zip(depts, params.products_per_department, strict=True)):
        kind = KINDS[department_kind(dept.name, di)]
        made = 0
        while made < n_products:
            n_var = min(int(rng_int(gen, params.variants_per_brand)), n_products - made)
            brand = _brand_name(gen, taken)
            tagline = str(gen.choice(("Since 1987", "New!", "Premium", "Value", "Family", "Original recipe")))
            bdesign = brand_design(gen, brand, tagline)
            w = float(min(gen.uniform(*kind.width_m), max_w))
            h = float(min(gen.uniform(*kind.height_m), max_h))
            variants = gen.choice(len(kind.variants), size=n_var, replace=False)
            for vi in variants:
                vname = kind.variants[int(vi)]
                pid = f"p{len(products):04d}"
                scale = 1.0 if gen.random() < 0.7 else float(gen.uniform(0.85, 1.0))  # a smaller family member
                products.append(Product(pid, f"{brand} {vname}", brand, round(w * scale, 3), round(h * scale, 3),
                                        (dept.id,)))  # fmt: skip
                designs.append(variant_design(gen, bdesign, vname))
            made += n_var
    by_dept = {d.id: [i for i, p in enumerate(products) if p.departments[0] == d.id] for d in depts}
    shared: set[int] = set()

    def share(i: int, other: str) -> None:
        products[i] = replace(products[i], departments=(*products[i].departments, other))
        shared.add(i)

    for home, other, count in params.shared_products:
        candidates = [i for i in by_dept[department_id(home)] if i not in shared]
        for i in gen.choice(candidates, size=count, replace=False):
            share(int(i), department_id(other))
    for _ in range(params.random_shared_products if len(depts) > 1 else 0):
        i = int(gen.integers(len(products)))
        others = [d.id for d in depts if d.id not in products[i].departments]
        share(i, str(gen.choice(others)))
    log.debug("generated %d products in %d departments", len(products), len(depts))
    return SimCatalog(Catalog(Path("planogram_db"), depts, tuple(products)), tuple(designs))


def rng_int(gen: np.random.Generator, bounds: tuple[int, int]) -> int:
    """Draw an integer uniformly in ``[lo, hi]`` (both included)."""
    return int(gen.integers(bounds[0], bounds[1] + 1))


def write_catalog(
    sim: SimCatalog,
    root: str | Path,
    px_per_m: float,
    progress: Callable[[int, int], None] | None = None,
) -> Catalog:
    """Write ``sim`` as a ``planogram_db`` folder with one ``front.png`` template per product; return it loaded.

    Parameters
    ----------
    sim
        The generated catalog.
    root
        The folder to write (created).
    px_per_m
        Template resolution.
    progress
        Called as ``progress(done, total)`` after each template.
    """
    base = Path(root)
    save_catalog(sim.catalog, base)
    total = len(sim.designs)
    for k, (p, d) in enumerate(zip(sim.catalog.products, sim.designs, strict=True)):
        folder = base / "templates" / p.id
        folder.mkdir(parents=True, exist_ok=True)
        img = render_packaging(d, p.width_m, p.height_m, px_per_m)
        if not cv2.imwrite(str(folder / TEMPLATE_NAME), img, [cv2.IMWRITE_PNG_COMPRESSION, 9]):
            raise CatalogError(f"{folder / TEMPLATE_NAME}: could not write template image")
        if progress is not None:
            progress(k + 1, total)
    return load_catalog(base)
