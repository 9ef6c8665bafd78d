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
    """

    name: str
    n_vertices: int
    tails: NDArray[np.int64]
    heads: NDArray[np.int64]
    costs: NDArray[np.int64]
    required: NDArray[np.bool_]
    component_sizes: tuple[int, ...]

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
        On a missing file, a non-integer field, a wrong number of arcs or component sizes, a vertex out of
        range, a negative cost or a status other than 0/1.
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
    if len(rest) != n_comp + 4 * n_arcs:
        raise InstanceFormatError(
            f"{p}: expected {n_comp} component sizes and {n_arcs} arcs of 4 fields "
            f"({n_comp + 4 * n_arcs} numbers), found {len(rest)}"
        )
    sizes = tuple(v for _, v in rest[:n_comp])
    if sum(sizes) != n_req_vertices:
        raise InstanceFormatError(f"{p}: component sizes sum to {sum(sizes)}, header says {n_req_vertices}")
    arcs = np.asarray([v for _, v in rest[n_comp:]], dtype=np.int64).reshape(n_arcs, 4)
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
    instance = DrppInstance(
        name=p.name,
        n_vertices=n_vertices,
        tails=np.ascontiguousarray(arcs[:, 0]) - 1,
        heads=np.ascontiguousarray(arcs[:, 1]) - 1,
        costs=np.ascontiguousarray(arcs[:, 2]),
        required=np.ascontiguousarray(arcs[:, 3]) == 1,
        component_sizes=sizes,
    )
    for arr in (instance.tails, instance.heads, instance.costs, instance.required):
        arr.setflags(write=False)
    log.debug("read %s: %d vertices, %d arcs, %d required", p, n_vertices, n_arcs, int(instance.required.sum()))
    return instance
