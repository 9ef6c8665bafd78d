"""Read directed rural postman (DRPP) instances in the Campos & Savall format.

Format (``data/drpp/README.md``; integers, vertices numbered from 1, fields comma separated and padded with
spaces, CRLF line ends, an optional DOS end-of-file byte ``0x1A``)::

    |V|
    number of vertices incident with required arcs
    |A|                                   (required + non-required arcs)
    number of weakly connected components of the required arcs
    component sizes, comma separated      (may wrap over several lines: a trailing comma continues it)
    tail, head, cost, status              (|A| lines; status 1 = required, 0 = not required)

The same (tail, head) may appear twice: once required, once not required and cheaper.
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..errors import InstanceFormatError

__all__ = ["DrppInstance", "read_drpp"]

log = logging.getLogger(__name__)

_SPLIT = re.compile(r"[,\s]+")
# Shortest paths run in float64 with an epsilon per arc (drpp_walk.graph_paths): exact while every path
# cost stays below 2^52 / |V|^2, and a path costs at most the sum of all arc costs.
_COST_SUM_LIMIT = 2**52
_HEADER = ("vertex count", "required-vertex count", "arc count", "component count")


@dataclass(frozen=True, slots=True, eq=False)
class DrppInstance:
    """A directed rural postman instance: a digraph, some of whose arcs must be serviced.

    Attributes
    ----------
    name
        File name.
    n_vertices
        ``|V|``; vertices are ``0 .. n_vertices - 1`` (the file's numbers minus one).
    tails, heads
        ``(A,) int64`` arc ends.
    costs
        ``(A,) int64`` arc costs (servicing a required arc costs its own cost).
    required
        ``(A,) bool``, which arcs must be serviced.
    component_sizes
        Vertex counts of the weakly connected components of the required arcs, as the file states them.
    warnings
        What was read differently from the header (e.g. an arc count the body does not match).
    """

    name: str
    n_vertices: int
    tails: NDArray[np.int64]
    heads: NDArray[np.int64]
    costs: NDArray[np.int64]
    required: NDArray[np.bool_]
    component_sizes: tuple[int, ...]
    warnings: tuple[str, ...] = ()

    @property
    def n_arcs(self) -> int:
        """Number of arcs, required or not."""
        return int(self.tails.shape[0])

    @property
    def required_arcs(self) -> NDArray[np.int64]:
        """``(R,) int64`` indices of the required arcs, in file order."""
        return np.flatnonzero(self.required).astype(np.int64)

    @property
    def required_cost(self) -> int:
        """Sum of the required arcs' costs (the service part of every route)."""
        return int(self.costs[self.required].sum())


def read_drpp(path: str | Path) -> DrppInstance:
    """Read a Campos-format DRPP file.

    Parameters
    ----------
    path
        The instance file.

    Returns
    -------
    DrppInstance
        Arcs with 0-based vertices.

    Raises
    ------
    InstanceFormatError
        On a missing file, a non-integer field, a body that is not whole arcs of 4 fields, component sizes
        that do not add up, a vertex out of range, a negative cost, a status other than 0/1, or arc costs
        whose sum reaches ``2^52 / |V|^2`` (beyond it shortest paths would not be exact). A header arc count
        the body does not match is read as the body says, with a warning (``DrppInstance.warnings``).
    """
    p = Path(path)
    try:
        text = p.read_bytes().decode("ascii", errors="replace")
    except OSError as exc:
        raise InstanceFormatError(f"{p}: cannot read ({exc.strerror})") from None
    tokens: list[tuple[int, int]] = []  # (line number, value)
    for lineno, raw in enumerate(text.replace("\x1a", "").splitlines(), start=1):
        for word in _SPLIT.split(raw.strip()):
            if not word:
                continue
            try:
                tokens.append((lineno, int(word)))
            except ValueError:
                raise InstanceFormatError(f"{p}: line {lineno}: {word!r} is not an integer") from None
    if len(tokens) < len(_HEADER):
        raise InstanceFormatError(f"{p}: header needs {len(_HEADER)} numbers, file holds {len(tokens)}")
    n_vertices, n_req_vertices, n_arcs, n_comp = (v for _, v in tokens[: len(_HEADER)])
    for what, value in zip(_HEADER, (n_vertices, n_req_vertices, n_arcs, n_comp), strict=True):
        if value < 0:
            raise InstanceFormatError(f"{p}: {what} {value} < 0")
    rest = tokens[len(_HEADER) :]
    warnings: list[str] = []
    body = len(rest) - n_comp
    if body < 0 or body % 4:
        raise InstanceFormatError(
            f"{p}: expected {n_comp} component sizes and then arcs of 4 fields, found {len(rest)} numbers "
            f"({body} after the component sizes, not a multiple of 4)"
        )
    if body // 4 != n_arcs:
        # Published files exist whose header miscounts their arcs: the body is what the file holds.
        warnings.append(f"{p.name}: header says {n_arcs} arcs, the file lists {body // 4}; read as listed")
        log.info("%s", warnings[-1])  # carried in DrppInstance.warnings; the CLI prints it
        n_arcs = body // 4
    sizes = tuple(v for _, v in rest[:n_comp])
    if sum(sizes) != n_req_vertices:
        raise InstanceFormatError(f"{p}: component sizes sum to {sum(sizes)}, header says {n_req_vertices}")
    try:
        arcs = np.asarray([v for _, v in rest[n_comp:]], dtype=np.int64).reshape(n_arcs, 4)
    except OverflowError:
        raise InstanceFormatError(f"{p}: a number does not fit a 64-bit integer") from None
    lines = np.asarray([ln for ln, _ in rest[n_comp:]], dtype=np.int64).reshape(n_arcs, 4)
    one_line_each = bool(np.all(lines == lines[:, :1])) and len(set(lines[:, 0].tolist())) == n_arcs
    if not one_line_each:
        raise InstanceFormatError(f"{p}: each arc must be one line 'tail, head, cost, status'")
    for row, (tail, head, cost, status) in enumerate(arcs.tolist()):
        where = f"{p}: line {int(lines[row, 0])}"
        if not (1 <= tail <= n_vertices and 1 <= head <= n_vertices):
            raise InstanceFormatError(f"{where}: vertex out of range 1..{n_vertices}")
        if cost < 0:
            raise InstanceFormatError(f"{where}: negative cost {cost}")
        if status not in (0, 1):
            raise InstanceFormatError(f"{where}: status {status} is not 0 or 1")
    total = sum(int(c) for c in arcs[:, 2].tolist())
    if total >= _COST_SUM_LIMIT // max(n_vertices, 1) ** 2:
        raise InstanceFormatError(
            f"{p}: arc costs sum to {total}; they must sum to less than 2^52 / |V|^2 = "
            f"{_COST_SUM_LIMIT // max(n_vertices, 1) ** 2} for exact shortest paths and route costs"
        )
    instance = DrppInstance(
        name=p.name,
        n_vertices=n_vertices,
        tails=np.ascontiguousarray(arcs[:, 0]) - 1,
        heads=np.ascontiguousarray(arcs[:, 1]) - 1,
        costs=np.ascontiguousarray(arcs[:, 2]),
        required=np.ascontiguousarray(arcs[:, 3]) == 1,
        component_sizes=sizes,
        warnings=tuple(warnings),
    )
    for arr in (instance.tails, instance.heads, instance.costs, instance.required):
        arr.setflags(write=False)
    log.debug("read %s: %d vertices, %d arcs, %d required", p, n_vertices, n_arcs, int(instance.required.sum()))
    return instance
