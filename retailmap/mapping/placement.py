"""Detections of one frame placed on the shelf side it looks at: map point, metres along the side, level."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt

from ..camera import CameraModel
from ..geometry import Pose2D
from ..recognition.records import Detection
from .projection import FrameView, ProjectionParams, project_pixels
from .virtual_map import PlacedDetection


def probs_vector(det: Detection, index: Mapping[str, int], n: int) -> npt.NDArray[np.float64]:
    """``(n,)`` probabilities over the catalog's products from a detection's top-k pairs, renormalized."""
    v = np.zeros(n)
    for pid, p in det.probs:
        if pid in index:
            v[index[pid]] += p
    s = v.sum()
    return v / s if s > 0 else v


def place_detections(
    detections: Sequence[Detection],
    camera: CameraModel,
    pose: Pose2D,
    view: FrameView,
    frame: int,
    product_index: Mapping[str, int],
    params: ProjectionParams,
) -> list[PlacedDetection]:
    """Project the detections of frame ``frame`` onto ``view``'s side.

    Parameters
    ----------
    detections
        Boxes in the frame's pixels (cut-off products at the image border already dropped:
        :meth:`~retailmap.recognition.rescale.ScaleWindow.unscale`).
    camera, pose, view
        The camera, the robot pose at the frame's time and the side in view (its laser-placed face plane).
    frame
        Frame index, kept on each placed detection.
    product_index
        Catalog position of every product id (the order of the probability vectors).
    params
        Projection tolerances and shelf levels.

    Returns
    -------
    list of PlacedDetection
        The detections whose pixel ray meets the face (within ``params.along_margin_m`` of its ends).
    """
    keep = list(detections)
    if not keep:
        return []
    px = np.array([d.centre for d in keep])
    pts, along, level, ok = project_pixels(camera, pose, view, px, params)
    n = len(product_index)
    return [
        PlacedDetection(
            view.side.id, float(along[i]), int(level[i]), pts[i, :2].copy(), probs_vector(d, product_index, n), frame
        )
        for i, d in enumerate(keep)
        if ok[i]
    ]
