"""ROS ``map_server`` / nav2 occupancy-grid maps: YAML + PGM/PNG, loaded and saved as ROS does.

The YAML keys are ``image``, ``resolution``, ``origin`` ``[x, y, yaw]``, ``negate``, ``occupied_thresh``,
``free_thresh`` and optionally ``mode`` (``trinary`` default, ``scale``, ``raw``). A grey value ``x`` becomes the
occupancy probability ``p = (255 - x) / 255`` (``x / 255`` when ``negate``); ``p > occupied_thresh`` is occupied,
``p < free_thresh`` free, anything else unknown. Colour images are averaged over their colour channels, as
map_server does. Row 0 of the image is the top of the map; :class:`retailmap.geometry.GridFrame` places it.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt
import yaml

from .errors import MapFormatError
from .geometry import GridFrame, Pose2D
from .inputs import MAX_MAP_CELLS, check_image_pixels, load_yaml

log = logging.getLogger(__name__)

#: Cell values of :attr:`OccupancyGrid.data`, as in ROS ``nav_msgs/OccupancyGrid``.
FREE, OCCUPIED, UNKNOWN = 0, 100, -1

#: Accepted cell sizes in metres: finer than 1 mm or coarser than 10 m is not a store map (and 1e-9 m would make
#: every metre-sized kernel billions of cells wide).
MIN_RESOLUTION_M, MAX_RESOLUTION_M = 1e-3, 10.0


class MapMode(Enum):
    """How grey values become cell values (map_server ``mode``)."""

    TRINARY = "trinary"
    SCALE = "scale"
    RAW = "raw"


@dataclass(frozen=True, slots=True)
class OccupancyGrid:
    """A store map: cell values and their placement in the map frame.

    Attributes
    ----------
    data
        ``(H, W) int8`` cell values in image order (row 0 at the top): 0 free, 100 occupied, -1 unknown, and
        in ``scale`` / ``raw`` mode values in between.
    frame
        Where the grid lies in the map frame.
    occupied_thresh, free_thresh
        The thresholds the map was read with, kept for saving.
    name
        A human-readable name (the YAML file stem).
    """

    data: npt.NDArray[np.int8]
    frame: GridFrame
    occupied_thresh: float = 0.65
    free_thresh: float = 0.25
    name: str = "map"

    def __post_init__(self) -> None:
        if self.data.shape != (self.frame.height, self.frame.width):
            raise ValueError(f"data shape {self.data.shape} does not match frame {self.frame}")

    @property
    def resolution(self) -> float:
        """Cell size in metres."""
        return self.frame.resolution

    @property
    def occupied(self) -> npt.NDArray[np.bool_]:
        """``(H, W)`` mask of occupied cells (value > 50 in scale mode, as costmaps read it)."""
        return np.asarray(self.data > 50)

    @property
    def free(self) -> npt.NDArray[np.bool_]:
        """``(H, W)`` mask of free cells (value 0 ... 50, not unknown)."""
        return np.asarray((self.data >= 0) & (self.data <= 50))

    @property
    def unknown(self) -> npt.NDArray[np.bool_]:
        """``(H, W)`` mask of unknown cells."""
        return np.asarray(self.data < 0)


def _require(doc: dict[str, Any], key: str, path: Path) -> Any:
    if key not in doc:
        raise MapFormatError(f"{path}: missing key '{key}'")
    return doc[key]


def _number(value: Any, key: str, path: Path) -> float:
    if isinstance(value, bool):
        raise MapFormatError(f"{path}: '{key}' must be a number, got {value!r}")
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise MapFormatError(f"{path}: '{key}' must be a number, got {value!r}") from None
    if not math.isfinite(out):
        raise MapFormatError(f"{path}: '{key}' must be finite, got {value!r}")
    return out


def grey_to_cells(
    grey: npt.NDArray[Any],
    *,
    negate: bool,
    occupied_thresh: float,
    free_thresh: float,
    mode: MapMode = MapMode.TRINARY,
    alpha: npt.NDArray[Any] | None = None,
) -> npt.NDArray[np.int8]:
    """Convert grey values ``(H, W)`` in ``[0, 255]`` to ``int8`` cell values exactly as nav2's map_io does.

    Notes
    -----
    ``p = (255 - x) / 255`` (or ``x / 255`` with ``negate``). Trinary: 100 if ``p > occupied_thresh``, 0 if
    ``p < free_thresh``, else -1. Scale: the same ends, and in between ``rint(100 (p - free) / (occ - free))``;
    a transparent pixel (alpha < 255) is unknown. Raw: the grey value itself, 255 read as unknown.
    """
    if mode is MapMode.RAW:
        raw = np.rint(grey).astype(np.int16)
        return np.where(raw > 100, UNKNOWN, raw).astype(np.int8)
    p = np.array(grey, dtype=np.float32)  # one float32 copy, worked on in place (memory: 5 bytes per cell)
    if not negate:
        np.subtract(255.0, p, out=p)
    p /= 255.0
    out = np.full(grey.shape, UNKNOWN, dtype=np.int8)
    if mode is MapMode.SCALE:
        mid = np.rint((p - free_thresh) / (occupied_thresh - free_thresh) * 100.0)
        out = np.clip(mid, 0, 100).astype(np.int8)
        if alpha is not None:
            out[alpha < 255] = UNKNOWN
    out[p > occupied_thresh] = OCCUPIED
    out[p < free_thresh] = FREE
    return out


def load_map(yaml_path: str | Path) -> OccupancyGrid:
    """Load a map_server YAML and its image.

    Parameters
    ----------
    yaml_path
        The ``.yaml`` file; its ``image`` is resolved relative to the YAML's folder.

    Returns
    -------
    OccupancyGrid
        The map, cells in image order.

    Raises
    ------
    MapFormatError
        If the YAML or image is missing, unreadable or has invalid fields.
    """
    path = Path(yaml_path)
    if not path.exists():
        raise MapFormatError(f"{path}: map YAML not found")
    doc = load_yaml(path, error=MapFormatError)  # aliases refused: an alias bomb cannot expand
    if not isinstance(doc, dict):
        raise MapFormatError(f"{path}: expected a mapping of map_server keys")
    image_name = _require(doc, "image", path)
    resolution = _number(_require(doc, "resolution", path), "resolution", path)
    if not MIN_RESOLUTION_M <= resolution <= MAX_RESOLUTION_M:
        raise MapFormatError(
            f"{path}: 'resolution' must be between {MIN_RESOLUTION_M} and {MAX_RESOLUTION_M} m per cell, "
            f"got {resolution}"
        )
    origin = _require(doc, "origin", path)
    if not isinstance(origin, list | tuple) or len(origin) != 3:
        raise MapFormatError(f"{path}: 'origin' must be [x, y, yaw], got {origin!r}")
    ox, oy, oyaw = (_number(v, "origin", path) for v in origin)
    negate_value = _number(doc.get("negate", 0), "negate", path)
    if negate_value not in (0.0, 1.0):
        raise MapFormatError(f"{path}: 'negate' must be 0 or 1, got {doc.get('negate')!r}")
    negate = bool(negate_value)
    occ = _number(doc.get("occupied_thresh", 0.65), "occupied_thresh", path)
    free = _number(doc.get("free_thresh", 0.25), "free_thresh", path)
    if not 0.0 <= free <= occ <= 1.0:
        raise MapFormatError(f"{path}: need 0 <= free_thresh <= occupied_thresh <= 1, got {free}, {occ}")
    try:
        mode = MapMode(str(doc.get("mode", "trinary")).lower())
    except ValueError:
        raise MapFormatError(f"{path}: unknown mode {doc.get('mode')!r} (trinary, scale, raw)") from None

    if not isinstance(image_name, str) or not image_name.strip():
        raise MapFormatError(f"{path}: 'image' must be a file name, got {image_name!r}")
    image_path = (path.parent / image_name).resolve()
    if not image_path.is_file():
        raise MapFormatError(f"{path}: image '{image_name}' not found")
    # the header first: a PGM claiming 100000 x 100000 must not reach the decoder
    check_image_pixels(image_path, MAX_MAP_CELLS, error=MapFormatError, what="map image")
    try:
        img = cv2.imread(str(image_path), cv2.IMREAD_UNCHANGED)
    except cv2.error:
        img = None
    if img is None or img.size == 0:
        raise MapFormatError(f"{image_path}: not a readable image")
    if img.shape[0] * img.shape[1] > MAX_MAP_CELLS:  # a format whose header was not read
        raise MapFormatError(f"{image_path}: {img.shape[1]} x {img.shape[0]} cells, more than {MAX_MAP_CELLS}")
    if img.dtype == np.uint16:
        img = (img // 257).astype(np.uint8) + ((img % 257) >= 129)
    alpha = None
    if img.ndim == 3:
        if img.shape[2] == 4:
            alpha = img[:, :, 3]
        grey = img[:, :, :3].mean(axis=2, dtype=np.float32)
    else:
        grey = img
    data = grey_to_cells(grey, negate=negate, occupied_thresh=occ, free_thresh=free, mode=mode, alpha=alpha)
    frame = GridFrame(resolution, Pose2D(ox, oy, oyaw), int(data.shape[0]), int(data.shape[1]))
    log.debug("loaded %s: %d x %d cells at %.3f m", path, frame.width, frame.height, resolution)
    return OccupancyGrid(data, frame, occ, free, name=path.stem)


def save_map(grid: OccupancyGrid, yaml_path: str | Path) -> Path:
    """Save a map as trinary PGM + YAML beside it (what ``map_saver`` writes).

    Free cells are written 254, occupied 0, unknown 205; scale-mode values in between are thresholded at 50.
    The thresholds written are map_saver's (0.65 / 0.196), which read those three grey values back exactly,
    whatever thresholds the grid was loaded with. Returns the YAML path.
    """
    path = Path(yaml_path)
    path.parent.mkdir(parents=True, exist_ok=True)
    image_path = path.with_suffix(".pgm")
    pixels = np.full(grid.data.shape, 205, dtype=np.uint8)
    pixels[grid.free] = 254
    pixels[grid.occupied] = 0
    if not cv2.imwrite(str(image_path), pixels):
        raise MapFormatError(f"{image_path}: could not write image")
    o = grid.frame.origin
    doc = {
        "image": image_path.name,
        "mode": "trinary",
        "resolution": float(grid.resolution),
        "origin": [float(o.x), float(o.y), float(o.yaw)],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path
