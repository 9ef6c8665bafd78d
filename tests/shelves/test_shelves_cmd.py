from __future__ import annotations

import json
import re

from retailmap.cli import main
from retailmap.maps import save_map

from .plans import drawn_plan, grid_of, room


def test_shelves_command_writes_geojson_and_image(tmp_path, capsys):
    """`retailmap shelves` writes the GeoJSON and the PNG and prints the counts."""
    y = save_map(drawn_plan(), tmp_path / "plan.yaml")
    out, img = tmp_path / "s.geojson", tmp_path / "s.png"
    assert main(["shelves", str(y), "--out", str(out), "--image", str(img), "--offset", "0.5"]) == 0
    text = capsys.readouterr().out
    found = re.search(r"4 shelves \(2 against walls; walls (\d\.\d\d) m thick\), 0 fixtures", text)
    assert found and abs(float(found.group(1)) - 0.2) <= 0.05  # the plan's walls, within a cell
    doc = json.loads(out.read_text())
    kinds = [f["properties"]["kind"] for f in doc["features"]]
    assert kinds.count("shelf") == 2 and kinds.count("wall_shelf") == 2 and kinds.count("side") >= 12
    assert all(f["properties"]["reason"] for f in doc["features"] if f["properties"]["kind"] != "side")
    assert all(f["properties"]["offset_m"] == 0.5 for f in doc["features"] if f["properties"]["kind"] == "side")
    assert img.stat().st_size > 0


def test_shelves_command_config_and_errors(tmp_path, capsys):
    """A TOML [shelves] table is applied; no shelves and bad config give one-line errors."""
    y = save_map(grid_of(room(5.0, 5.0, 0.2)), tmp_path / "empty.yaml")
    assert main(["shelves", str(y), "--out", str(tmp_path / "e.geojson")]) == 1
    err = capsys.readouterr().err.strip()
    assert "no shelves" in err and "\n" not in err
    cfg = tmp_path / "c.toml"
    cfg.write_text("[shelves]\nofset_m = 1.0\n")
    y2 = save_map(drawn_plan(), tmp_path / "plan.yaml")
    assert main(["shelves", str(y2), "--out", str(tmp_path / "p.geojson"), "--config", str(cfg)]) == 2
    assert "unknown key(s) ofset_m" in capsys.readouterr().err
