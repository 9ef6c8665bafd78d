"""The path the controller follows: a polyline with arc lengths, stop points (sharp corners) and projection."""

from __future__ import annotations

import numpy as np

from ..geometry import FloatArray, wrap_angle


class PathLine:
    """A polyline with arc lengths, stop points and projection of a position onto a stretch of it.

    ``xy (K, 2)`` vertices (repeats dropped), ``s (K,)`` their arc lengths, ``stops`` the arc lengths of the
    vertices turning by more than ``corner`` radians plus the end, ``total`` the length.
    """

    def __init__(self, xy: FloatArray, corner: float) -> None:
        keep = np.concatenate([[True], np.linalg.norm(np.diff(xy, axis=0), axis=1) > 1e-9])
        self.xy = xy[keep]
        seg = np.diff(self.xy, axis=0)
        self.len = np.linalg.norm(seg, axis=1)
        self.s = np.concatenate([[0.0], np.cumsum(self.len)])
        head = np.arctan2(seg[:, 1], seg[:, 0])
        turn = np.abs(wrap_angle(np.diff(head))) if head.size > 1 else np.zeros(0)
        self.stops = np.concatenate([self.s[1:-1][turn > corner], [self.s[-1]]])
        self.total = float(self.s[-1])

    def point(self, s: float) -> FloatArray:
        """The point ``(2,)`` at arc length ``s`` (clamped to the path)."""
        s = min(max(s, 0.0), self.total)
        i = min(int(np.searchsorted(self.s, s, side="right")) - 1, len(self.len) - 1)
        u = (s - self.s[i]) / self.len[i] if self.len[i] > 0 else 0.0
        return np.asarray(self.xy[i] + u * (self.xy[i + 1] - self.xy[i]), dtype=np.float64)

    def points(self, s: FloatArray) -> FloatArray:
        """Points ``(M, 2)`` at arc lengths ``s (M,)`` (clamped to the path)."""
        a = np.clip(np.asarray(s, dtype=np.float64), 0.0, self.total)
        return np.stack([np.interp(a, self.s, self.xy[:, 0]), np.interp(a, self.s, self.xy[:, 1])], axis=-1)

    def project(self, p: FloatArray, s_lo: float, s_hi: float) -> float:
        """Arc length of the point of the path within ``[s_lo, s_hi]`` nearest to ``p``."""
        n = len(self.len)
        i0 = min(max(int(np.searchsorted(self.s, s_lo, side="right")) - 1, 0), n - 1)
        i1 = max(min(int(np.searchsorted(self.s, s_hi, side="right")), n), i0 + 1)
        a, b = self.xy[i0:i1], self.xy[i0 + 1 : i1 + 1]
        e = b - a
        ll = np.maximum(np.sum(e * e, axis=1), 1e-18)
        u = np.clip(np.sum((p - a) * e, axis=1) / ll, 0.0, 1.0)
        d = np.linalg.norm(a + u[:, None] * e - p, axis=1)
        k = int(np.argmin(d))
        return float(min(max(self.s[i0 + k] + u[k] * self.len[i0 + k], s_lo), s_hi))
