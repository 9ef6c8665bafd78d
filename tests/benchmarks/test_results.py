"""RESULTS.md is generated: every section has the script that writes it, and the index at the top is current."""

import pytest


@pytest.fixture(scope="module")
def results(import_benchmark):
    return import_benchmark("_results")


def test_every_section_is_written_by_one_script(results):
    """No hand-written section: each ``## `` title is a string literal of exactly one benchmark script."""
    titles = results.section_titles(results.RESULTS.read_text(encoding="utf-8"))
    assert len(titles) >= 15 and len(set(titles)) == len(titles)
    writers = {t: results.writers_of(t) for t in titles}
    assert {t: w for t, w in writers.items() if len(w) != 1} == {}


def test_index_is_current(results):
    """The index at the top is what the scripts would write now (sections, their scripts, their run dates)."""
    text = results.RESULTS.read_text(encoding="utf-8")
    assert results.with_index(text) == text
    assert "| Upload service | `benchmarks/bench_service.py` |" in text


def test_index_names_a_section_no_script_writes(results):
    """A section added by hand shows up as written by no script, with its run date."""
    section = "## Made up\n\nMachine: x; run 2026-01-02 03:04.\n"
    out = results.with_index("# Benchmark results\n\n" + section)
    assert "| Made up | (none) | 2026-01-02 03:04 |" in out and out.endswith(section)
