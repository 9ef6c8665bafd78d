"""Naive-Bayes nearest-neighbour matching of frame descriptors against the template library.

Both rules return *matches*: (frame descriptor, library descriptor, vote weight) triples that
:mod:`.voting` turns into heat maps.
"""

from __future__ import annotations

import logging
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from .nn import HnswIndex, NNIndex, build_index
from .params import Backend, Method, RecognitionParams
from .records import TemplateLibrary

log = logging.getLogger(__name__)


class Matches(NamedTuple):
    """Flat list of matches.

    Attributes
    ----------
    query
        ``(M,)`` int64 row of the frame descriptor.
    neighbour
        ``(M,)`` int64 row of the matched library descriptor (its class, offset and scale are in the library).
    weight
        ``(M,)`` float32 vote weight (>= 0).
    """

    query: NDArray[np.int64]
    neighbour: NDArray[np.int64]
    weight: NDArray[np.float32]


def shared_index(library: TemplateLibrary, params: RecognitionParams) -> NNIndex:
    """Return the one index over all library descriptors (built once, kept on the library)."""
    key = ("shared", params.backend, params.hnsw_m, params.hnsw_ef_construction, params.hnsw_ef)
    if key not in library.indexes:
        library.indexes[key] = _cached_shared_index(library, params)
    index: NNIndex = library.indexes[key]
    return index


def _cached_shared_index(library: TemplateLibrary, params: RecognitionParams) -> NNIndex:
    """Build the shared index, or read/write an HNSW graph beside the library's cache file.

    The file name carries a generation (``hnsw3``): graphs saved before saving was atomic (``hnsw1``) may be
    damaged beyond detection, and graphs built on several threads (``hnsw2``) differ from build to build, so
    neither is read; the graph is built again, on one thread, and is then the same on every machine.
    """
    if params.backend is not Backend.HNSW or library.cache_file is None:
        return build_index(library.descriptors, params)
    path = library.cache_file.with_name(
        f"{library.cache_file.stem}.hnsw3-m{params.hnsw_m}-c{params.hnsw_ef_construction}.bin"
    )
    n, dim = library.descriptors.shape
    if path.exists():
        try:
            return HnswIndex.load(path, dim, n, params.hnsw_ef)
        except (OSError, RuntimeError, ValueError) as exc:
            log.warning("%s: unusable index cache (%s), rebuilding", path, exc)
    index = build_index(library.descriptors, params)
    if isinstance(index, HnswIndex):
        try:
            index.save(path)
        except (OSError, RuntimeError) as exc:
            log.warning("%s: cannot cache index (%s)", path, exc)
    return index


def class_indexes(library: TemplateLibrary, params: RecognitionParams) -> list[tuple[NDArray[np.int64], NNIndex]]:
    """Return per class ``(library rows, index over them)`` (built once, kept on the library)."""
    key = ("per_class", params.backend, params.hnsw_m, params.hnsw_ef_construction, params.hnsw_ef)
    if key not in library.indexes:
        out = []
        for c in range(library.n_classes):
            rows = np.flatnonzero(library.labels == c).astype(np.int64)
            out.append((rows, build_index(library.descriptors[rows], params)))
        library.indexes[key] = out
    per: list[tuple[NDArray[np.int64], NNIndex]] = library.indexes[key]
    return per


def nbnn_matches(x: NDArray[np.float32], library: TemplateLibrary, params: RecognitionParams) -> Matches:
    """Match every frame descriptor to its nearest neighbour in every class (Boiman et al. 2008).

    Notes
    -----
    For descriptor d_i and class S the weight is 1 / (||d_i - NN_S(d_i)||^2 + Dist(NN_S(d_i))), the
    paper's vote weight; each descriptor votes once for every class, so the cost is one search per class.
    """
    q, nb, w = [], [], []
    for rows, index in class_indexes(library, params):
        if len(rows) == 0:
            continue
        dist, idx = index.query(x, 1)
        lib_rows = rows[idx[:, 0]]
        q.append(np.arange(len(x), dtype=np.int64))
        nb.append(lib_rows)
        w.append(1.0 / (dist[:, 0] + library.dist[lib_rows] + 1e-6))
    if not q:
        return _empty()
    return Matches(np.concatenate(q), np.concatenate(nb), np.concatenate(w).astype(np.float32))


def local_nbnn_matches(x: NDArray[np.float32], library: TemplateLibrary, params: RecognitionParams) -> Matches:
    """Match frame descriptors through one shared index (Local NBNN, McCann & Lowe 2012).

    Notes
    -----
    The k + 1 nearest library descriptors of d_i are found in one index. The (k+1)th is the background: a
    class S seen among the first k (nearest occurrence NN_S) gets weight
    1 / (||d_i - NN_S||^2 + Dist_S) - 1 / (||d_i - NN_bg||^2 + Dist_bg) >= 0, the local-NBNN distance
    correction written in vote-weight form; classes not among the k get nothing, as in Local NBNN, where
    their distance equals the background's.
    """
    index = shared_index(library, params)
    k = min(params.k, index.size - 1)
    if len(x) == 0 or k < 1:
        return _empty()
    dist, idx = index.query(x, k + 1)
    inv = 1.0 / (dist + library.dist[idx] + 1e-6)
    weight = inv[:, :k] - inv[:, k : k + 1]
    labels = library.labels[idx[:, :k]]
    first = np.ones(labels.shape, bool)
    for j in range(1, k):
        first[:, j] = ~(labels[:, :j] == labels[:, j : j + 1]).any(axis=1)
    keep = first & (weight > 0)
    rows, cols = np.nonzero(keep)
    return Matches(rows.astype(np.int64), idx[rows, cols], weight[rows, cols].astype(np.float32))


def match(x: NDArray[np.float32], library: TemplateLibrary, params: RecognitionParams) -> Matches:
    """Dispatch to :func:`nbnn_matches` or :func:`local_nbnn_matches` by ``params.method``.

    Frame descriptors are first projected like the library's when it has a projection (``pca_dims``).
    """
    if library.projection is not None and len(x):
        x = library.projection.apply(x)
    if params.method is Method.NBNN:
        return nbnn_matches(x, library, params)
    return local_nbnn_matches(x, library, params)


def _empty() -> Matches:
    return Matches(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.float32))
