import pytest

from retailmap.processing.evaluate import evaluate_run

TRUTH = {
    "sides": [
        {
            "id": 0,
            "shelf_id": 0,
            "face_start": [0, 0],
            "face_end": [4, 0],
            "length_m": 4.0,
            "departments": [
                {"department_id": "a", "start_m": 0, "end_m": 2},
                {"department_id": "b", "start_m": 2, "end_m": 4},
            ],
        },
        {
            "id": 1,
            "shelf_id": 0,
            "face_start": [4, 1],
            "face_end": [0, 1],
            "length_m": 4.0,
            "departments": [{"department_id": "a", "start_m": 0, "end_m": 4}],
        },
    ],
    "products": [
        {"product_id": "p1", "side_id": 0, "start_m": 0.0, "end_m": 0.2, "level": 0, "position": [0.1, 0.0]},
        {"product_id": "p2", "side_id": 0, "start_m": 2.0, "end_m": 2.4, "level": 0, "position": [2.2, 0.0]},
    ],
}


def test_perfect_run_scores_zero_error():
    """A run that reproduces the truth (on reversed, offset side ids) has zero errors and full accuracy."""
    run = {
        "sides": [
            {
                "side_id": 9,
                "face_start": [4, 1.05],
                "face_end": [0, 1.05],
                "departments": [{"department_id": "a", "start_m": 0, "end_m": 4}],
            },
            {
                "side_id": 3,
                "face_start": [0, 0.02],
                "face_end": [4, 0.02],
                "departments": [
                    {"department_id": "a", "start_m": 0, "end_m": 2},
                    {"department_id": "b", "start_m": 2, "end_m": 4},
                ],
            },
        ]
    }
    objs = [{"label": "p1", "position": [0.12, 0.0], "level": 0}, {"label": "p2", "position": [2.2, 0.01], "level": 0}]
    m = evaluate_run(run, objs, TRUTH)
    assert m["department_length_error_pct"] == pytest.approx(0.0, abs=1e-9)
    assert m["shelf_labelling_error_pct"] == {"a": 0.0, "b": 0.0}
    assert m["classification_accuracy_pct"] == 100.0 and m["recognized_objects_ratio"] == 1.0
    assert m["localization_error_m"] == pytest.approx(0.015, abs=1e-3)


def test_shifted_boundary_and_missing_side_are_counted():
    """A boundary 0.5 m late and an unfilmed side show as length and labelling errors; a wrong label as 50 %."""
    run = {
        "sides": [
            {
                "side_id": 0,
                "face_start": [0, 0],
                "face_end": [4, 0],
                "departments": [
                    {"department_id": "a", "start_m": 0, "end_m": 2.5},
                    {"department_id": "b", "start_m": 2.5, "end_m": 4},
                ],
            },
        ]
    }
    objs = [{"label": "p1", "position": [0.1, 0.0], "level": 0}, {"label": "p1", "position": [2.2, 0.0], "level": 0}]
    m = evaluate_run(run, objs, TRUTH)
    per = m["per_department"]
    assert per["a"]["true_m"] == 6.0 and per["a"]["measured_m"] == pytest.approx(2.5)
    assert per["b"]["measured_m"] == pytest.approx(1.5)
    assert m["shelf_labelling_error_pct"]["b"] == pytest.approx(25.0, abs=0.5)
    assert m["shelf_labelling_error_pct"]["a"] == pytest.approx(100 * 4 / 6, abs=0.5)
    assert m["classification_accuracy_pct"] == 50.0 and m["recognized_objects_ratio"] == 0.5
