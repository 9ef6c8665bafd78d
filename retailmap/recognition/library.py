"""The template library: per-product dense SIFT descriptors, offsets to the product centre, trained distances.

Built once per catalog and parameter set and cached on disk as an ``.npz`` (docs/design.md section 5).
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from ..catalog import Catalog
from ..errors import CatalogError
from .cache import cache_path, library_key, load_library, save_library
from .params import RecognitionParams
from .pca import fit_projection
from .records import TemplateLibrary as TemplateLibrary
from .templates import crop_to_product, template_views
from .verify import sparse_features

log = logging.getLogger(__name__)

Progress = Callable[[int, int], None]


def _no_progress(done: int, total: int) -> None:
    """Ignore progress."""


def _read_image(path: Path) -> NDArray[np.uint8]:
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        raise CatalogError(f"{path}: template image cannot be read")
    return np.asarray(img, np.uint8)


def _trained_distance(desc: NDArray[np.float32], params: RecognitionParams) -> NDArray[np.float32]:
    """Return Dist per descriptor from the frequency of its k-means word.

    Notes
    -----
    A vocabulary of V words is learnt (seeded k-means, faiss) and every descriptor is assigned its word w.
    With f_w the fraction of library descriptors in word w, Dist = dist_weight * f_w * V: 1 x dist_weight for a
    word of average frequency, more for the common, less discriminative patterns (uniform patches, straight
    edges), so their votes weigh less in 1 / (||d - NN||^2 + Dist).
    """
    import faiss  # k-means with BLAS; ~20x faster than scikit-learn's k-means++ init on 2 cores

    n = len(desc)
    v = min(params.vocabulary_size, n)
    if n == 0 or params.dist_weight == 0 or v < 2:
        return np.full(n, params.dist_weight, np.float32)
    rng = np.random.default_rng(params.seed)
    sample = np.ascontiguousarray(desc[rng.choice(n, size=min(n, 50 * v), replace=False)], np.float32)
    km = faiss.Kmeans(desc.shape[1], v, niter=20, seed=params.seed, verbose=False)
    km.train(sample)
    _, assign = km.index.search(np.ascontiguousarray(desc, np.float32), 1)
    words = np.asarray(assign[:, 0], np.int64)
    freq = np.bincount(words, minlength=v) / n
    return np.asarray(params.dist_weight * freq[words] * v, np.float32)


def build_library(
    catalog: Catalog,
    params: RecognitionParams | None = None,
    *,
    pixels_per_metre: float | None = None,
    cache: bool = True,
    cache_dir: Path | None = None,
    progress: Progress = _no_progress,
) -> TemplateLibrary:
    """Build (or load from cache) the template library of ``catalog``.

    Parameters
    ----------
    catalog
        The loaded catalog.
    params
        Recognition parameters (defaults if ``None``).
    pixels_per_metre
        How many frame pixels one metre of shelf spans: ``fx / distance_to_shelf_m`` for a pinhole camera
        facing the shelf. Templates are scaled so each product shows at its catalog size. ``None`` keeps the
        template images' own resolution (use ``params.scales`` to cover unknown frame scales).
    cache
        Read and write the ``.npz`` cache (key: catalog files + parameters).
    cache_dir
        Cache folder; default the user cache folder (:func:`~.cache.user_cache_dir`: ``$RETAILMAP_CACHE_DIR``,
        ``$XDG_CACHE_HOME/retailmap`` or ``~/.cache/retailmap``). A damaged cache file is rebuilt with a warning.
    progress
        Called as ``progress(done, total)`` per product while building.

    Returns
    -------
    TemplateLibrary

    Notes
    -----
    Per product all views (scales x rotations) of each template are pooled and K_w = ``descriptors_per_class``
    descriptors are kept by seeded random selection without replacement (all if there are fewer), shared
    equally among the product's templates, so that no class dominates the shared index by sheer descriptor
    count and no template dominates its class.
    """
    params = params or RecognitionParams()
    key = library_key(catalog, params, pixels_per_metre)
    path = cache_path(catalog, key, cache_dir) if cache else None
    if path is not None and path.exists():
        try:
            lib = load_library(path, key)
            log.info("template library loaded from %s", path)
            return dataclasses.replace(lib, cache_file=path, params=params)
        except (OSError, ValueError, KeyError) as exc:
            log.warning("%s: unusable library cache (%s), rebuilding it", path, exc)
    lib = _build(catalog, params, pixels_per_metre, key, progress)
    if path is not None:
        try:
            save_library(lib, path)
        except OSError as exc:  # a read-only catalog still recognizes, it is only rebuilt next time
            log.warning("%s: cannot cache the template library (%s)", path, exc)
            return lib
        for old in path.parent.glob(path.name.rsplit("-", 1)[0] + "-*"):
            if not old.name.startswith(path.stem):
                old.unlink(missing_ok=True)
        log.info("template library cached at %s", path)
        lib = dataclasses.replace(lib, cache_file=path)
    return lib


def _build(
    catalog: Catalog, params: RecognitionParams, ppm: float | None, key: str, progress: Progress
) -> TemplateLibrary:
    rng = np.random.default_rng(params.seed)
    n_c, n_s = len(catalog.products), len(params.scales)
    parts: list[tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.int16], int]] = []
    crops: list[tuple[int, NDArray[np.uint8], NDArray[np.bool_]]] = []
    boxes = np.zeros((n_c, n_s, 2), np.float32)
    counts = np.zeros((n_c, n_s), np.int32)
    for c, product in enumerate(catalog.products):
        pooled = []
        for t in product.templates:
            desc, off, sc = [], [], []
            image = _read_image(t)
            if params.verify_top > 0:
                crops.append((c, *crop_to_product(image, params.white_level)))
            for view in template_views(image, ppm, (product.width_m, product.height_m), params):
                desc.append(view.descriptors)
                off.append(view.offsets)
                sc.append(np.full(len(view.descriptors), view.scale_index, np.int16))
                boxes[c, view.scale_index] += view.box_px
                counts[c, view.scale_index] += 1
            pooled.append((np.concatenate(desc), np.concatenate(off), np.concatenate(sc)))
        if sum(len(p[0]) for p in pooled) == 0:
            raise CatalogError(f"{product.templates[0]}: no textured area to describe (blank template?)")
        d, o, s = _select(pooled, params.descriptors_per_class, rng)
        parts.append((d, o, s, c))
        progress(c + 1, n_c)
    boxes /= np.maximum(counts, 1)[:, :, None]
    descriptors = np.concatenate([p[0] for p in parts])
    labels = np.concatenate([np.full(len(p[0]), p[3], np.int32) for p in parts])
    dist = _trained_distance(descriptors, params)  # words of the full descriptors, with or without a projection
    projection = fit_projection(descriptors, params.pca_dims, params.seed) if params.pca_dims > 0 else None
    if projection is not None:
        log.info(
            "descriptors projected to %d dims (%.1f %% of the variance kept)",
            projection.dims,
            100 * projection.kept_variance,
        )
        descriptors = projection.apply(descriptors)
    lib = TemplateLibrary(
        product_ids=tuple(p.id for p in catalog.products),
        descriptors=descriptors,
        labels=labels,
        offsets=np.concatenate([p[1] for p in parts]),
        scale_index=np.concatenate([p[2] for p in parts]),
        dist=dist,
        boxes_px=boxes,
        scales=params.scales,
        pixels_per_metre=ppm,
        key=key,
        sparse=sparse_features(crops, params.template_height_px),
        params=params,
        projection=projection,
    )
    log.info("template library: %d products, %d descriptors", lib.n_classes, len(labels))
    return lib


def _select(
    pooled: list[tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.int16]]],
    budget: int,
    rng: np.random.Generator,
) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.int16]]:
    """Keep at most ``budget`` descriptors of one class, shared equally among its templates.

    A template with fewer descriptors than its share keeps all and leaves the rest to the others, so a large
    photo template cannot crowd out a small iconic one.
    """
    sizes = np.array([len(p[0]) for p in pooled])
    quota = np.zeros(len(pooled), int)
    left, open_ = budget, list(np.argsort(sizes, kind="stable"))
    while open_:
        share = left // len(open_)
        i = open_.pop(0)
        quota[i] = min(sizes[i], share)
        left -= quota[i]
    out = []
    for (d, o, s), q in zip(pooled, quota, strict=True):
        keep = np.sort(rng.choice(len(d), size=int(q), replace=False)) if q < len(d) else np.arange(len(d))
        out.append((d[keep], o[keep], s[keep]))
    return (
        np.concatenate([x[0] for x in out]),
        np.concatenate([x[1] for x in out]),
        np.concatenate([x[2] for x in out]),
    )
