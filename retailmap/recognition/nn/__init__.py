"""Nearest-neighbour indexes behind one interface: ``build(descriptors) -> index``, ``index.query(X, k)``.

:mod:`.exact` is brute force (faiss ``IndexFlatL2``); :mod:`.hnsw` is an approximate graph index (hnswlib).
:func:`build_index` picks one from a :class:`~retailmap.recognition.params.Backend`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..params import Backend, RecognitionParams
from .base import NNIndex as NNIndex
from .exact import ExactIndex as ExactIndex
from .hnsw import HnswIndex as HnswIndex


def build_index(descriptors: NDArray[np.float32], params: RecognitionParams) -> NNIndex:
    """Build the index ``params.backend`` names over ``(N, D)`` float32 ``descriptors``."""
    if params.backend is Backend.HNSW:
        return HnswIndex.build(
            descriptors,
            m=params.hnsw_m,
            ef_construction=params.hnsw_ef_construction,
            ef=params.hnsw_ef,
            seed=params.seed,
        )
    return ExactIndex.build(descriptors)


__all__ = ["ExactIndex", "HnswIndex", "NNIndex", "build_index"]
