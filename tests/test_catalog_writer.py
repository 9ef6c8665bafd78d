"""Writing catalogs: CSVs that load back, products added to a folder, bad additions refused with the reason."""

from pathlib import Path

import cv2
import numpy as np
import pytest

from retailmap.catalog import Catalog, Department, Product, load_catalog
from retailmap.catalog_writer import add_product, save_catalog
from retailmap.errors import CatalogError


def _image(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    img = np.full((40, 30, 3), 200, np.uint8)
    img[10:30, 5:25] = (0, 0, 255)
    assert cv2.imwrite(str(path), img)
    return path


def _saved(root: Path) -> Catalog:
    _image(root / "templates/p1/a.png")
    cat = Catalog(
        root,
        (Department("d1", "Dairy", "#112233"), Department("d2", "Juice", "#445566")),
        (Product("p1", "Milk", "Arla", 0.07, 0.2, ("d1", "d2")),),
    )
    save_catalog(cat, root)
    return cat


def test_save_load_round_trip(tmp_path):
    """save_catalog writes CSVs that load back to the same departments and products."""
    cat = _saved(tmp_path)
    back = load_catalog(tmp_path)
    assert back.departments == cat.departments
    p = back.product("p1")
    assert (p.name, p.brand, p.width_m, p.height_m, p.departments) == ("Milk", "Arla", 0.07, 0.2, ("d1", "d2"))


def test_add_product_writes_a_row_and_numbers_images_after_existing(tmp_path):
    _saved(tmp_path)
    img = _image(tmp_path / "in/new.JPG")
    cat = add_product(tmp_path, "p2", [img], name="Oat milk", size_m=(0.08, 0.22), departments=("d2",))
    p = cat.product("p2")
    assert (p.name, p.width_m, p.height_m, p.departments) == ("Oat milk", 0.08, 0.22, ("d2",))
    cat = add_product(tmp_path, "p2", [img, img])  # more views of a known product: images only, no new row
    assert [t.name for t in cat.product("p2").templates] == ["p2_000.jpg", "p2_001.jpg", "p2_002.jpg"]
    assert sum(1 for ln in (tmp_path / "products.csv").read_text().splitlines() if ln.startswith("p2,")) == 1


@pytest.mark.parametrize(
    ("pid", "kwargs", "message"),
    [
        ("p;2", {}, "product id"),
        ("p2", {"departments": ("nope",)}, "unknown department 'nope'"),
        ("p2", {"size_m": (0.0, 0.2)}, "must be positive"),
    ],
)
def test_add_product_refuses_bad_input_and_leaves_the_catalog(tmp_path, pid, kwargs, message):
    _saved(tmp_path)
    before = (tmp_path / "products.csv").read_text()
    with pytest.raises(CatalogError, match=message):
        add_product(tmp_path, pid, [_image(tmp_path / "in/x.png")], **kwargs)
    assert (tmp_path / "products.csv").read_text() == before


def test_add_product_refuses_a_non_image(tmp_path):
    _saved(tmp_path)
    bad = tmp_path / "in/notes.txt"
    bad.parent.mkdir(parents=True)
    bad.write_text("not an image")
    with pytest.raises(CatalogError, match=r"not a \.png/\.jpg image file"):
        add_product(tmp_path, "p2", [bad])
    with pytest.raises(CatalogError, match="no template image"):
        add_product(tmp_path, "p2", [])
