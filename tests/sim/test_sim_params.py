import pytest

from retailmap.config import params_from_table
from retailmap.errors import ConfigError
from retailmap.sim.params import MIN_AISLE_M, StoreParams, preset


def test_aisles_narrower_than_five_feet_are_refused():
    """An aisle width below 5 ft (1.524 m) is rejected when the params are built."""
    with pytest.raises(ConfigError, match="5 ft"):
        StoreParams(aisle_width_m=1.5)
    assert StoreParams(aisle_width_m=MIN_AISLE_M).aisle_width_m == MIN_AISLE_M


def test_glass_must_exceed_two_feet():
    """A glass door of one 0.5 m section is not longer than 2 ft and is rejected; none at all is fine."""
    with pytest.raises(ConfigError, match="2 ft"):
        StoreParams(section_width_m=0.5, glass_span_sections=1)
    assert StoreParams(section_width_m=0.5, glass_sections=0).glass_sections == 0


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("wall_thickness_m", 0.5),  # walls as thick as perimeter shelving
        ("shelf_levels", ((0.2, 0.5), (0.4, 0.7))),  # levels overlap
        ("products_per_department", (1, 2)),  # wrong count
        ("shared_products", (("Cereal", "Nowhere", 1),)),
        ("facings", (3, 1)),
        ("perimeter_walls", ("roof",)),
    ],
)
def test_nonsense_is_refused(field, value):
    """Each inconsistent field raises ConfigError naming the problem."""
    with pytest.raises(ConfigError):
        StoreParams(**{field: value})


def test_toml_lists_become_tuples():
    """Lists (as TOML gives them) are turned into tuples, so a TOML table builds the same params."""
    p = params_from_table(StoreParams, {"shelf_levels": [[0.2, 0.45], [0.48, 0.73]], "perimeter_walls": ["top"]})
    assert p.shelf_levels == ((0.2, 0.45), (0.48, 0.73))
    assert p.perimeter_walls == ("top",)


def test_presets():
    """The model preset has the paper's six departments; large has ~120; unknown names are refused."""
    m = preset("model")
    assert m.departments == ("Cereal", "Medicine", "Superbowl", "Skin care", "Seasonal flu", "Soda")
    assert sum(m.products_per_department) > 60
    big = preset("large")
    assert len(big.departments) == 120
    assert sum(big.products_per_department) == 1000
    with pytest.raises(ConfigError):
        preset("huge")
    assert preset("model", unit_rows=1).unit_rows == 1
