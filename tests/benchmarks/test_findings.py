"""Benchmark findings are computed from the measured table, so a missed target can never read as met."""

import pytest

HEADER = "| case | dept length error % | cm | worst ... |"
ROW = (
    "| {name} | 1.03 (0.62-2.38) | 6.0 (3.2-12.3) | 1.11 (0.97-3.71) | 0.34 (0.27-1.87) / 0.82 (0.37-3.71) | "
    "97.92 (97.38-99.41) | 0.979 (0.968-0.988) | 0.025 (0.023-0.027) | {fps} | 0.17 (0.17-0.18) |"
)


@pytest.fixture(scope="module")
def bench_pipeline(import_benchmark):
    return import_benchmark("bench_pipeline")


def test_a_slow_seed_fails_the_speed_target(bench_pipeline):
    """One seed at 3.75 frames/s under the 4 frames/s target is reported as not met, naming the case."""
    rows = [ROW.format(name="full", fps="4.73 (4.51-5.04)"), ROW.format(name="no glass", fps="4.61 (3.75-4.75)")]
    text = bench_pipeline.findings(rows)
    assert "processing speed: worst 3.75 frames/s (no glass)" in text
    assert "NOT met in no glass" in text and "3 of 4 targets met" in text
    assert "every target" not in text


def test_all_targets_met(bench_pipeline):
    """When every cell is inside its target, the findings say so, with the worst values."""
    text = bench_pipeline.findings([ROW.format(name="full", fps="4.73 (4.51-5.04)")])
    assert "4 of 4 targets met in every case on every seed." in text
    assert "department length error: worst 2.38 %" in text and "classification accuracy: worst 97.38 %" in text
