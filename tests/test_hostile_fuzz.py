"""Fuzzing every loader with hypothesis: whatever the bytes, a loader returns or raises its own InputError.

The property for each reader is the README's: bad input gives an :class:`~retailmap.errors.InputError` with a
one-line message naming the file, never another exception (a traceback in the CLI). Examples are small and few
per test so the suite stays fast; the structured strategies aim at the edges (non-finite numbers, booleans for
numbers, lists for mappings, aliases, byte-order marks, truncations).
"""

from __future__ import annotations

import math
import shutil
import string
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from retailmap.config import KNOWN_TABLES, check_value, load_toml, params_from_config
from retailmap.errors import ConfigError, InputError
from retailmap.inputs import image_size, load_json, load_yaml

FUZZ = settings(max_examples=25, suppress_health_check=[HealthCheck.function_scoped_fixture])

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
)
values = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=4), inner, max_size=3),
    max_leaves=6,
)


def _fresh(tmp_path: Path, name: str) -> Path:
    folder = tmp_path / "f"
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir()
    return folder / name


@FUZZ
@given(raw=st.binary(max_size=300))
def test_toml_bytes_load_or_config_error(tmp_path, raw):
    """Arbitrary bytes as a config file: tables come back, or a ConfigError naming the file."""
    path = _fresh(tmp_path, "c.toml")
    path.write_bytes(raw)
    try:
        doc = load_toml(path)
    except ConfigError as exc:
        assert str(path) in str(exc) and "\n" not in str(exc)
    else:
        assert set(doc) <= KNOWN_TABLES


@FUZZ
@given(
    table=st.sampled_from(["routing", "shelves", "recognition", "process", "segmentation", "store"]),
    key=st.sampled_from(
        [
            "time_limit_s",
            "lkh_runs",
            "offset_m",
            "robot_radius_m",
            "template_height_px",
            "workers",
            "scales",
            "camera_side",
            "section_width_m",
            "floor_width_m",
            "nonsense",
        ]
    ),
    value=values,
)
def test_any_config_value_gives_params_or_config_error(table, key, value):
    """Any value for any key of any table: valid params (finite numbers only) or a ConfigError."""
    from retailmap.cli.process_cmd import ProcessParams
    from retailmap.mapping.departments import SegmentationParams
    from retailmap.recognition.params import RecognitionParams
    from retailmap.routing.solvers.base import SolverParams
    from retailmap.shelves.params import ShelfParams
    from retailmap.sim.params import StoreParams

    cls = {
        "routing": SolverParams,
        "shelves": ShelfParams,
        "recognition": RecognitionParams,
        "process": ProcessParams,
        "segmentation": SegmentationParams,
        "store": StoreParams,
    }[table]
    try:
        params = params_from_config(cls, {table: {key: value}}, table)
    except ConfigError as exc:
        assert "\n" not in str(exc)
        return
    for name in getattr(params, "__dataclass_fields__", {}):
        v = getattr(params, name)
        if isinstance(v, float):
            assert math.isfinite(v), name


@given(value=scalars)
def test_check_value_float_int_bool(value):
    """A float field takes finite numbers only, an int field integers only, a bool field booleans only."""
    for hint, ok in (
        (float, isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)),
        (int, isinstance(value, int) and not isinstance(value, bool)),
        (bool, isinstance(value, bool)),
    ):
        try:
            check_value(hint, value, "k")
            accepted = True
        except ConfigError:
            accepted = False
        assert accepted == ok, (hint, value)


@FUZZ
@given(text=st.text(alphabet=string.printable + "&*!\ufeff", max_size=200))
def test_yaml_text_loads_or_input_error(tmp_path, text):
    """Arbitrary text (anchors, aliases, tags) as YAML: a document without aliases, or an InputError."""
    path = _fresh(tmp_path, "d.yaml")
    path.write_text(text, encoding="utf-8")
    try:
        load_yaml(path)
    except InputError as exc:
        assert str(path) in str(exc)


def test_alias_bomb_refused_fast(tmp_path):
    """The billion-laughs document is refused at its first alias, whatever it would expand to."""
    lines = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for i in range(1, 9):
        lines.append(f"{chr(97 + i)}: &{chr(97 + i)} [{', '.join(['*' + chr(96 + i)] * 9)}]")
    path = tmp_path / "bomb.yaml"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="alias"):
        load_yaml(path)


@FUZZ
@given(raw=st.binary(max_size=200))
def test_json_bytes_load_or_input_error(tmp_path, raw):
    """Arbitrary bytes as JSON: a document, or an InputError (NaN / Infinity refused too)."""
    path = _fresh(tmp_path, "d.json")
    path.write_bytes(raw)
    try:
        load_json(path)
    except InputError as exc:
        assert str(path) in str(exc)


@FUZZ
@given(
    prefix=st.sampled_from([b"\x89PNG\r\n\x1a\n", b"P5", b"P2", b"\xff\xd8", b"BM", b""]), rest=st.binary(max_size=64)
)
def test_image_header_parser_never_raises(tmp_path, prefix, rest):
    """Image headers of any bytes: a (width, height) pair of ints or None, never an exception."""
    path = _fresh(tmp_path, "i.img")
    path.write_bytes(prefix + rest)
    size = image_size(path)
    assert size is None or (isinstance(size[0], int) and isinstance(size[1], int))


@FUZZ
@given(
    resolution=st.one_of(st.floats(), st.text(max_size=5), st.booleans()),
    origin=st.one_of(st.lists(st.floats(), max_size=4), st.text(max_size=3), st.none()),
    negate=st.one_of(st.integers(-2, 3), st.floats(), st.text(max_size=2)),
)
def test_map_yaml_fields_load_or_map_error(tmp_path, resolution, origin, negate):
    """A map YAML with any resolution / origin / negate: a grid within the stated bounds, or a MapFormatError."""
    import yaml

    from retailmap.errors import MapFormatError
    from retailmap.maps import MAX_RESOLUTION_M, MIN_RESOLUTION_M, load_map

    folder = _fresh(tmp_path, "m.yaml").parent
    (folder / "m.pgm").write_bytes(b"P5\n8 6\n255\n" + bytes([254]) * 48)
    doc = {
        "image": "m.pgm",
        "resolution": resolution,
        "origin": origin,
        "negate": negate,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    (folder / "m.yaml").write_text(yaml.safe_dump(doc), encoding="utf-8")
    try:
        grid = load_map(folder / "m.yaml")
    except MapFormatError as exc:
        assert "m.yaml" in str(exc) or "m.pgm" in str(exc)
    else:
        assert MIN_RESOLUTION_M <= grid.resolution <= MAX_RESOLUTION_M and grid.data.shape == (6, 8)


@FUZZ
@given(
    cell=st.sampled_from(["inf", "-inf", "nan", "1e400", "0", "-1", "abc", "", "1e-3", "0.2", "6"]),
    pid=st.sampled_from(["p1", "../x", "/abs", "a/b", "a\\b", ".hidden", "..", "ok-id", "c:x"]),
    bom=st.booleans(),
)
def test_catalog_rows_load_or_catalog_error(tmp_path, cell, pid, bom):
    """A products.csv row of any size or id: a product of finite size in (0, 5] m with a plain id, or a CatalogError."""
    from retailmap.catalog import load_catalog
    from retailmap.errors import CatalogError

    root = _fresh(tmp_path, "cat").parent / "cat"
    root.mkdir()
    (root / "departments.csv").write_text("id,name,colour\nd1,Dairy,#102030\n", encoding="utf-8")
    text = f"id,name,brand,width_m,height_m,departments\n{pid},Milk,Arla,{cell},0.2,d1\n"
    (root / "products.csv").write_bytes((b"\xef\xbb\xbf" if bom else b"") + text.encode())
    safe = pid.replace("/", "_").replace("\\", "_").replace(":", "_").lstrip(".") or "x"
    (root / "templates" / safe).mkdir(parents=True)
    import cv2

    cv2.imwrite(str(root / "templates" / safe / "t.png"), np.full((20, 10, 3), 90, np.uint8))
    try:
        cat = load_catalog(root)
    except CatalogError as exc:
        assert "products.csv" in str(exc) or "templates" in str(exc)
    else:
        p = cat.products[0]
        assert p.id == safe and 0 < p.width_m <= 5 and math.isfinite(p.width_m)


@FUZZ
@given(
    rows=st.lists(
        st.lists(
            st.sampled_from(["0", "1.5", "nan", "inf", "-1", "x", "", "1e308", "\ufeff2"]), min_size=1, max_size=5
        ),
        max_size=4,
    ),
    bom=st.booleans(),
)
def test_poses_csv_reads_or_upload_error(tmp_path, rows, bom):
    """poses.csv with any cells: a finite (N, 4) table or an UploadError naming the file."""
    from retailmap.errors import UploadError
    from retailmap.upload.bundle import POSES_HEADER, _read_csv

    path = _fresh(tmp_path, "poses.csv")
    text = POSES_HEADER + "\n" + "".join(",".join(r) + "\n" for r in rows)
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + text.encode("utf-8"))
    try:
        data = _read_csv(path, POSES_HEADER)
    except UploadError as exc:
        assert "poses.csv" in str(exc)
    else:
        assert data.shape[1] == 4 and np.isfinite(data).all()


@FUZZ
@given(cut=st.floats(0.0, 1.0), mount=st.lists(st.floats(allow_nan=True), min_size=0, max_size=6))
def test_scans_npz_reads_or_upload_error(tmp_path, cut, mount):
    """scans.npz truncated anywhere, or with a laser_mount of any length: scans, or an UploadError."""
    from retailmap.errors import UploadError
    from retailmap.upload.bundle import _read_scans

    path = _fresh(tmp_path, "scans.npz")
    np.savez(
        path,
        timestamps=np.arange(3.0),
        angles=np.linspace(-1, 1, 5),
        ranges=np.ones((3, 5), np.float32),
        range_min=0.05,
        range_max=20.0,
        laser_mount=np.asarray(mount, float),
    )
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * cut)] if cut < 1 else data)
    try:
        scans = _read_scans(path)
    except UploadError as exc:
        assert "scans.npz" in str(exc)
    else:
        assert len(mount) == 3 and all(math.isfinite(v) for v in mount) and len(scans) == 3


@FUZZ
@given(doc=values)
def test_camera_yaml_any_document(tmp_path, doc):
    """Any YAML document as camera.yaml: a camera, or an UploadError naming the file."""
    import yaml

    from retailmap.errors import UploadError
    from retailmap.upload.camera_io import load_camera_yaml

    path = _fresh(tmp_path, "camera.yaml")
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    with pytest.raises(UploadError, match=r"camera\.yaml"):
        load_camera_yaml(path)


@FUZZ
@given(doc=values)
def test_truth_document_any_shape(tmp_path, doc):
    """Any JSON value where a truth side belongs: the shape check names the file, or it fits."""
    from retailmap.documents.schema import TRUTH, check_doc
    from retailmap.errors import TruthError

    try:
        check_doc({"sides": [doc]}, TRUTH, "truth.json", error=TruthError)
    except TruthError as exc:
        assert str(exc).startswith("truth.json: ") and "sides[0]" in str(exc)
