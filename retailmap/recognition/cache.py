"""On-disk cache of template libraries: the key (catalog files + parameters), the folder, the ``.npz`` format."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import zipfile
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np

from ..catalog import Catalog
from ..errors import CatalogError
from .params import RecognitionParams
from .pca import Projection
from .records import SparseFeatures, TemplateLibrary

#: Environment variable naming the cache folder (set by the CLI's ``--cache DIR``).
CACHE_ENV = "RETAILMAP_CACHE_DIR"
_FORMAT = 4  # 4: sparse features at one working height, template sizes and colour grids; settings stored


def library_key(catalog: Catalog, params: RecognitionParams, pixels_per_metre: float | None) -> str:
    """Hash the template files' bytes, the product sizes and the library parameters."""
    h = hashlib.sha256()
    h.update(json.dumps([_FORMAT, params.library_key(), pixels_per_metre], sort_keys=True).encode())
    for p in catalog.products:
        h.update(json.dumps([p.id, p.width_m, p.height_m]).encode())
        for t in p.templates:
            h.update(t.name.encode())
            try:
                h.update(hashlib.sha256(t.read_bytes()).digest())
            except OSError as exc:
                raise CatalogError(f"{t}: cannot read template ({exc})") from None
    return h.hexdigest()


def user_cache_dir() -> Path:
    """The folder libraries are cached in by default.

    ``$RETAILMAP_CACHE_DIR`` if set (the CLI's ``--cache DIR`` sets it, so worker processes find the same
    folder), else ``$XDG_CACHE_HOME/retailmap``, else ``~/.cache/retailmap``. Never the catalog folder: a catalog
    is the user's input and may be shared or read-only.
    """
    explicit = os.environ.get(CACHE_ENV)
    if explicit:
        return Path(explicit)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "retailmap"


def cache_dir_for(catalog: Catalog) -> Path:
    """Return the cache folder for ``catalog`` (:func:`user_cache_dir`; one folder for every catalog)."""
    return user_cache_dir()


def cache_path(catalog: Catalog, key: str, cache_dir: Path | None) -> Path:
    """Return the ``.npz`` path of the library with ``key`` (``library-<catalog hash>-<key>.npz``)."""
    folder = cache_dir if cache_dir is not None else cache_dir_for(catalog)
    root = hashlib.sha256(str(catalog.root.resolve()).encode()).hexdigest()[:8]
    return folder / f"library-{root}-{key[:20]}.npz"


def save_library(lib: TemplateLibrary, path: Path) -> None:
    """Write ``lib`` to ``path`` atomically (temporary file, then rename), creating its folder."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    arrays: dict[str, Any] = {}
    if lib.projection is not None:  # a library built with pca_dims
        arrays = {
            "pca_mean": lib.projection.mean,
            "pca_basis": lib.projection.basis,
            "pca_kept": np.array(lib.projection.kept_variance),
        }
    np.savez(
        tmp,
        product_ids=np.array(lib.product_ids),
        descriptors=lib.descriptors,
        labels=lib.labels,
        offsets=lib.offsets,
        scale_index=lib.scale_index,
        dist=lib.dist,
        boxes_px=lib.boxes_px,
        scales=np.array(lib.scales, np.float64),
        pixels_per_metre=np.array(np.nan if lib.pixels_per_metre is None else lib.pixels_per_metre),
        key=np.array(lib.key),
        sparse_points=lib.sparse.points,
        sparse_descriptors=lib.sparse.descriptors,
        sparse_template=lib.sparse.template,
        sparse_template_class=lib.sparse.template_class,
        sparse_template_size=lib.sparse.template_size,
        sparse_template_colour=lib.sparse.template_colour,
        params=np.array(json.dumps(params_to_dict(lib.params)) if lib.params is not None else ""),
        **arrays,
    )
    tmp.replace(path)


def params_to_dict(params: RecognitionParams) -> dict[str, Any]:
    """Plain JSON values of every field (enums as strings, tuples as lists)."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(params):
        v = getattr(params, f.name)
        out[f.name] = v.value if isinstance(v, Enum) else list(v) if isinstance(v, tuple) else v
    return out


def _params_from_json(text: str) -> RecognitionParams | None:
    """The stored settings; fields this version does not know are ignored, unusable settings give ``None``."""
    if not text:
        return None
    names = {f.name for f in dataclasses.fields(RecognitionParams)}
    try:
        return RecognitionParams(**{k: v for k, v in json.loads(text).items() if k in names})
    except (TypeError, ValueError):
        return None


def load_library(path: Path, key: str | None = None) -> TemplateLibrary:
    """Read a library written by :func:`save_library`.

    Without ``key`` the file's own is trusted (a worker given the path of the library its parent built).

    Raises
    ------
    ValueError
        If its key is not ``key``, or the file is damaged (truncated, not an ``.npz``, an array missing).
    """
    try:
        return _load_library(path, key)
    except (EOFError, KeyError, zipfile.BadZipFile, TypeError) as exc:
        raise ValueError(f"damaged ({' '.join(str(exc).split()) or type(exc).__name__})") from None


def _load_library(path: Path, key: str | None) -> TemplateLibrary:
    with path.open("rb") as fh, np.load(fh, allow_pickle=False) as z:  # own handle: closed on a bad file
        key = str(z["key"]) if key is None else key
        if str(z["key"]) != key:
            raise ValueError("key mismatch")
        stored = str(z["params"]) if "params" in z else ""
        params = _params_from_json(stored)
        ppm = float(z["pixels_per_metre"])
        sparse = SparseFeatures.empty()
        if "sparse_points" in z:  # written by versions with verification
            sparse = SparseFeatures(
                z["sparse_points"].astype(np.float32),
                z["sparse_descriptors"].astype(np.float32),
                z["sparse_template"].astype(np.int32),
                z["sparse_template_class"].astype(np.int32),
                z["sparse_template_size"].astype(np.float32).reshape(-1, 2),
                z["sparse_template_colour"].astype(np.float32),
            )
        projection = None
        if "pca_basis" in z:  # a library built with pca_dims
            projection = Projection(
                z["pca_mean"].astype(np.float32), z["pca_basis"].astype(np.float32), float(z["pca_kept"])
            )
        return TemplateLibrary(
            product_ids=tuple(str(s) for s in z["product_ids"]),
            descriptors=z["descriptors"].astype(np.float32),
            labels=z["labels"].astype(np.int32),
            offsets=z["offsets"].astype(np.float32),
            scale_index=z["scale_index"].astype(np.int16),
            dist=z["dist"].astype(np.float32),
            boxes_px=z["boxes_px"].astype(np.float32),
            scales=tuple(float(s) for s in z["scales"]),
            pixels_per_metre=None if np.isnan(ppm) else ppm,
            key=key,
            sparse=sparse,
            cache_file=path,
            params=params,
            projection=projection,
        )
