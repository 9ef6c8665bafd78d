"""A catalogue of hostile and careless inputs to every command, each with the exit code the README promises.

Each :class:`Case` builds its bad input inside a scratch folder from a :class:`World` (a valid map, catalog,
upload, truth and RUN_DIR) and returns the command line. The test suite runs them in-process
(``tests/test_hostile_cli.py``); ``benchmarks/bench_hostile.py`` runs every one through the real CLI in a
subprocess under a memory limit and tallies the failures by class.

Promise per case: the exit code (2 bad input, 1 job not done, 0 done), at most one line on standard error
that is not a traceback, and the ``guarded`` paths (inputs, an earlier RUN_DIR) unchanged byte for byte.
"""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import struct
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
MODEL_MAP = REPO / "store_maps" / "model_store.yaml"
MODEL_CATALOG = REPO / "planogram_db" / "model_store"

DATA_LOSS, INTERRUPTION, BOUNDS, SILENT, TRACEBACK, MESSAGES = (
    "data loss",
    "interruption",
    "memory and time bounds",
    "silent wrong results",
    "tracebacks",
    "messages",
)
CLASSES = (DATA_LOSS, INTERRUPTION, BOUNDS, SILENT, TRACEBACK, MESSAGES)


@dataclass(frozen=True)
class World:
    """Valid inputs the cases start from (never modified: cases copy what they corrupt)."""

    map: Path
    catalog: Path
    bundle: Path
    bag: Path | None
    truth: Path
    run_dir: Path | None = None
    """A RUN_DIR processed from ``bundle`` (for evaluate and the "previous RUN_DIR kept" cases)."""


@dataclass(frozen=True)
class Case:
    """One hostile input: ``build(world, scratch)`` returns the command line (without ``retailmap``)."""

    name: str
    klass: str
    build: Callable[[World, Path], list[str]]
    code: int = 2
    guarded: tuple[str, ...] = ()
    """Paths relative to the scratch folder that must be unchanged after the command."""
    needs_run: bool = False
    """Processes frames (needs a library build and a real upload): slower."""
    stderr_has: str = ""
    """A fragment the error line must contain (the file or the key it names)."""
    also_ok: tuple[int, ...] = ()
    """Other acceptable exit codes (a damaged video may still decode)."""


# ---------------------------------------------------------------------------------------------- helpers


def tree_digest(path: Path) -> str:
    """A digest of a file or folder tree (names, modes and bytes): equal before and after means untouched."""
    h = hashlib.sha256()
    if not path.exists():
        return "missing"
    items = [path] if path.is_file() else sorted(p for p in path.rglob("*"))
    for p in items:
        h.update(str(p.relative_to(path.parent)).encode())
        if p.is_file():
            h.update(p.read_bytes())
    return h.hexdigest()


def small_catalog(dest: Path, n: int = 2) -> Path:
    """The first ``n`` products of the model store catalog, copied to ``dest``."""
    dest.mkdir(parents=True, exist_ok=True)
    lines = (MODEL_CATALOG / "products.csv").read_text(encoding="utf-8").splitlines()
    (dest / "products.csv").write_text("\n".join(lines[: n + 1]) + "\n", encoding="utf-8")
    shutil.copy(MODEL_CATALOG / "departments.csv", dest / "departments.csv")
    for line in lines[1 : n + 1]:
        pid = line.split(",")[0]
        shutil.copytree(MODEL_CATALOG / "templates" / pid, dest / "templates" / pid)
    return dest


def copy_bundle(world: World, scratch: Path, name: str = "upload") -> Path:
    """A copy of the world's bundle folder to corrupt."""
    return Path(shutil.copytree(world.bundle, scratch / name))


def png_header(width: int, height: int) -> bytes:
    """A tiny valid PNG of ``width x height`` flat white grey pixels (zlib compresses it to a few kB)."""
    raw = zlib.compress(b"".join(b"\x00" + b"\xff" * width for _ in range(height)), 9)

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", raw) + chunk(b"IEND", b"")


def write_map(scratch: Path, yaml_text: str, image: bytes | None = None, image_name: str = "m.pgm") -> Path:
    """A map YAML (and optionally its image bytes) in ``scratch``."""
    if image is not None:
        (scratch / image_name).write_bytes(image)
    path = scratch / "m.yaml"
    path.write_text(yaml_text, encoding="utf-8")
    return path


def map_yaml(image: str = "m.pgm", resolution: str = "0.05") -> str:
    return (
        f"image: {image}\nresolution: {resolution}\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )


def small_pgm(width: int = 20, height: int = 20) -> bytes:
    return f"P5\n{width} {height}\n255\n".encode() + bytes([254]) * (width * height)


def write_toml(scratch: Path, text: str, raw: bytes | None = None) -> Path:
    path = scratch / "c.toml"
    if raw is not None:
        path.write_bytes(raw)
    else:
        path.write_text(text, encoding="utf-8")
    return path


def process_argv(world: World, upload: Path | str, out: Path | str, *extra: str) -> list[str]:
    return ["process", str(upload), "--map", str(world.map), "--catalog", str(world.catalog), "--out", str(out), *extra]


def previous_run(world: World, scratch: Path) -> Path:
    """A copy of the world's RUN_DIR in ``scratch/run`` (the result a failed job must not replace)."""
    assert world.run_dir is not None
    return Path(shutil.copytree(world.run_dir, scratch / "run"))


def _rewrite_poses(upload: Path, dx: float = 0.0, dt: float = 0.0) -> None:
    lines = (upload / "poses.csv").read_text(encoding="utf-8").splitlines()
    out = [lines[0]]
    for line in lines[1:]:
        t, x, y, yaw = (float(v) for v in line.split(","))
        out.append(f"{t + dt:.9f},{x + dx:.6f},{y:.6f},{yaw:.6f}")
    (upload / "poses.csv").write_text("\n".join(out) + "\n", encoding="utf-8")


def _rewrite_scans(upload: Path, **changes: object) -> None:
    with np.load(upload / "scans.npz") as z:
        arrays = {k: z[k] for k in z.files}
    for key, value in changes.items():
        arrays[key] = value(arrays[key]) if callable(value) else np.asarray(value)
    np.savez(upload / "scans.npz", **arrays)


# ---------------------------------------------------------------------------------------------- data loss


def _poses_miss_map(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    _rewrite_poses(up, dx=1000.0)
    previous_run(w, s)
    return process_argv(w, up, s / "run", "--workers", "1")


def _no_frame_covered(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    _rewrite_poses(up, dt=1e5)
    previous_run(w, s)
    return process_argv(w, up, s / "run", "--workers", "1")


def _all_nan_scans(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    _rewrite_scans(up, ranges=lambda r: np.full_like(r, np.nan))
    previous_run(w, s)
    return process_argv(w, up, s / "run", "--workers", "1")


def _out_is_upload(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    return process_argv(w, up, up)


def _out_contains_upload(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s / "box")
    return process_argv(w, up, s / "box")


def _out_is_file(w: World, s: Path) -> list[str]:
    (s / "notes.txt").write_text("keep me\n", encoding="utf-8")
    return process_argv(w, w.bundle, s / "notes.txt")


def _out_dot(w: World, s: Path) -> list[str]:
    return process_argv(w, w.bundle, ".")


def _out_foreign_folder(w: World, s: Path) -> list[str]:
    (s / "docs").mkdir()
    (s / "docs" / "thesis.tex").write_text("years of work\n", encoding="utf-8")
    return process_argv(w, w.bundle, s / "docs")


def _out_trailing_dotdot(w: World, s: Path) -> list[str]:
    (s / "a").mkdir()
    return process_argv(w, w.bundle, f"{s / 'a'}/..")


# ---------------------------------------------------------------------------------------------- bounds


def _pgm_claims_huge(w: World, s: Path) -> list[str]:
    return ["map-info", str(write_map(s, map_yaml(), b"P5\n100000 100000\n255\n" + bytes(1000)))]


def _alias_bomb(w: World, s: Path) -> list[str]:
    lines = ['a: &a ["x","x","x","x","x","x","x","x","x"]']
    for i in range(1, 10):
        prev = chr(ord("a") + i - 1)
        cur = chr(ord("a") + i)
        lines.append(f"{cur}: &{cur} [{', '.join(['*' + prev] * 9)}]")
    text = map_yaml() + "\n".join(lines) + "\n"
    return ["map-info", str(write_map(s, text, small_pgm()))]


def _resolution_tiny(w: World, s: Path) -> list[str]:
    return ["shelves", str(write_map(s, map_yaml(resolution="1e-9"), small_pgm())), "--out", str(s / "x.geojson")]


def _huge_flat_template(w: World, s: Path) -> list[str]:
    cat = small_catalog(s / "cat", 1)
    pid = next((cat / "templates").iterdir())
    for f in pid.iterdir():
        f.unlink()
    (pid / "flat.png").write_bytes(png_header(12000, 12000))
    return ["catalog", "build", str(cat), "--cache", str(s / "cache")]


def _template_height_huge(w: World, s: Path) -> list[str]:
    cfg = write_toml(s, "[recognition]\ntemplate_height_px = 100000\n")
    return ["catalog", "build", str(small_catalog(s / "cat", 1)), "--config", str(cfg), "--cache", str(s / "cache")]


def _atsp_huge_dimension(w: World, s: Path) -> list[str]:
    path = s / "huge.atsp"
    path.write_text(
        "NAME: huge\nTYPE: ATSP\nDIMENSION: 1000000000\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n"
        "EDGE_WEIGHT_SECTION\n0 1\n",
        encoding="utf-8",
    )
    return ["atsp", str(path)]


def _atsp_1e30(w: World, s: Path) -> list[str]:
    path = s / "big.atsp"
    path.write_text(
        "NAME: big\nTYPE: ATSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n"
        "EDGE_WEIGHT_SECTION\n0 1e30 1e30\n1e30 0 1e30\n1e30 1e30 0\n",
        encoding="utf-8",
    )
    return ["atsp", str(path)]


def _camera_huge(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    text = (up / "camera.yaml").read_text(encoding="utf-8")
    text = "\n".join("image_width: 1000000" if ln.startswith("image_width:") else ln for ln in text.splitlines())
    (up / "camera.yaml").write_text(text + "\n", encoding="utf-8")
    return ["upload-info", str(up)]


def _shelf_radius_huge(w: World, s: Path) -> list[str]:
    cfg = write_toml(s, "[shelves]\nrobot_radius_m = 1e6\n")
    return ["plan", str(w.map), "--out", str(s / "r.json"), "--config", str(cfg)]


# ---------------------------------------------------------------------------------------------- silent wrong results


def _start_nan(w: World, s: Path) -> list[str]:
    return ["plan", str(w.map), "--out", str(s / "route.json"), "--start", "1", "2", "nan"]


def _store_width_inf(w: World, s: Path) -> list[str]:
    cfg = write_toml(s, "[store]\nfloor_width_m = inf\n")
    return ["simulate", "--out", str(s / "sim"), "--store-only", "--config", str(cfg)]


def _time_limit_true(w: World, s: Path) -> list[str]:
    cfg = write_toml(s, "[routing]\ntime_limit_s = true\n")
    return ["plan", str(w.map), "--out", str(s / "route.json"), "--config", str(cfg)]


def _lkh_runs_fraction(w: World, s: Path) -> list[str]:
    cfg = write_toml(s, "[routing]\nlkh_runs = 1.5\n")
    return ["plan", str(w.map), "--out", str(s / "route.json"), "--config", str(cfg)]


def _misspelt_table(w: World, s: Path) -> list[str]:
    cfg = write_toml(s, "[routng]\ntime_limit_s = 5\n")
    return ["plan", str(w.map), "--out", str(s / "route.json"), "--config", str(cfg)]


def _product_id_traversal(w: World, s: Path) -> list[str]:
    cat = small_catalog(s / "cat", 1)
    text = (cat / "products.csv").read_text(encoding="utf-8").splitlines()
    first = text[1].split(",")
    (s / "outside" / "x").mkdir(parents=True)
    shutil.copy(next((cat / "templates" / first[0]).iterdir()), s / "outside" / "x" / "t.png")
    first[0] = "../../outside/x"
    (cat / "products.csv").write_text(text[0] + "\n" + ",".join(first) + "\n", encoding="utf-8")
    return ["catalog", "build", str(cat), "--cache", str(s / "cache")]


def _product_id_absolute(w: World, s: Path) -> list[str]:
    cat = small_catalog(s / "cat", 1)
    text = (cat / "products.csv").read_text(encoding="utf-8").splitlines()
    first = text[1].split(",")
    first[0] = str(next((cat / "templates").iterdir()))
    (cat / "products.csv").write_text(text[0] + "\n" + ",".join(first) + "\n", encoding="utf-8")
    return ["catalog", "build", str(cat), "--cache", str(s / "cache")]


def _product_size_inf(w: World, s: Path) -> list[str]:
    cat = small_catalog(s / "cat", 1)
    text = (cat / "products.csv").read_text(encoding="utf-8").splitlines()
    first = text[1].split(",")
    first[3] = "inf"
    (cat / "products.csv").write_text(text[0] + "\n" + ",".join(first) + "\n", encoding="utf-8")
    return ["catalog", "build", str(cat), "--cache", str(s / "cache")]


def _poses_csv_nan(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    lines = (up / "poses.csv").read_text(encoding="utf-8").splitlines()
    lines[3] = ",".join([*lines[3].split(",")[:3], "nan"])
    (up / "poses.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return ["upload-info", str(up)]


def _offset_nan(w: World, s: Path) -> list[str]:
    return ["shelves", str(w.map), "--out", str(s / "s.geojson"), "--offset", "nan"]


# ---------------------------------------------------------------------------------------------- tracebacks


def _npz_zero(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    (up / "scans.npz").write_bytes(b"")
    return ["upload-info", str(up)]


def _npz_truncated(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    data = (up / "scans.npz").read_bytes()
    (up / "scans.npz").write_bytes(data[: len(data) // 2])
    return ["upload-info", str(up)]


def _camera_not_utf8(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    (up / "camera.yaml").write_bytes(b"image_width: 640\ncamera_name: \xff\xfe\x00side\n")
    return ["upload-info", str(up)]


def _bundle_json_not_utf8(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    (up / "bundle.json").write_bytes(b'{"robot": "\xff\xfe"}')
    return ["upload-info", str(up)]


def _bundle_json_list(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    (up / "bundle.json").write_text("[1, 2, 3]\n", encoding="utf-8")
    return ["upload-info", str(up)]


def _bag_metadata_not_utf8(w: World, s: Path) -> list[str]:
    assert w.bag is not None
    bag = Path(shutil.copytree(w.bag, s / "bag"))
    meta = bag / "metadata.yaml"
    meta.write_bytes(meta.read_bytes().replace(b"rosbag2_bagfile_information", b"rosbag2_\xff\xfe_information", 1))
    return ["upload-info", str(bag)]


def _config_not_utf8(w: World, s: Path) -> list[str]:
    cfg = write_toml(s, "", raw=b"[routing]\n# \xff\xfe\ntime_limit_s = 5\n")
    return ["plan", str(w.map), "--out", str(s / "route.json"), "--config", str(cfg)]


def _laser_mount_5(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    _rewrite_scans(up, laser_mount=[0.1, 0.0, 0.0, 0.0, 0.0])
    return ["upload-info", str(up)]


def _camera_mount_list(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    lines = (up / "camera.yaml").read_text(encoding="utf-8").splitlines()
    keep = [ln for ln in lines if not ln.startswith(("mount", "  "))]
    (up / "camera.yaml").write_text("\n".join(keep) + "\nmount: [0, 0, 0.46, 0, 0, -1.57]\n", encoding="utf-8")
    return ["upload-info", str(up)]


def _map_yaml_list(w: World, s: Path) -> list[str]:
    return ["map-info", str(write_map(s, "- image: m.pgm\n- resolution: 0.05\n", small_pgm()))]


def _config_table_is_list(w: World, s: Path) -> list[str]:
    cfg = write_toml(s, "routing = [1, 2]\n")
    return ["plan", str(w.map), "--out", str(s / "route.json"), "--config", str(cfg)]


def _workers_fraction(w: World, s: Path) -> list[str]:
    cfg = write_toml(s, "[process]\nworkers = 2.5\n")
    return process_argv(w, w.bundle, s / "run", "--config", str(cfg))


def _truth_wrong_shape(w: World, s: Path) -> list[str]:
    doc = json.loads(w.truth.read_text(encoding="utf-8"))
    doc["sides"] = {"not": "a list"}
    (s / "truth.json").write_text(json.dumps(doc), encoding="utf-8")
    assert w.run_dir is not None
    return ["evaluate", str(w.run_dir), "--truth", str(s / "truth.json")]


def _truth_departments_wrong(w: World, s: Path) -> list[str]:
    doc = json.loads(w.truth.read_text(encoding="utf-8"))
    doc["sides"][0]["departments"] = [{"department_id": 5, "start_m": "a"}]
    (s / "truth.json").write_text(json.dumps(doc), encoding="utf-8")
    assert w.run_dir is not None
    return ["evaluate", str(w.run_dir), "--truth", str(s / "truth.json")]


def _virtual_map_wrong_shape(w: World, s: Path) -> list[str]:
    run = previous_run(w, s)
    (run / "virtual_map.json").write_text('{"objects": {"a": 1}}\n', encoding="utf-8")
    return ["evaluate", str(run), "--truth", str(w.truth)]


def _json_out_is_dir(w: World, s: Path) -> list[str]:
    (s / "outdir").mkdir()
    assert w.run_dir is not None
    return ["evaluate", str(w.run_dir), "--truth", str(w.truth), "--json", str(s / "outdir")]


def _json_out_unwritable(w: World, s: Path) -> list[str]:
    (s / "afile").write_text("x", encoding="utf-8")
    assert w.run_dir is not None
    return ["evaluate", str(w.run_dir), "--truth", str(w.truth), "--json", str(s / "afile" / "m.json")]


def _plan_out_is_dir(w: World, s: Path) -> list[str]:
    (s / "outdir").mkdir()
    return ["plan", str(w.map), "--out", str(s / "outdir")]


def _config_is_dir(w: World, s: Path) -> list[str]:
    return ["plan", str(w.map), "--out", str(s / "route.json"), "--config", str(s)]


def _seed_negative(w: World, s: Path) -> list[str]:
    return ["plan", str(w.map), "--out", str(s / "route.json"), "--seed", "-1"]


def _ppm_nan(w: World, s: Path) -> list[str]:
    return ["catalog", "build", str(w.catalog), "--pixels-per-metre", "nan"]


def _truncated_cache(w: World, s: Path) -> list[str]:
    from retailmap.cli import main

    cat = small_catalog(s / "cat", 2)
    cache = s / "cache"
    if main(["catalog", "build", str(cat), "--cache", str(cache)]) != 0:
        raise RuntimeError("could not build the library to truncate")
    for f in cache.glob("library-*.npz"):
        f.write_bytes(f.read_bytes()[:1000])
    return ["catalog", "build", str(cat), "--cache", str(cache)]


def _recognize_not_image(w: World, s: Path) -> list[str]:
    (s / "photo.png").write_text("not an image", encoding="utf-8")
    cat = small_catalog(s / "cat", 1)
    return ["recognize", "--catalog", str(cat), str(s / "photo.png"), "--cache", str(s / "cache")]


def _recognize_missing(w: World, s: Path) -> list[str]:
    return ["recognize", "--catalog", str(w.catalog), str(s / "nope.png"), "--cache", str(s / "cache")]


def _csv_not_utf8(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    (up / "frames.csv").write_bytes(b"index,stamp\n0,\xff\xfe\n")
    return ["upload-info", str(up)]


def _products_not_utf8(w: World, s: Path) -> list[str]:
    cat = small_catalog(s / "cat", 1)
    (cat / "products.csv").write_bytes((cat / "products.csv").read_bytes() + b"\xff\xfe,x,y,1,1,d\n")
    return ["catalog", "build", str(cat), "--cache", str(s / "cache")]


def _evaluate_missing_run(w: World, s: Path) -> list[str]:
    (s / "empty").mkdir()
    return ["evaluate", str(s / "empty"), "--truth", str(w.truth)]


# ---------------------------------------------------------------------------------------------- messages


def _damaged_video(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    video = next(p for p in up.iterdir() if p.name.startswith("video"))
    data = bytearray(video.read_bytes())
    rng = np.random.default_rng(0)
    for i in rng.integers(len(data) // 10, len(data), 400):  # flip bytes in the coded frames
        data[int(i)] ^= 0xFF
    video.write_bytes(bytes(data))
    return ["upload-info", str(up), "--decode"]


def _type_error_names_key(w: World, s: Path) -> list[str]:
    cfg = write_toml(s, '[shelves]\noffset_m = "far"\n')
    return ["shelves", str(w.map), "--out", str(s / "s.geojson"), "--config", str(cfg)]


def _bom_products_csv(w: World, s: Path) -> list[str]:
    cat = small_catalog(s / "cat", 2)
    for name in ("products.csv", "departments.csv"):
        (cat / name).write_bytes(b"\xef\xbb\xbf" + (cat / name).read_bytes())
    return ["catalog", "build", str(cat), "--cache", str(s / "cache")]


def _bom_poses_csv(w: World, s: Path) -> list[str]:
    up = copy_bundle(w, s)
    (up / "poses.csv").write_bytes(b"\xef\xbb\xbf" + (up / "poses.csv").read_bytes())
    return ["upload-info", str(up)]


CASES: tuple[Case, ...] = (
    Case("poses 1 km off the map", DATA_LOSS, _poses_miss_map, 1, ("run",), needs_run=True),
    Case("no frame inside the pose span", DATA_LOSS, _no_frame_covered, 1, ("run",), needs_run=True),
    Case("all scans NaN", DATA_LOSS, _all_nan_scans, 1, ("run",), needs_run=True),
    Case("--out is the upload folder", DATA_LOSS, _out_is_upload, 2, ("upload",), stderr_has="--out"),
    Case("--out contains the upload", DATA_LOSS, _out_contains_upload, 2, ("box",), stderr_has="--out"),
    Case("--out is an existing file", DATA_LOSS, _out_is_file, 2, ("notes.txt",), stderr_has="notes.txt"),
    Case("--out .", DATA_LOSS, _out_dot, 2, stderr_has="--out"),
    Case("--out a folder of other files", DATA_LOSS, _out_foreign_folder, 2, ("docs",), stderr_has="docs"),
    Case("--out DIR/..", DATA_LOSS, _out_trailing_dotdot, 2, ("a",), stderr_has="--out"),
    Case("PGM header claims 100000 x 100000", BOUNDS, _pgm_claims_huge, 2, stderr_has="m.pgm"),
    Case("map YAML alias bomb", BOUNDS, _alias_bomb, 2, stderr_has="alias"),
    Case("map resolution 1e-9", BOUNDS, _resolution_tiny, 2, stderr_has="resolution"),
    Case("12000 x 12000 flat PNG template", BOUNDS, _huge_flat_template, 2, stderr_has="flat.png"),
    Case("template_height_px = 100000", BOUNDS, _template_height_huge, 2, stderr_has="template_height_px"),
    Case("ATSP DIMENSION 10^9", BOUNDS, _atsp_huge_dimension, 2, stderr_has="DIMENSION"),
    Case("ATSP entries 1e30", BOUNDS, _atsp_1e30, 2, stderr_has="1e30"),
    Case("camera.yaml 10^6 px wide", BOUNDS, _camera_huge, 2, stderr_has="image_width"),
    Case("robot_radius_m = 1e6", BOUNDS, _shelf_radius_huge, 2, stderr_has="robot_radius_m"),
    Case("plan --start 1 2 nan", SILENT, _start_nan, 2, stderr_has="--start"),
    Case("[store] floor_width_m = inf", SILENT, _store_width_inf, 2, stderr_has="floor_width_m"),
    Case("[routing] time_limit_s = true", SILENT, _time_limit_true, 2, stderr_has="time_limit_s"),
    Case("[routing] lkh_runs = 1.5", SILENT, _lkh_runs_fraction, 2, stderr_has="lkh_runs"),
    Case("misspelt table [routng]", SILENT, _misspelt_table, 2, stderr_has="routng"),
    Case("product id ../../outside/x", SILENT, _product_id_traversal, 2, stderr_has="product id"),
    Case("product id an absolute path", SILENT, _product_id_absolute, 2, stderr_has="product id"),
    Case("product width_m = inf", SILENT, _product_size_inf, 2, stderr_has="products.csv:2"),
    Case("poses.csv yaw nan", SILENT, _poses_csv_nan, 2, stderr_has="poses.csv"),
    Case("shelves --offset nan", SILENT, _offset_nan, 2, stderr_has="--offset"),
    Case("zero-byte scans.npz", TRACEBACK, _npz_zero, 2, stderr_has="scans.npz"),
    Case("truncated scans.npz", TRACEBACK, _npz_truncated, 2, stderr_has="scans.npz"),
    Case("camera.yaml not UTF-8", TRACEBACK, _camera_not_utf8, 2, stderr_has="camera.yaml"),
    Case("bundle.json not UTF-8", TRACEBACK, _bundle_json_not_utf8, 2, stderr_has="bundle.json"),
    Case("bundle.json a list", TRACEBACK, _bundle_json_list, 2, stderr_has="bundle.json"),
    Case("bag metadata.yaml not UTF-8", TRACEBACK, _bag_metadata_not_utf8, 2, stderr_has="metadata.yaml"),
    Case("config TOML not UTF-8", TRACEBACK, _config_not_utf8, 2, stderr_has="c.toml"),
    Case("laser_mount of 5 values", TRACEBACK, _laser_mount_5, 2, stderr_has="laser_mount"),
    Case("camera mount a list", TRACEBACK, _camera_mount_list, 2, stderr_has="mount"),
    Case("map YAML a list", TRACEBACK, _map_yaml_list, 2, stderr_has="m.yaml"),
    Case("config table a list", TRACEBACK, _config_table_is_list, 2, stderr_has="routing"),
    Case("[process] workers = 2.5", TRACEBACK, _workers_fraction, 2, stderr_has="workers"),
    Case("truth sides not a list", TRACEBACK, _truth_wrong_shape, 2, stderr_has="truth.json"),
    Case("truth department of wrong types", TRACEBACK, _truth_departments_wrong, 2, stderr_has="truth.json"),
    Case("virtual_map objects a mapping", TRACEBACK, _virtual_map_wrong_shape, 2, stderr_has="virtual_map.json"),
    Case("evaluate --json a folder", TRACEBACK, _json_out_is_dir, 2, stderr_has="--json"),
    Case("evaluate --json under a file", TRACEBACK, _json_out_unwritable, 2, stderr_has="afile"),
    Case("plan --out a folder", TRACEBACK, _plan_out_is_dir, 2, stderr_has="--out"),
    Case("--config a folder", TRACEBACK, _config_is_dir, 2, stderr_has="folder"),
    Case("--seed -1", TRACEBACK, _seed_negative, 2, stderr_has="--seed"),
    Case("--pixels-per-metre nan", TRACEBACK, _ppm_nan, 2, stderr_has="--pixels-per-metre"),
    Case("truncated library cache rebuilt", TRACEBACK, _truncated_cache, 0),
    Case("recognize a text file named .png", TRACEBACK, _recognize_not_image, 2, stderr_has="photo.png"),
    Case("recognize a missing image", TRACEBACK, _recognize_missing, 2, stderr_has="nope.png"),
    Case("frames.csv not UTF-8", TRACEBACK, _csv_not_utf8, 2, stderr_has="frames.csv"),
    Case("products.csv not UTF-8", TRACEBACK, _products_not_utf8, 2, stderr_has="products.csv"),
    Case("evaluate a folder that is no RUN_DIR", TRACEBACK, _evaluate_missing_run, 2, stderr_has="departments.json"),
    Case("damaged video, --decode", MESSAGES, _damaged_video, 2, also_ok=(0,)),
    Case("type error names the key", MESSAGES, _type_error_names_key, 2, stderr_has="offset_m"),
    Case("UTF-8 BOM in products.csv", MESSAGES, _bom_products_csv, 0),
    Case("UTF-8 BOM in poses.csv", MESSAGES, _bom_poses_csv, 0),
)


# ---------------------------------------------------------------------------------------------- judging

#: Failure classes of an outcome, as in issue 14's table.
FAILURES = ("traceback", "wrong exit code", "hang or memory blow-up", "silent wrong result", "data loss", "messages")

_OURS = re.compile(r"^(retailmap[ :]|WARNING |INFO |DEBUG |warning: |usage: )")
_BAR = re.compile(r"^\s*[\w .-]*:\s*\d+%\||^\s*[\w .-]*:\s*\d+\w* \[")


def foreign_lines(stderr: str) -> list[str]:
    """Lines on standard error that are neither ours (errors, warnings, log) nor progress bars."""
    lines = [ln.strip() for ln in re.split(r"[\r\n]+", stderr) if ln.strip()]
    return [ln for ln in lines if not _OURS.match(ln) and not _BAR.match(ln)]


def error_lines(stderr: str) -> list[str]:
    """The ``retailmap ...: error`` / usage lines."""
    lines = [ln.strip() for ln in re.split(r"[\r\n]+", stderr) if ln.strip()]
    return [ln for ln in lines if ln.startswith("retailmap ") and ": error" in ln]


def snapshot(case: Case, scratch: Path) -> dict[str, str]:
    """Digests of the guarded paths."""
    return {g: tree_digest(scratch / g) for g in case.guarded}


def judge(case: Case, code: int, stderr: str, before: dict[str, str], after: dict[str, str]) -> str | None:
    """None if the command kept every promise, else the first failure class (see :data:`FAILURES`)."""
    if "Traceback (most recent call last)" in stderr:
        return "traceback"
    if any(before[k] != after.get(k) for k in before):
        return "data loss"
    if code != case.code and code not in case.also_ok:
        return "silent wrong result" if code == 0 else "wrong exit code"
    if code != 0 and (len(error_lines(stderr)) != 1 or (case.stderr_has and case.stderr_has not in stderr)):
        return "messages"
    if foreign_lines(stderr):
        return "messages"
    return None
