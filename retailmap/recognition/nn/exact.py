"""Exact nearest neighbours: brute-force squared L2 with faiss ``IndexFlatL2`` (BLAS matrix products)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import faiss
import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True, slots=True)
class ExactIndex:
    """Brute-force index; the reference the approximate backends are measured against."""

    index: Any
    n: int

    @classmethod
    def build(cls, descriptors: NDArray[np.float32]) -> ExactIndex:
        """Index ``(N, D)`` float32 ``descriptors``."""
        x = np.ascontiguousarray(descriptors, dtype=np.float32)
        index = faiss.IndexFlatL2(x.shape[1])
        index.add(x)
        return cls(index, len(x))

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
        dist, idx = self.index.search(q, k)
        return np.maximum(dist, 0.0).astype(np.float32), idx.astype(np.int64)
