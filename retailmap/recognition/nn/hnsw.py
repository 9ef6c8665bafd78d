"""Approximate nearest neighbours: hierarchical navigable small-world graph (hnswlib).

Chosen over faiss IVF and FLANN by measurement (recall@1 against :mod:`.exact` and query time on SIFT
descriptors; ``benchmarks/RESULTS.md``): query time grows roughly with log N, which the ~1,000-product catalog
needs.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import hnswlib
import numpy as np
from numpy.typing import NDArray

#: Threads of one ``knn_query`` (-1: hnswlib's default, every core); see :func:`set_query_threads`.
_QUERY_THREADS = [-1]


def set_query_threads(n: int) -> None:
    """Set the threads every HNSW query of this process uses (-1: every core, hnswlib's default).

    Recognition workers set 1: each worker process is one core's worth of work already, and every query
    fanning out over all cores from every worker oversubscribes them.
    """
    _QUERY_THREADS[0] = n


@dataclass(frozen=True, slots=True)
class HnswIndex:
    """HNSW graph index over squared L2 distance."""

    index: Any
    n: int
    ef: int

    @classmethod
    def build(
        cls,
        descriptors: NDArray[np.float32],
        *,
        m: int = 16,
        ef_construction: int = 100,
        ef: int = 48,
        seed: int = 0,
        threads: int = 1,
    ) -> HnswIndex:
        """Index ``(N, D)`` float32 ``descriptors``; ``m`` graph degree, ``ef_*`` beam widths.

        Notes
        -----
        The graph is built on one thread by default: hnswlib inserts points in whatever order its threads reach
        them, so a multi-threaded build gives a different graph (and a few different nearest neighbours, hence
        labels) every time, and "same seed, same output" would not hold across machines or cache rebuilds. One
        thread costs about 1.4x the wall time of two (3.6 s against 2.5 s for 50,000 descriptors), once per
        catalog: the shared graph is cached beside the library.
        """
        x = np.ascontiguousarray(descriptors, dtype=np.float32)
        index = hnswlib.Index(space="l2", dim=x.shape[1])
        index.init_index(max_elements=max(1, len(x)), ef_construction=ef_construction, M=m, random_seed=seed)
        if len(x):
            index.add_items(x, np.arange(len(x)), num_threads=threads)
        index.set_ef(ef)
        return cls(index, len(x), ef)

    def save(self, path: Path) -> None:
        """Write the graph to ``path`` (hnswlib binary format) atomically.

        The graph goes to a temporary file of this process first and is renamed onto ``path``: the recognition
        workers of one run may save the same graph at once, and two writers on one file left a graph whose
        links point anywhere (hnswlib then crashes on the first query; nothing in the file can tell).
        """
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        try:
            self.index.save_index(str(tmp))
            os.replace(tmp, path)
        finally:
            tmp.unlink(missing_ok=True)

    @classmethod
    def load(cls, path: Path, dim: int, n: int, ef: int) -> HnswIndex:
        """Read a graph written by :meth:`save` over ``n`` points of dimension ``dim``."""
        index = hnswlib.Index(space="l2", dim=dim)
        index.load_index(str(path), max_elements=max(1, n))
        if index.get_current_count() != n:
            raise ValueError(f"{path}: index holds {index.get_current_count()} points, expected {n}")
        index.set_ef(ef)
        return cls(index, n, ef)

    @property
    def size(self) -> int:
        """Number of indexed points."""
        return self.n

    def query(self, x: NDArray[np.float32], k: int) -> tuple[NDArray[np.float32], NDArray[np.int64]]:
        """Return squared distances and indices of the ``k`` nearest points (see :class:`~.base.NNIndex`)."""
        k = min(k, self.n)
        q = np.ascontiguousarray(x, dtype=np.float32)
        if len(q) == 0 or k == 0:
            return np.zeros((len(q), k), np.float32), np.zeros((len(q), k), np.int64)
        if self.ef < k:
            self.index.set_ef(k)
        idx, dist = self.index.knn_query(q, k=k, num_threads=_QUERY_THREADS[0])
        return np.maximum(dist, 0.0).astype(np.float32), idx.astype(np.int64)
