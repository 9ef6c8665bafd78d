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


PERFECT_SIDES = [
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
PERFECT_OBJECTS = [
    {"label": "p1", "position": [0.12, 0.0], "level": 0},
    {"label": "p2", "position": [2.2, 0.01], "level": 0},
]


def test_spurious_and_duplicate_objects_lower_accuracy_and_precision():
    """An object near no product and a second object on p2 are errors: accuracy and precision 2 of 4 = 50 %."""
    objs = [*PERFECT_OBJECTS, {"label": "p1", "position": [3.5, 0.0], "level": 0}]
    objs.append({"label": "p2", "position": [2.3, 0.0], "level": 0})
    m = evaluate_run({"sides": PERFECT_SIDES}, objs, TRUTH)
    assert m["objects_total"] == 4 and m["objects_matched"] == 2
    assert m["objects_unmatched"] == 1 and m["objects_duplicate"] == 1
    assert m["classification_accuracy_pct"] == 50.0 and m["object_precision_pct"] == 50.0
    assert m["object_recall_pct"] == 100.0 and m["recognized_objects_ratio"] == 1.0
    # the nearer of the two p2 objects is the match: its distance, not the duplicate's, is the localization error
    assert m["localization_error_m"] == pytest.approx((0.02 + 0.01) / 2, abs=1e-3)


def test_missing_objects_lower_recall_not_precision():
    """One of two products found: recall 50 %, precision and accuracy 100 % of what was reported."""
    m = evaluate_run({"sides": PERFECT_SIDES}, PERFECT_OBJECTS[:1], TRUTH)
    assert m["object_recall_pct"] == 50.0 and m["object_precision_pct"] == 100.0
    assert m["classification_accuracy_pct"] == 100.0 and m["recognized_objects_ratio"] == 0.5


def test_invented_department_and_off_face_span_are_charged():
    """A department the truth lacks (100 %), on a face it lacks, raises the mean length error and its own figure."""
    base = evaluate_run({"sides": PERFECT_SIDES}, PERFECT_OBJECTS, TRUTH)
    ghost = {
        "side_id": 5,
        "face_start": [0, 3],
        "face_end": [2, 3],  # no truth face here
        "departments": [{"department_id": "z", "start_m": 0, "end_m": 1.5}],
    }
    m = evaluate_run({"sides": [*PERFECT_SIDES, ghost]}, PERFECT_OBJECTS, TRUTH)
    assert base["department_length_error_pct"] == pytest.approx(0.0, abs=1e-9)
    assert m["invented_departments"] == ["z"] and m["off_face_length_m"] == pytest.approx(1.5)
    assert m["per_department"]["z"]["length_error_pct"] == 100.0
    assert m["department_length_error_pct"] == pytest.approx(100.0 / 3, abs=1e-3)  # a, b perfect; z 100 %
    assert "z" not in m["shelf_labelling_error_pct"]


def test_misplaced_length_does_not_make_up_for_missing_length():
    """b reported on side 1 (which has no b) instead of side 0: the misplaced metres add to b's error."""
    sides = [
        {
            "side_id": 9,
            "face_start": [4, 1.05],
            "face_end": [0, 1.05],
            "departments": [
                {"department_id": "a", "start_m": 0, "end_m": 2},
                {"department_id": "b", "start_m": 2, "end_m": 4},
            ],
        },
        {
            "side_id": 3,
            "face_start": [0, 0.02],
            "face_end": [4, 0.02],
            "departments": [{"department_id": "a", "start_m": 0, "end_m": 4}],
        },
    ]
    m = evaluate_run({"sides": sides}, PERFECT_OBJECTS, TRUTH)
    b = m["per_department"]["b"]
    assert b["measured_m"] == pytest.approx(2.0) and b["misplaced_m"] == pytest.approx(2.0)
    assert b["length_error_pct"] == pytest.approx(200.0)  # 2 m missing + 2 m in the wrong place, of 2 m
    assert m["misplaced_length_m"] == pytest.approx(2.0)
    assert m["shelf_labelling_error_pct"]["b"] == pytest.approx(100.0, abs=0.5)


def test_span_beyond_the_face_end_is_charged_past_the_tolerance():
    """0.05 m past the end is tolerated; of 0.5 m past it, the 0.4 m beyond the 0.1 m tolerance is off-face."""
    for over, charged in ((0.05, 0.0), (0.5, 0.4)):
        sides = [dict(PERFECT_SIDES[0]), dict(PERFECT_SIDES[1])]
        sides[1] = {
            **PERFECT_SIDES[1],
            "departments": [
                {"department_id": "a", "start_m": 0, "end_m": 2},
                {"department_id": "b", "start_m": 2, "end_m": 4 + over},
            ],
            "face_end": [4 + over, 0.02],
        }
        m = evaluate_run({"sides": sides}, PERFECT_OBJECTS, TRUTH)
        assert m["per_department"]["b"]["off_face_m"] == pytest.approx(charged, abs=1e-6)
        assert m["per_department"]["b"]["length_error_cm"] == pytest.approx(100 * charged, abs=1e-3)
