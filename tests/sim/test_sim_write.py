import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from retailmap.catalog import load_catalog
from retailmap.cli import main
from retailmap.documents.truth import read_truth, write_truth
from retailmap.maps import load_map
from retailmap.sim.params import preset
from retailmap.sim.store import generate_store
from retailmap.sim.write import write_committed_examples, write_store

REPO = Path(__file__).resolve().parents[2]


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    store = generate_store(preset("model"), 0)
    return store, write_store(store, tmp_path_factory.mktemp("store"))


def test_store_folder_contents(written):
    """write_store gives a loadable map equal to the store's grid, a loadable catalog and a readable truth."""
    store, paths = written
    grid = load_map(paths.map_yaml)
    np.testing.assert_array_equal(grid.data, store.grid.data)
    assert grid.frame == store.grid.frame
    cat = load_catalog(paths.catalog)
    assert len(cat.products) == len(store.catalog.catalog.products)
    doc = read_truth(paths.truth)
    assert doc["map"] == "map.yaml" and (paths.root / doc["map"]).is_file()
    assert (paths.root / doc["catalog"] / "products.csv").is_file()
    assert len(doc["products"]) == len(store.placements) and len(doc["sides"]) == len(store.faces)
    assert doc["shelf_levels"] == [[0.2, 0.45], [0.48, 0.73]] and doc["run"] is None
    assert doc["obstacle"]["size_m"] == pytest.approx(0.3048)
    known = {p.id for p in cat.products}
    assert all(q["product_id"] in known for q in doc["products"])


def test_same_seed_byte_identical_files(written, tmp_path):
    """Writing the same seed again reproduces every file byte for byte; another seed changes truth and catalog."""
    _, paths = written
    again = write_store(generate_store(preset("model"), 0), tmp_path / "a")
    assert _files(paths.root) == _files(again.root)
    other = write_store(generate_store(preset("model"), 5), tmp_path / "b")
    assert other.truth.read_bytes() != paths.truth.read_bytes()
    assert (other.catalog / "products.csv").read_bytes() != (paths.catalog / "products.csv").read_bytes()


def test_truth_round_trip_with_run(written, tmp_path):
    """A truth read back, given a run and written again, keeps everything else identical (the run writer's path)."""
    _, paths = written
    doc = read_truth(paths.truth)
    doc["run"] = {"trajectory": [[0.0, 1.0, 2.0, 0.5]]}
    out = write_truth(doc, tmp_path / "t.json")
    back = json.loads(out.read_text())
    assert back["run"] == doc["run"]
    back["run"] = None
    assert json.dumps(back, sort_keys=True) == json.dumps(read_truth(paths.truth), sort_keys=True)


def test_committed_example_matches_the_generator(tmp_path):
    """planogram_db/model_store and store_maps/model_store.* are what the generator makes (they cannot drift).

    Text and PGM files must be byte-identical; PNG templates pixel-identical (zlib builds may differ). To
    update after an intended change: python -c "from retailmap.sim.write import write_committed_examples as w; w('.')"
    """
    write_committed_examples(tmp_path)
    for sub in ("store_maps", "planogram_db/model_store"):
        fresh, committed = _files(tmp_path / sub), _files(REPO / sub)
        assert sorted(fresh) == sorted(committed), sub
        for name, data in fresh.items():
            if name.endswith(".png"):
                a = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
                b = cv2.imdecode(np.frombuffer(committed[name], np.uint8), cv2.IMREAD_UNCHANGED)
                np.testing.assert_array_equal(a, b, err_msg=f"{sub}/{name}")
            else:
                assert data == committed[name], f"{sub}/{name} drifted from the generator"
    total = sum(len(b) for b in _files(REPO / "planogram_db" / "model_store").values())
    assert total < 2_000_000


def test_cli_simulate(tmp_path, capsys):
    """`retailmap simulate --out DIR` writes the store and prints where; a bad --config exits 2."""
    assert main(["simulate", "--out", str(tmp_path / "s"), "--seed", "3", "--store-only"]) == 0
    out = capsys.readouterr().out
    assert "truth" in out and str(tmp_path / "s") in out
    assert read_truth(tmp_path / "s" / "truth.json")["seed"] == 3
    cfg = tmp_path / "c.toml"
    cfg.write_text("[store]\naisle_width_m = 1.0\n")
    assert main(["simulate", "--out", str(tmp_path / "x"), "--config", str(cfg)]) == 2
    assert "5 ft" in capsys.readouterr().err
    cfg.write_text("[store]\nobstacle = false\n")
    assert main(["simulate", "--out", str(tmp_path / "y"), "--config", str(cfg), "--store-only"]) == 0
    assert read_truth(tmp_path / "y" / "truth.json")["obstacle"] is None


def test_cli_pose_noise_setting(tmp_path):
    """--pose-noise picks the localization setting; a [localization] table overrides it; unknown keys refused."""
    import argparse

    import pytest

    from retailmap.cli.simulate_cmd import run_params
    from retailmap.errors import ConfigError
    from retailmap.sim.localization import pose_noise

    def ns(noise, config=None):
        return argparse.Namespace(pose_noise=noise, config=config, fps=4.0, no_bag=True)

    assert run_params(ns("typical")).robot.localization == pose_noise("typical")
    harsh = run_params(ns("harsh"))
    assert harsh.robot.localization == pose_noise("harsh") and harsh.pose_noise == "harsh"
    cfg = tmp_path / "n.toml"
    cfg.write_text("[localization]\njump_rate_hz = 0.0\n")
    custom = run_params(ns("harsh", cfg))
    assert custom.robot.localization == pose_noise("harsh", jump_rate_hz=0.0) and custom.pose_noise == "harsh+config"
    cfg.write_text("[localization]\nno_such_key = 1\n")
    with pytest.raises(ConfigError, match="no_such_key"):
        run_params(ns("harsh", cfg))
    with pytest.raises(SystemExit) as exc:  # argparse refuses an unknown choice
        main(["simulate", "--out", str(tmp_path / "z"), "--pose-noise", "awful"])
    assert exc.value.code == 2
