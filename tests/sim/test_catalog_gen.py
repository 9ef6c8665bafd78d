import re

import cv2
import numpy as np
import pytest

from retailmap.sim.catalog_gen import department_colours, department_id, generate_catalog, write_catalog
from retailmap.sim.params import preset


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    sim = generate_catalog(preset("model"), 0)
    root = tmp_path_factory.mktemp("cat")
    return sim, write_catalog(sim, root, 600.0), root


def test_written_catalog_loads_back(written):
    """load_catalog reads what write_catalog wrote: same departments, products, sizes and one template each."""
    sim, loaded, root = written
    assert [d.id for d in loaded.departments] == [d.id for d in sim.catalog.departments]
    assert [d.colour for d in loaded.departments] == [d.colour for d in sim.catalog.departments]
    for a, b in zip(loaded.products, sim.catalog.products, strict=True):
        assert (a.id, a.name, a.brand, a.departments) == (b.id, b.name, b.brand, b.departments)
        assert a.width_m == pytest.approx(b.width_m, abs=1e-4) and a.height_m == pytest.approx(b.height_m, abs=1e-4)
        assert a.templates == (root / "templates" / a.id / "front.png",)


def test_template_shape_follows_physical_size(written):
    """Each template is width_m x height_m at the template resolution (to the pixel), in colour."""
    _, loaded, _ = written
    for p in loaded.products:
        img = cv2.imread(str(p.templates[0]), cv2.IMREAD_UNCHANGED)
        assert img.ndim == 3 and img.shape[2] == 3
        assert abs(img.shape[1] - p.width_m * 600) <= 1 and abs(img.shape[0] - p.height_m * 600) <= 1


def test_sizes_range_from_small_boxes_to_cereal_packs(written):
    """Product widths span small boxes (< 10 cm) to large cereal packs (> 25 cm); all fit under the next shelf."""
    sim, _, _ = written
    widths = [p.width_m for p in sim.catalog.products]
    assert min(widths) < 0.10 and max(widths) > 0.25
    clear = preset("model").level_clear_height_m
    assert all(p.height_m < clear for p in sim.catalog.products)


def test_brands_have_families_of_variants(written):
    """Several brands have two or more variants (product families), and names are unique."""
    sim, _, _ = written
    brands = [p.brand for p in sim.catalog.products]
    assert sum(brands.count(b) >= 2 for b in set(brands)) >= 5
    assert len({p.name for p in sim.catalog.products}) == len(sim.catalog.products)


def test_department_ids_and_colours():
    """Ids are lowercase slugs; colours are distinct #rrggbb even for 120 departments."""
    assert department_id("Seasonal flu") == "seasonal_flu"
    assert department_id("Children's medicine") == "children_s_medicine"
    cols = department_colours(120)
    assert len(set(cols)) == 120 and all(re.fullmatch(r"#[0-9a-f]{6}", c) for c in cols)
    # the six model departments get clearly different colours: every pair differs by > 60 in some channel
    rgb = np.array([[int(c[i : i + 2], 16) for i in (1, 3, 5)] for c in cols[:6]])
    for i in range(6):
        for j in range(i + 1, 6):
            assert np.abs(rgb[i] - rgb[j]).max() > 60


def test_catalog_deterministic():
    """The same seed gives the same catalog and designs; another seed other brands."""
    a, b, c = (generate_catalog(preset("model"), s) for s in (0, 0, 1))
    assert a.catalog.products == b.catalog.products and a.designs == b.designs
    assert [p.brand for p in a.catalog.products] != [p.brand for p in c.catalog.products]
