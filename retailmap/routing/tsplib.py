"""Read TSPLIB asymmetric TSP instances (``TYPE: ATSP``, ``EDGE_WEIGHT_FORMAT: FULL_MATRIX``).

The reference instances of docs/design.md section 4 (shared data ``tsplib/*.atsp``) are in this format. Only
explicit full matrices are supported; the numbers of the ``EDGE_WEIGHT_SECTION`` may wrap over any number of
lines.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..errors import InstanceFormatError

__all__ = ["AtspInstance", "read_atsp"]

log = logging.getLogger(__name__)

_SECTION = "EDGE_WEIGHT_SECTION"


@dataclass(frozen=True, slots=True, eq=False)
class AtspInstance:
    """An asymmetric travelling salesman instance.

    Attributes
    ----------
    name
        Instance name (TSPLIB ``NAME``, else the file stem).
    costs
        ``(n, n) int64`` read-only arc costs; ``costs[i, j]`` is the cost of going from ``i`` to ``j``. The
        diagonal is set to 0 and is never used by a tour.
    """

    name: str
    costs: NDArray[np.int64]

    @property
    def n(self) -> int:
        """Number of vertices."""
        return int(self.costs.shape[0])


def read_atsp(path: str | Path) -> AtspInstance:
    """Read a TSPLIB ATSP file with an explicit full matrix.

    Parameters
    ----------
    path
        The ``.atsp`` file.

    Returns
    -------
    AtspInstance
        Its costs, diagonal set to 0 (TSPLIB files put 9999-style placeholders there).

    Raises
    ------
    InstanceFormatError
        If the file is missing, has no ``DIMENSION`` or ``EDGE_WEIGHT_SECTION``, uses another weight format,
        or its section does not hold ``DIMENSION**2`` integers.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="ascii", errors="replace")
    except OSError as exc:
        raise InstanceFormatError(f"{p}: cannot read ({exc.strerror})") from None
    header: dict[str, str] = {}
    lines = text.splitlines()
    body_start = None
    for i, raw in enumerate(lines):
        line = raw.strip()
        if not line:
            continue
        if line.upper().startswith(_SECTION):
            body_start = i + 1
            break
        key, sep, value = line.partition(":")
        if not sep:
            raise InstanceFormatError(f"{p}: line {i + 1}: expected 'KEY: VALUE' in the header, got {line[:40]!r}")
        header[key.strip().upper()] = value.strip()
    if body_start is None:
        raise InstanceFormatError(f"{p}: no {_SECTION}")
    kind = header.get("TYPE", "ATSP").upper()
    if kind not in ("ATSP", "TSP"):
        raise InstanceFormatError(f"{p}: TYPE {kind} is not an ATSP/TSP instance")
    weight_type = header.get("EDGE_WEIGHT_TYPE", "EXPLICIT").upper()
    weight_format = header.get("EDGE_WEIGHT_FORMAT", "FULL_MATRIX").upper()
    if weight_type != "EXPLICIT" or weight_format != "FULL_MATRIX":
        raise InstanceFormatError(
            f"{p}: only EXPLICIT FULL_MATRIX weights are supported, got {weight_type} {weight_format}"
        )
    try:
        n = int(header["DIMENSION"])
    except KeyError:
        raise InstanceFormatError(f"{p}: no DIMENSION in the header") from None
    except ValueError:
        raise InstanceFormatError(f"{p}: DIMENSION {header['DIMENSION']!r} is not an integer") from None
    if n < 1:
        raise InstanceFormatError(f"{p}: DIMENSION {n} < 1")
    tokens: list[str] = []
    for line in lines[body_start:]:
        words = line.split()
        if words and words[0].upper() == "EOF":
            break
        tokens.extend(words)
    if len(tokens) != n * n:
        raise InstanceFormatError(f"{p}: {_SECTION} holds {len(tokens)} numbers, DIMENSION {n} needs {n * n}")
    try:
        values = [int(t) for t in tokens]
    except ValueError:
        bad = next(t for t in tokens if not _is_int(t))
        raise InstanceFormatError(f"{p}: {_SECTION}: {bad!r} is not an integer") from None
    try:
        costs = np.asarray(values, dtype=np.int64).reshape(n, n)
    except OverflowError:
        raise InstanceFormatError(f"{p}: {_SECTION}: a number does not fit a 64-bit integer") from None
    np.fill_diagonal(costs, 0)
    costs.setflags(write=False)
    name = header.get("NAME", p.stem) or p.stem
    log.debug("read %s: %s, n=%d", p, name, n)
    return AtspInstance(name=name, costs=costs)


def _is_int(token: str) -> bool:
    try:
        int(token)
    except ValueError:
        return False
    return True
