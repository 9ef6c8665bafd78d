from pathlib import Path

import cv2
import numpy as np
import pytest

from retailmap.catalog import load_catalog
from retailmap.errors import CatalogError


def _image(path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    img = np.full((40, 30, 3), 200, np.uint8)
    img[10:30, 5:25] = (0, 0, 255)
    assert cv2.imwrite(str(path), img)


def _catalog(root: Path, products: str, departments: str = "id,name,colour\nd1,Dairy,#ff0000\nd2,Juice,#00ff00\n"):
    root.mkdir(parents=True, exist_ok=True)
    (root / "departments.csv").write_text(departments)
    (root / "products.csv").write_text(products)
    return root


HEADER = "id,name,brand,width_m,height_m,departments\n"


def test_full_catalog_loads(tmp_path):
    """A well-formed catalog keeps file order, sizes and several departments per product."""
    _image(tmp_path / "templates/p1/a.png")
    _image(tmp_path / "templates/p2/b.jpg")
    _catalog(tmp_path, HEADER + "p1,Milk,Arla,0.07,0.2,d1\np2,Juice,Bravo,0.08,0.25,d1;d2\n")
    cat = load_catalog(tmp_path)
    assert [p.id for p in cat.products] == ["p1", "p2"]
    assert cat.product("p2").departments == ("d1", "d2")
    assert cat.product("p1").width_m == pytest.approx(0.07)
    assert cat.department("d1").bgr == (0, 0, 255)


def test_plain_template_folder_loads(tmp_path):
    """A folder with only templates/<id>/ images loads with default sizes and one department; text files ignored."""
    _image(tmp_path / "templates/x/x.png")
    _image(tmp_path / "templates/y/y.jpg")
    (tmp_path / "templates/y/notes.txt").write_text("hello")
    (tmp_path / "templates/empty").mkdir()
    cat = load_catalog(tmp_path)
    assert [p.id for p in cat.products] == ["x", "y"]
    assert len(cat.product("y").templates) == 1
    assert len(cat.departments) == 1 and cat.products[0].departments == (cat.departments[0].id,)


@pytest.mark.parametrize(
    ("products", "message"),
    [
        (HEADER + "p1,Milk,Arla,0.07,0.2,d1\np1,Milk,Arla,0.07,0.2,d1\n", "products.csv:3: duplicate product id 'p1'"),
        (HEADER + "p1,Milk,Arla,0.07,0.2,dx\n", "products.csv:2: unknown department 'dx'"),
        (HEADER + "p1,Milk,Arla,abc,0.2,d1\n", "products.csv:2: width_m/height_m must be numbers"),
        (HEADER + "p1,Milk,Arla,0.07,-1,d1\n", "products.csv:2: product size must be positive"),
        (HEADER + "p1,Milk,Arla,0.07,0.2,\n", "products.csv:2: product 'p1' has no department"),
        (HEADER + "p1,Milk,Arla,0.07,0.2,d1\np9,Nine,X,0.07,0.2,d1\n", "products.csv:3: no template images"),
        ("id,name\np1,Milk\n", "missing column(s) width_m, height_m, departments"),
    ],
)
def test_bad_products_name_file_and_line(tmp_path, products, message):
    """Each malformed products.csv gives one CatalogError naming the file, the line and the problem."""
    _image(tmp_path / "templates/p1/a.png")
    _catalog(tmp_path, products)
    with pytest.raises(CatalogError) as err:
        load_catalog(tmp_path)
    assert message in str(err.value)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize(
    ("departments", "message"),
    [
        ("id,name,colour\nd1,A,#ff0000\nd1,B,#00ff00\n", "departments.csv:3: duplicate department id 'd1'"),
        ("id,name,colour\nd1,A,red\n", "departments.csv:2: colour 'red' is not #rrggbb"),
        ("id,name,colour\n,A,#ff0000\n", "departments.csv:2: empty department id"),
    ],
)
def test_bad_departments_name_file_and_line(tmp_path, departments, message):
    """Malformed departments.csv rows are reported with file and line."""
    _image(tmp_path / "templates/p1/a.png")
    _catalog(tmp_path, HEADER + "p1,Milk,Arla,0.07,0.2,d1\n", departments)
    with pytest.raises(CatalogError, match=message):
        load_catalog(tmp_path)


def test_unreadable_image_is_named(tmp_path):
    """A template that is not a decodable image is reported with its path and the products.csv line."""
    _image(tmp_path / "templates/p1/a.png")
    bad = tmp_path / "templates/p1/b.jpg"
    bad.write_bytes(b"not a jpeg at all")
    _catalog(tmp_path, HEADER + "p1,Milk,Arla,0.07,0.2,d1\n")
    with pytest.raises(CatalogError) as err:
        load_catalog(tmp_path)
    assert "products.csv:2" in str(err.value) and "b.jpg" in str(err.value)
    assert len(load_catalog(tmp_path, verify_images=False).product("p1").templates) == 2


def test_unreadable_image_in_plain_folder(tmp_path):
    """A corrupt image in a plain template folder is named too."""
    (tmp_path / "templates/q").mkdir(parents=True)
    (tmp_path / "templates/q/q.png").write_bytes(b"\x89PNG broken")
    with pytest.raises(CatalogError, match=r"q\.png cannot be read"):
        load_catalog(tmp_path)


def test_missing_folder_and_empty(tmp_path):
    """A missing folder and a folder with nothing usable are both CatalogErrors."""
    with pytest.raises(CatalogError, match="catalog folder not found"):
        load_catalog(tmp_path / "nope")
    with pytest.raises(CatalogError, match=r"neither products\.csv nor a templates"):
        load_catalog(tmp_path)


def test_real_grocery_folder_loads(shared_data):
    """The real grocery template folder (plain layout, with description .txt files) loads all 31 classes."""
    cat = load_catalog(shared_data / "products/grocery_store")
    assert len(cat.products) == 31
    assert all(len(p.templates) == 1 for p in cat.products)
