"""Product recognition (docs/design.md section 5): template library, NBNN / Local NBNN matching, voting, detections.

Typical use::

    catalog = load_catalog("planogram_db/store")
    params = RecognitionParams()
    library = build_library(catalog, params, pixels_per_metre=fx / shelf_distance_m)
    detections = recognize(frame_bgr, library, params)
"""

from .detect import Recognition as Recognition
from .detect import rank_classes as rank_classes
from .detect import recognize as recognize
from .detect import recognize_frame as recognize_frame
from .library import build_library as build_library
from .params import Backend as Backend
from .params import Method as Method
from .params import RecognitionParams as RecognitionParams
from .records import Detection as Detection
from .records import TemplateLibrary as TemplateLibrary
from .records import Timings as Timings

__all__ = [
    "Backend",
    "Detection",
    "Method",
    "Recognition",
    "RecognitionParams",
    "TemplateLibrary",
    "Timings",
    "build_library",
    "rank_classes",
    "recognize",
    "recognize_frame",
]
