"""Planograms: the plan of what stands where, ``planogram_db/<store>/planogram.csv``.

One row per run of facings of one product on one shelf level::

    side_id,start_m,end_m,level,product_id,facings,department_id

``side_id`` is the shelf side (as ``departments.json`` numbers them), ``start_m`` / ``end_m`` metres along it
from its ``face_start``, ``level`` the shelf level (0 = lowest), ``facings`` how many adjacent copies of the
product fill the interval, ``department_id`` the department the plan puts there (may be empty). Optional
``x0, y0, x1, y1`` are the map positions of the interval's ends on the shelf face: with them a planogram is
placed by geometry, whatever numbering of sides it was written with. The simulator
writes the planogram of every store it generates (its stocking), and a revisit carries the plan of the store
before its changes.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from .errors import PlanogramError

COLUMNS = ("side_id", "start_m", "end_m", "level", "product_id", "facings", "department_id", "x0", "y0", "x1", "y1")
REQUIRED = COLUMNS[:6]


@dataclass(frozen=True, slots=True)
class PlanogramRow:
    """``facings`` facings of ``product_id`` on ``[start_m, end_m]`` of side ``side_id``, shelf ``level``."""

    side_id: int
    start_m: float
    end_m: float
    level: int
    product_id: str
    facings: int
    department_id: str = ""
    ends: tuple[float, float, float, float] | None = None

    @property
    def facing_m(self) -> float:
        """Width of one facing."""
        return (self.end_m - self.start_m) / self.facings


def read_planogram(path: str | Path) -> tuple[PlanogramRow, ...]:
    """Read and check a ``planogram.csv``.

    Raises
    ------
    PlanogramError
        Naming the file and line: missing file or column, a number that is not one, an empty interval.
    """
    src = Path(path)
    rows: list[PlanogramRow] = []
    try:
        with src.open(newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            missing = [c for c in REQUIRED if c not in (reader.fieldnames or [])]
            if missing:
                raise PlanogramError(f"{src}: missing column(s) {', '.join(missing)}")
            for i, rec in enumerate(reader, start=2):
                try:
                    xy = [rec.get(k) or "" for k in ("x0", "y0", "x1", "y1")]
                    ends = (float(xy[0]), float(xy[1]), float(xy[2]), float(xy[3])) if all(xy) else None
                    row = PlanogramRow(int(rec["side_id"]), float(rec["start_m"]), float(rec["end_m"]),
                                       int(rec["level"]), rec["product_id"].strip(), int(rec["facings"]),
                                       (rec.get("department_id") or "").strip(), ends)  # fmt: skip
                except (TypeError, ValueError):
                    raise PlanogramError(
                        f"{src}:{i}: side_id, level, facings must be integers, start_m/end_m numbers"
                    ) from None
                if not row.product_id or row.end_m <= row.start_m or row.facings < 1 or row.level < 0:
                    raise PlanogramError(f"{src}:{i}: needs a product id, end_m > start_m, facings >= 1, level >= 0")
                rows.append(row)
    except FileNotFoundError:
        raise PlanogramError(f"{src}: planogram not found") from None
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise PlanogramError(f"{src}: cannot read ({exc})") from None
    if not rows:
        raise PlanogramError(f"{src}: no rows")
    return tuple(rows)


def write_planogram(rows: Iterable[PlanogramRow], path: str | Path) -> Path:
    """Write rows as ``planogram.csv`` (sorted by side, level, start)."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    with out.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(COLUMNS)
        for r in sorted(rows, key=lambda r: (r.side_id, r.level, r.start_m)):
            xy = ["", "", "", ""] if r.ends is None else [f"{v:.4f}" for v in r.ends]
            w.writerow([r.side_id, f"{r.start_m:.4f}", f"{r.end_m:.4f}", r.level, r.product_id, r.facings,
                        r.department_id, *xy])  # fmt: skip
    return out
