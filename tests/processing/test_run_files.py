import csv
from pathlib import Path

import numpy as np
import pytest

from retailmap.catalog import Catalog, Department, Product
from retailmap.mapping.records import DepartmentSpan, SoftObject
from retailmap.processing.run_files import (
    StagedDir,
    departments_dict,
    virtual_map_dict,
    write_departments_csv,
    write_poses_csv,
)
from retailmap.shelves.records import ShelfSide
from retailmap.upload.records import PoseTrack


def _cat():
    return Catalog(
        Path("."),
        (Department("a", "Aisle A", "#ff0000"),),
        (Product("p", "p", "", 0.2, 0.2, ("a",)), Product("q", "q", "", 0.2, 0.2, ("a",))),
    )


def _side():
    z = np.zeros(2)
    return ShelfSide(4, 1, 0, z, np.array([2.0, 0.0]), np.array([0.0, 0.6]), np.array([2.0, 0.6]), 0.6)


def test_departments_doc_and_csv(tmp_path):
    """Spans land under their side with names and lengths; the CSV has one row per span; totals add up."""
    spans = [DepartmentSpan(4, 1, "a", 0.0, 1.5)]
    doc = departments_dict(spans, [_side()], _cat())
    assert doc["sides"][0]["departments"][0]["department_name"] == "Aisle A"
    assert doc["totals"]["a"]["length_m"] == 1.5
    write_departments_csv(tmp_path / "d.csv", doc)
    rows = list(csv.DictReader((tmp_path / "d.csv").read_text().splitlines()))
    assert rows == [
        {
            "side_id": "4",
            "shelf_id": "1",
            "department_id": "a",
            "department_name": "Aisle A",
            "start_m": "0.0",
            "end_m": "1.5",
            "length_m": "1.5",
        }
    ]


def test_unfilmed_stretches_in_doc_and_csv(tmp_path):
    """Unfilmed stretches are listed per side, totalled, and are CSV rows 'not filmed' in order along the side."""
    spans = [DepartmentSpan(4, 1, "a", 0.0, 1.2)]
    doc = departments_dict(spans, [_side()], _cat(), filmed_fraction={4: 0.6}, not_filmed={4: [(1.2, 2.0)]})
    side = doc["sides"][0]
    assert side["filmed_fraction"] == 0.6 and side["not_filmed"] == [{"start_m": 1.2, "end_m": 2.0, "length_m": 0.8}]
    assert doc["not_filmed_m"] == 0.8 and doc["totals"]["a"]["length_m"] == 1.2
    write_departments_csv(tmp_path / "d.csv", doc)
    rows = list(csv.DictReader((tmp_path / "d.csv").read_text().splitlines()))
    assert [(r["department_id"], r["department_name"], r["start_m"]) for r in rows] == [
        ("a", "Aisle A", "0.0"),
        ("not_filmed", "not filmed", "1.2"),
    ]


def test_poses_csv_round_trip(tmp_path):
    """poses.csv holds the track in the bundle's layout (header timestamp,x,y,yaw), to the written precision."""
    track = PoseTrack(np.array([0.0, 0.1, 0.25]), np.array([[1.0, 2.0, 0.1], [1.1, 2.0, 0.2], [1.2, 2.1, -3.0]]))
    write_poses_csv(tmp_path / "poses.csv", track)
    text = (tmp_path / "poses.csv").read_text().splitlines()
    assert text[0] == "timestamp,x,y,yaw" and len(text) == 4
    back = np.loadtxt(tmp_path / "poses.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(back[:, 0], track.stamps, atol=1e-9)
    np.testing.assert_allclose(back[:, 1:], track.poses, atol=1e-6)


def test_virtual_map_doc_labels():
    """Objects are written with their most likely product id and their extent."""
    o = SoftObject(0, 4, 1.0, 0.1, 1, np.array([1.0, 0.6]), np.array([0.25, 0.75]), 3)
    doc = virtual_map_dict([o], _cat())
    assert doc["objects"][0]["label"] == "q" and doc["objects"][0]["start_m"] == 0.9
    assert doc["objects"][0]["probs"] == {"q": 0.75, "p": 0.25}


def test_staged_dir_keeps_old_run_on_failure(tmp_path):
    """A failing run leaves the previous RUN_DIR untouched; a successful one replaces it."""
    target = tmp_path / "run"
    with StagedDir(target) as d:
        (d / "a.txt").write_text("one")
    with pytest.raises(RuntimeError), StagedDir(target) as d:
        (d / "a.txt").write_text("half")
        raise RuntimeError("boom")
    assert (target / "a.txt").read_text() == "one"
    assert [p.name for p in tmp_path.iterdir()] == ["run"]
    with StagedDir(target) as d:
        (d / "b.txt").write_text("two")
    assert sorted(p.name for p in target.iterdir()) == ["b.txt"]
