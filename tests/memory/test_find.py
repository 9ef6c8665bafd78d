"""``retailmap find``: fuzzy product search (typos, partial words, case, ids) and the drive to the product."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import cv2
from hypothesis import given, settings
from hypothesis import strategies as st

from retailmap.catalog import load_catalog
from retailmap.cli import main
from retailmap.memory.find import match_score, search_products
from tests.conftest import REPO

from .synth import write_synthetic_run

PRODUCTS = [
    (p.id, p.name, p.brand) for p in load_catalog(REPO / "planogram_db" / "model_store", verify_images=False).products
]


def _best(query: str) -> str:
    got = search_products(PRODUCTS, query)
    return got[0].product_id if got else ""


def test_typos_partial_words_case_and_ids() -> None:
    """Misspelt, partial, upper-case queries and bare ids find the intended product first."""
    name = {pid: n for pid, n, _ in PRODUCTS}
    assert name["p0000"] == "Kadriwen Classic Almond"
    assert _best("kadriwen almond") == "p0000"
    assert _best("KADRIWEN ALMOND") == "p0000"
    assert _best("kadriwn almnd") == "p0000"  # two typos
    assert _best("kadr classic cocoa") == "p0001"  # partial word
    assert _best("p0002") == "p0002"
    assert search_products(PRODUCTS, "zzzz qqqq xylophone") == []


@settings(max_examples=10)
@given(st.sampled_from(PRODUCTS), st.integers(0, 50))
def test_one_typo_in_a_full_name_still_finds_it(product: tuple[str, str, str], k: int) -> None:
    """Deleting one letter of a product's full name keeps that product at the top score."""
    pid, name, _ = product
    i = k % len(name)
    query = name[:i] + name[i + 1 :]
    got = search_products(PRODUCTS, query)
    assert got and got[0].score == max(g.score for g in got)
    assert pid in [g.product_id for g in got if g.score == got[0].score]
    assert match_score(name, name) == 1.0


def test_find_answers_place_and_drive(store0: dict[str, Any], tmp_path: Path, capsys: Any) -> None:
    """A recorded product is answered with its side, level, position and a free-space drive from the dock."""
    run = write_synthetic_run(store0["truth"], tmp_path / "r1", map_path=store0["map"], catalog_path=store0["catalog"])
    db = tmp_path / "s.db"
    assert main(["history", "add", str(run), "--db", str(db), "--store", "s"]) == 0
    target = store0["truth"]["products"][0]
    name = {pid: n for pid, n, _ in PRODUCTS}[target["product_id"]]
    out = tmp_path / "find.json"
    assert main(["find", name.lower()[:-1], "--db", str(db), "--store", "s", "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["matches"][0]["product_id"] == target["product_id"]
    places = [p for p in doc["places"] if p["product_id"] == target["product_id"]]
    assert any(p["side_id"] == target["side_id"] and p["level"] == target["level"]
               and abs(p["start_m"] - target["start_m"]) < 1e-6 for p in places)  # fmt: skip
    first = doc["places"][0]
    end = doc["drive"][-1]
    assert abs(end[0] - first["position"][0]) + abs(end[1] - first["position"][1]) < 1.5
    straight = ((doc["dock"][0] - end[0]) ** 2 + (doc["dock"][1] - end[1]) ** 2) ** 0.5
    assert doc["drive_m"] >= straight - 1e-6
    assert cv2.imread(str(tmp_path / "find.png")) is not None
