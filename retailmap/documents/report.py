"""The run report ``report.json`` of a processed run (``RUN_DIR``): what went in, what was used, how long it took.

Schema, version 3::

    {
      "version": 3,
      "inputs": {"upload", "map", "catalog", "truth"},   paths as given (truth may be null)
      "frames": {"total", "used", "skipped": {reason: count}, "rescaled", "recognized"},
                                           used frames are usable (coverage counts them); ``recognized`` of
                                           them went through recognition (absent before version 3)
      "detections": int,                   detections placed on shelf sides
      "objects": int,                      virtual objects after segmentation
      "sides_with_departments": int, "sides_total": int,
      "timings_s": {"library", "frames"},  seconds to build/load the template library, to recognize the frames
      "frames_per_second": float or null,  used frames / frame seconds
      "workers": int,
      "stages_s": {"decode", "admission", "sift", "search", "voting", "verification", "placement",
                   "segmentation", "rendering", "library", "localization", "coverage", "wall"},
                                           seconds per stage: main-process stages are wall seconds, the
                                           recognition stages (sift .. verification) are summed over the
                                           workers; ``wall`` is the whole job (absent in version 2)
      "localization": {...},               scan matching summary (``{"scan_matching": false}`` when off)
      "coverage": {"sides_total", "sides_filmed", "per_side": [{"side_id", "filmed_fraction"}]},
      "warnings": [str],                   a degraded run says so here
      "metrics": {...},                    only when truth was given (:mod:`retailmap.processing.evaluate`)
      "seconds": float                     the whole job
    }

Version 1 (no ``version`` key) spelled two metrics keys ``recognised_objects_ratio`` and
``localisation_error_m``; version 2 had no ``stages_s``; :func:`read_report` reads all three versions.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from ..errors import InputError

VERSION = 3
_READABLE = (1, 2, VERSION)
_OLD_METRIC_KEYS = {
    "recognised_objects_ratio": "recognized_objects_ratio",
    "localisation_error_m": "localization_error_m",
}


@dataclass(frozen=True, slots=True)
class ReportInputs:
    """The job's inputs, as given."""

    upload: str
    map: str
    catalog: str
    truth: str | None = None


@dataclass(frozen=True, slots=True)
class FrameCounts:
    """Every frame of the upload is used or skipped for one reason: ``used + sum(skipped) == total``."""

    total: int
    used: int
    skipped: dict[str, int]
    rescaled: int = 0
    recognized: int | None = None
    """Used frames that went through recognition (the others were spared: their stretch of shelf is seen by
    enough recognized frames); ``None`` in reports before version 3 (every used frame was recognized)."""


@dataclass(frozen=True, slots=True)
class StageTimings:
    """Seconds per stage of one processing job (``stages_s``).

    Attributes
    ----------
    decode, admission
        Main process: reading video frames; poses, side in view, blur and scale checks, rescaling and frame
        selection.
    sift, search, voting, verification
        Recognition, summed over the worker processes (with 2 workers up to twice the wall time they took).
    placement, segmentation, rendering
        Main process: detections onto sides, the virtual map and the department DP, files and images.
    library, localization, coverage
        Main process: building / loading the template library, scan-to-map registration, filmed fractions.
    wall
        The whole job, start to end.
    """

    decode: float = 0.0
    admission: float = 0.0
    sift: float = 0.0
    search: float = 0.0
    voting: float = 0.0
    verification: float = 0.0
    placement: float = 0.0
    segmentation: float = 0.0
    rendering: float = 0.0
    library: float = 0.0
    localization: float = 0.0
    coverage: float = 0.0
    wall: float = 0.0

    def to_json(self) -> dict[str, float]:
        """Seconds per stage, rounded to the millisecond, in pipeline order."""
        return {f.name: round(getattr(self, f.name), 3) for f in fields(self)}

    @classmethod
    def from_json(cls, doc: dict[str, Any]) -> StageTimings:
        """Read ``stages_s`` (unknown keys refused with ``TypeError``)."""
        return cls(**{k: float(v) for k, v in doc.items()})


@dataclass(frozen=True, slots=True)
class RunReport:
    """The content of ``report.json`` (schema in the module docstring)."""

    inputs: ReportInputs
    frames: FrameCounts
    detections: int
    objects: int
    sides_with_departments: int
    sides_total: int
    timings_s: dict[str, float]
    frames_per_second: float | None
    workers: int
    localization: dict[str, Any] | None = None
    coverage: dict[str, Any] | None = None
    warnings: tuple[str, ...] = ()
    metrics: dict[str, Any] | None = None
    seconds: float | None = None
    stages_s: StageTimings | None = None
    version: int = field(default=VERSION)

    def to_json(self) -> dict[str, Any]:
        """The JSON-ready document (``metrics`` only when present)."""
        frames: dict[str, Any] = {
            "total": self.frames.total,
            "used": self.frames.used,
            "skipped": dict(sorted(self.frames.skipped.items())),
            "rescaled": self.frames.rescaled,
        }
        if self.frames.recognized is not None:
            frames["recognized"] = self.frames.recognized
        doc: dict[str, Any] = {
            "version": self.version,
            "inputs": {
                "upload": self.inputs.upload,
                "map": self.inputs.map,
                "catalog": self.inputs.catalog,
                "truth": self.inputs.truth,
            },
            "frames": frames,
            "detections": self.detections,
            "objects": self.objects,
            "sides_with_departments": self.sides_with_departments,
            "sides_total": self.sides_total,
            "timings_s": dict(self.timings_s),
            "frames_per_second": self.frames_per_second,
            "workers": self.workers,
        }
        if self.stages_s is not None:
            doc["stages_s"] = self.stages_s.to_json()
        if self.localization is not None:
            doc["localization"] = self.localization
        if self.coverage is not None:
            doc["coverage"] = self.coverage
        doc["warnings"] = list(self.warnings)
        if self.metrics is not None:
            doc["metrics"] = self.metrics
        if self.seconds is not None:
            doc["seconds"] = self.seconds
        return doc


def report_from_json(doc: dict[str, Any]) -> RunReport:
    """Build a :class:`RunReport` from a version 1, 2 or 3 document (version 1 metrics keys are renamed).

    Raises
    ------
    KeyError, TypeError
        If a required key is missing or of the wrong type (:func:`read_report` turns them into InputError).
    """
    version = doc.get("version", 1)
    metrics = doc.get("metrics")
    if metrics is not None and version == 1:
        metrics = {_OLD_METRIC_KEYS.get(k, k): v for k, v in metrics.items()}
    fr = doc["frames"]
    inp = doc["inputs"]
    stages = doc.get("stages_s")
    return RunReport(
        inputs=ReportInputs(str(inp["upload"]), str(inp["map"]), str(inp["catalog"]), inp.get("truth")),
        frames=FrameCounts(
            int(fr["total"]),
            int(fr["used"]),
            dict(fr["skipped"]),
            int(fr.get("rescaled", 0)),
            None if fr.get("recognized") is None else int(fr["recognized"]),
        ),
        detections=int(doc["detections"]),
        objects=int(doc["objects"]),
        sides_with_departments=int(doc["sides_with_departments"]),
        sides_total=int(doc["sides_total"]),
        timings_s=dict(doc["timings_s"]),
        frames_per_second=doc.get("frames_per_second"),
        workers=int(doc["workers"]),
        localization=doc.get("localization"),
        coverage=doc.get("coverage"),
        warnings=tuple(doc.get("warnings", ())),
        metrics=metrics,
        seconds=doc.get("seconds"),
        stages_s=None if stages is None else StageTimings.from_json(stages),
        version=VERSION,
    )


def write_report(report: RunReport, path: str | Path) -> Path:
    """Write ``report`` as indented JSON; return the path."""
    out = Path(path)
    out.write_text(json.dumps(report.to_json(), indent=1) + "\n", encoding="utf-8")
    return out


def read_report(path: str | Path) -> RunReport:
    """Read a ``report.json`` of version 1, 2 or 3.

    Raises
    ------
    InputError
        If the file is missing, not JSON, of a newer version or lacks a required key.
    """
    src = Path(path)
    try:
        doc = json.loads(src.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{src}: report not found") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{src}: not valid JSON ({exc})") from None
    if not isinstance(doc, dict) or doc.get("version", 1) not in _READABLE:
        raise InputError(f"{src}: not a report.json of version 1 to {VERSION}")
    try:
        return report_from_json(doc)
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"{src}: malformed report ({exc!r})") from None
