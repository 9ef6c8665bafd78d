"""The interface every nearest-neighbour backend implements."""

from __future__ import annotations

from typing import Protocol

import numpy as np
from numpy.typing import NDArray


class NNIndex(Protocol):
    """An index over ``(N, D)`` float32 points answering k-nearest-neighbour queries."""

    @property
    def size(self) -> int:
        """Number of indexed points."""
        ...

    def query(self, x: NDArray[np.float32], k: int) -> tuple[NDArray[np.float32], NDArray[np.int64]]:
        """Return the ``k`` nearest indexed points of each row of ``x``.

        Parameters
        ----------
        x
            ``(M, D)`` float32 queries.
        k
            Neighbours per query; clipped to the index size.

        Returns
        -------
        dist : (M, k') float32
            Squared Euclidean distances, ascending along each row (k' = min(k, size)).
        idx : (M, k') int64
            Row numbers of the neighbours in the indexed array.
        """
        ...
