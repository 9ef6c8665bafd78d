"""Principal-component projection of descriptors: fewer dimensions, so each nearest-neighbour distance is cheaper.

Fitted on the template library's descriptors (seeded sample) and kept with the library: the library is stored
projected and every frame descriptor is projected the same way before it is searched.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True, slots=True)
class Projection:
    """``x -> (x - mean) @ basis``: the leading principal axes of the library's descriptors.

    Attributes
    ----------
    mean
        ``(D,)`` float32 mean of the fitted descriptors.
    basis
        ``(D, d)`` float32 orthonormal columns, the principal axes by decreasing variance.
    kept_variance
        Share of the fitted descriptors' variance the ``d`` axes keep, in [0, 1].
    """

    mean: NDArray[np.float32]
    basis: NDArray[np.float32]
    kept_variance: float

    @property
    def dims(self) -> int:
        """Dimensions after projection."""
        return int(self.basis.shape[1])

    def apply(self, x: NDArray[np.float32]) -> NDArray[np.float32]:
        """Project ``(M, D)`` descriptors to ``(M, d)`` float32."""
        return np.ascontiguousarray((np.asarray(x, np.float32) - self.mean) @ self.basis, dtype=np.float32)


def fit_projection(x: NDArray[np.float32], dims: int, seed: int, sample: int = 200_000) -> Projection:
    """Fit the ``dims`` leading principal axes of ``(N, D)`` descriptors.

    Parameters
    ----------
    x
        The library's descriptors.
    dims
        Axes kept (clipped to ``D``).
    seed
        Seed of the random sample the axes are fitted on.
    sample
        At most this many rows are used.

    Notes
    -----
    With X the centred sample, the axes are the eigenvectors of the covariance X^T X / n with the largest
    eigenvalues. Distances between projected points are the distances within the kept subspace:
    ||P(a) - P(b)||^2 = ||a - b||^2 - ||residual(a) - residual(b)||^2 <= ||a - b||^2.
    """
    n, d_in = x.shape
    rng = np.random.default_rng(seed)
    rows = rng.choice(n, size=min(n, sample), replace=False) if n > sample else np.arange(n)
    xs = np.asarray(x[rows], np.float64)
    mean = xs.mean(axis=0)
    xc = xs - mean
    cov = xc.T @ xc / max(len(xs) - 1, 1)
    vals, vecs = np.linalg.eigh(cov)
    order = np.argsort(vals)[::-1]
    k = min(dims, d_in)
    vals, vecs = vals[order], vecs[:, order[:k]]
    # a fixed sign per axis (largest |component| positive): the same data always gives the same basis
    signs = np.sign(vecs[np.abs(vecs).argmax(axis=0), np.arange(k)])
    vecs = vecs * np.where(signs == 0, 1.0, signs)
    total = float(vals.sum())
    kept = float(vals[:k].sum() / total) if total > 0 else 1.0
    return Projection(mean.astype(np.float32), vecs.astype(np.float32), kept)
