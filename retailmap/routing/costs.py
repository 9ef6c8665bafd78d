"""Free-space shortest paths: the driving distances between shelf sides on the inflated map.

The robot can only drive where the map is free after inflating obstacles by its radius. This module builds a
graph over that space once and answers many-to-many distance queries (the ATSP cost matrix) and point-to-point
paths (the connecting stretches of the final route).

Notes
-----
The free mask is reduced to a coarser grid of ``resolution_m`` (a coarse cell is free only if every fine cell in
it is free, so coarse paths stay drivable) and connected with a 16-neighbourhood: the 8 king moves plus the 8
knight moves ``(±1, ±2), (±2, ±1)``. A move is allowed only if every cell its straight segment crosses is free,
so paths never cut an obstacle corner. The 16-neighbourhood overestimates a straight Euclidean distance by at
most 2.7 % (8-neighbourhood: 8.2 %), and the returned polylines are shortened by string pulling against the fine
mask, so the drawn route is the drivable, near-straight one.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.sparse import coo_matrix, csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra
from scipy.spatial import cKDTree

from ..config import check
from ..geometry import FloatArray, GridFrame

log = logging.getLogger(__name__)

# (dr, dc, cells crossed besides the two ends) for half of the 16-neighbourhood; the graph is undirected.
_MOVES: tuple[tuple[int, int, tuple[tuple[int, int], ...]], ...] = (
    (0, 1, ()),
    (1, 0, ()),
    (1, 1, ((0, 1), (1, 0))),
    (1, -1, ((0, -1), (1, 0))),
    (1, 2, ((0, 1), (1, 1))),
    (2, 1, ((1, 0), (1, 1))),
    (1, -2, ((0, -1), (1, -1))),
    (2, -1, ((1, 0), (1, -1))),
)


@dataclass(frozen=True, slots=True)
class PathParams:
    """Parameters of the free-space path graph.

    Attributes
    ----------
    resolution_m
        Cell size of the path graph; the map's own cells are merged up to it (never split).
    sources_per_batch
        Dijkstra sources solved together; bounds memory at ``batch x cells`` floats.
    """

    resolution_m: float = 0.10
    sources_per_batch: int = 32

    def __post_init__(self) -> None:
        check(0.01 <= self.resolution_m <= 1.0, f"path resolution_m must be in [0.01, 1] m, got {self.resolution_m}")
        check(self.sources_per_batch >= 1, "sources_per_batch must be >= 1")


def _block_all(mask: npt.NDArray[np.bool_], f: int) -> npt.NDArray[np.bool_]:
    """Reduce by ``f x f`` blocks, free only if all free; pads rows at the top and columns at the right.

    Padding there keeps the lower-left corner, hence the map_server origin, in place.
    """
    h, w = mask.shape
    pr, pc = (-h) % f, (-w) % f
    padded = np.pad(mask, ((pr, 0), (0, pc)), constant_values=False)
    hc, wc = padded.shape[0] // f, padded.shape[1] // f
    return np.asarray(padded.reshape(hc, f, wc, f).all(axis=(1, 3)))


class FreeSpaceGraph:
    """Shortest driving paths on a free-space mask.

    Parameters
    ----------
    free
        ``(H, W)`` bool mask of cells the robot's centre may occupy (obstacles already inflated).
    frame
        Placement of ``free`` in the map frame.
    params
        Graph resolution and batching.
    """

    def __init__(self, free: npt.NDArray[np.bool_], frame: GridFrame, params: PathParams | None = None) -> None:
        self.params = params or PathParams()
        self.fine = np.asarray(free, dtype=bool)
        self.fine_frame = frame
        f = max(1, round(self.params.resolution_m / frame.resolution))
        self.mask = _block_all(self.fine, f)
        self.frame = GridFrame(frame.resolution * f, frame.origin, self.mask.shape[0], self.mask.shape[1])
        self._graph = self._build()
        self._tree = cKDTree(self._cells) if len(self._cells) else None
        n_comp, self._component = connected_components(self._graph, directed=False)
        log.debug("free-space graph: %d nodes, %d components", self._graph.shape[0], n_comp)

    def _build(self) -> csr_matrix:
        h, w = self.mask.shape
        ids = np.full((h, w), -1, dtype=np.int64)
        free_rc = np.argwhere(self.mask)
        ids[free_rc[:, 0], free_rc[:, 1]] = np.arange(len(free_rc))
        self._ids, self._cells = ids, free_rc
        pad = 2
        m = np.pad(self.mask, pad, constant_values=False)
        r, c = free_rc[:, 0] + pad, free_rc[:, 1] + pad
        rows, cols, vals = [], [], []
        for dr, dc, crossed in _MOVES:
            ok = m[r + dr, c + dc].copy()
            for cr, cc in crossed:
                ok &= m[r + cr, c + cc]
            a = ids[free_rc[ok, 0], free_rc[ok, 1]]
            b = ids[free_rc[ok, 0] + dr, free_rc[ok, 1] + dc]
            rows.append(a)
            cols.append(b)
            vals.append(np.full(len(a), math.hypot(dr, dc) * self.frame.resolution))
        n = len(free_rc)
        g = coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
        return csr_matrix(g + g.T)  # symmetric, so Dijkstra runs it as directed (no conversion per call)

    @property
    def n_nodes(self) -> int:
        """Number of free cells in the path graph."""
        return int(self._graph.shape[0])

    def snap(self, points: npt.ArrayLike, max_snap_m: float = 0.5) -> npt.NDArray[np.int64]:
        """Graph node of each map point ``(N, 2)``: its cell if free, else the nearest free cell.

        Points farther than ``max_snap_m`` from any free cell get -1.
        """
        pts = np.atleast_2d(np.asarray(points, dtype=np.float64))
        if self._tree is None:
            return np.full(len(pts), -1, dtype=np.int64)
        dist_cells, best = self._tree.query(self.frame.world_to_cell(pts))
        dist_m = np.asarray(dist_cells) * self.frame.resolution
        return np.where(dist_m <= max_snap_m + self.frame.resolution, best, -1).astype(np.int64)

    def component(self, nodes: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
        """Connected-component label of each node (-1 for an unsnapped node)."""
        nodes = np.asarray(nodes, dtype=np.int64)
        out = np.full(nodes.shape, -1, dtype=np.int64)
        ok = nodes >= 0
        out[ok] = self._component[nodes[ok]]
        return out

    def node_position(self, nodes: npt.NDArray[np.int64]) -> FloatArray:
        """Map-frame ``(N, 2)`` centres of graph nodes."""
        rc = self._cells[np.asarray(nodes, dtype=np.int64)]
        return self.frame.cell_to_world(rc[:, 0], rc[:, 1])

    def distances(self, sources: npt.NDArray[np.int64], targets: npt.NDArray[np.int64]) -> FloatArray:
        """Shortest driving distance in metres from each source node to each target node, ``(S, T)``.

        Unreachable pairs are ``inf``.
        """
        src = np.asarray(sources, dtype=np.int64)
        tgt = np.asarray(targets, dtype=np.int64)
        out = np.full((len(src), len(tgt)), np.inf)
        b = self.params.sources_per_batch
        for i in range(0, len(src), b):
            # directed=True on the already symmetric matrix: the same distances, without SciPy building the
            # undirected graph again on every call (1.42x faster on a 225k-node store graph)
            d = dijkstra(self._graph, directed=True, indices=src[i : i + b])
            out[i : i + b] = np.atleast_2d(d)[:, tgt]
        return out

    def path(self, source: int, target: int) -> FloatArray:
        """Map-frame polyline ``(K, 2)`` of a shortest path between two nodes, shortened by string pulling.

        Raises
        ------
        ValueError
            If the nodes are not connected.
        """
        # Dijkstra settles nodes in distance order, so one stopped at a radius beyond the target gives the
        # same shortest path; connections are mostly short, so try a radius first and widen it if needed.
        a, b = self.node_position(np.array([source, target]))
        limit = 3.0 * float(np.hypot(*(b - a))) + 5.0
        _, pred = dijkstra(self._graph, directed=True, indices=source, return_predecessors=True, limit=limit)
        if pred[target] < 0 and target != source:
            _, pred = dijkstra(self._graph, directed=True, indices=source, return_predecessors=True)
        chain = [target]
        while chain[-1] != source:
            p = int(pred[chain[-1]])
            if p < 0:
                raise ValueError(f"nodes {source} and {target} are not connected")
            chain.append(p)
        pts = self.node_position(np.array(chain[::-1]))
        return self.string_pull(pts)

    def line_free(self, a: FloatArray, b: FloatArray) -> bool:
        """Whether the straight segment ``a -> b`` (map metres) stays in free fine cells."""
        length = float(np.hypot(*(b - a)))
        n = max(2, math.ceil(length / (0.5 * self.fine_frame.resolution)) + 1)
        t = np.linspace(0.0, 1.0, n)[:, None]
        idx = self.fine_frame.world_to_index(a[None, :] * (1 - t) + b[None, :] * t)
        h, w = self.fine.shape
        inside = (idx[:, 0] >= 0) & (idx[:, 0] < h) & (idx[:, 1] >= 0) & (idx[:, 1] < w)
        return bool(inside.all() and self.fine[idx[:, 0], idx[:, 1]].all())

    def string_pull(self, pts: FloatArray) -> FloatArray:
        """Shorten a polyline ``(K, 2)``: skip ahead to the farthest vertex still in straight free sight.

        Scans forward and stops at the first vertex out of sight, so it costs O(K) sight checks; the result is
        never longer than the input and stays in free space.
        """
        if len(pts) <= 2:
            return pts
        out = [pts[0]]
        i = 0
        while i < len(pts) - 1:
            j = i + 1
            while j + 1 < len(pts) and self.line_free(pts[i], pts[j + 1]):
                j += 1
            out.append(pts[j])
            i = j
        return np.asarray(out)


def polyline_length(pts: FloatArray) -> float:
    """Length in metres of a polyline ``(K, 2)``."""
    return float(np.hypot(*np.diff(pts, axis=0).T).sum()) if len(pts) > 1 else 0.0
