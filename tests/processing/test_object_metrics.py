import pytest

from retailmap.processing.object_metrics import object_metrics


def _truth():
    products = [
        {"product_id": "a", "position": [0.0, 0.0], "start_m": 0.0, "end_m": 0.2, "level": 0},
        {"product_id": "b", "position": [1.0, 0.0], "start_m": 0.9, "end_m": 1.1, "level": 0},
        {"product_id": "c", "position": [1.0, 0.0], "start_m": 0.9, "end_m": 1.1, "level": 1},
    ]
    return {"products": products}


def test_levels_tolerance_and_duplicates():
    """An object matches a product on its own level within half width + tolerance; a second object on the same
    product is a duplicate; an object near nothing is unmatched; wrong labels lower accuracy only."""
    objects = [
        {"label": "a", "position": [0.05, 0.0], "level": 0},
        {"label": "a", "position": [0.12, 0.0], "level": 0},  # duplicate on a (farther)
        {"label": "b", "position": [1.0, 0.0], "level": 1},  # level 1: c is there, labelled b: wrong
        {"label": "b", "position": [5.0, 0.0], "level": 0},  # near nothing
    ]
    m = object_metrics(objects, _truth())
    assert (m["objects_matched"], m["objects_duplicate"], m["objects_unmatched"]) == (2, 1, 1)
    assert m["classification_accuracy_pct"] == pytest.approx(25.0)
    assert m["object_precision_pct"] == pytest.approx(50.0)
    assert m["object_recall_pct"] == pytest.approx(100 * 2 / 3, abs=1e-3)
    assert m["localization_error_m"] == pytest.approx(0.025)
    # 0.15 m from a's centre lies past its 0.1 m half width: matched only with a tolerance
    tight = object_metrics([{"label": "a", "position": [0.15, 0.0], "level": 0}], _truth(), object_match_m=0.0)
    assert tight["objects_matched"] == 0
    assert object_metrics([{"label": "a", "position": [0.15, 0.0], "level": 0}], _truth())["objects_matched"] == 1


def test_no_products_gives_no_scores():
    m = object_metrics([{"label": "a", "position": [0.0, 0.0]}], {"products": []})
    assert m["classification_accuracy_pct"] is None and m["objects_unmatched"] == 1
