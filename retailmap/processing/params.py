"""Parameters of the processing job: its own (``[process]``) and every stage's, bundled for ``process_run``."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..config import check
from ..localization import ScanMatchParams
from ..mapping.coverage import CoverageParams
from ..mapping.departments import SegmentationParams
from ..mapping.projection import ProjectionParams
from ..mapping.virtual_map import VirtualMapParams
from ..recognition.params import RecognitionParams
from ..shelves import ShelfParams
from ..upload.ingest import IngestParams


@dataclass(frozen=True, slots=True)
class ProcessParams:
    """Settings of the processing job (TOML table ``[process]``; the stages have their own tables).

    Attributes
    ----------
    edge_margin_frac
        Detections whose centre lies within this fraction of the recognized image's width of its left or right
        edge are dropped: the product is cut off and its centre unreliable; a neighbouring frame sees it whole.
    workers
        Recognition workers (1 = in this process).
    pool
        ``"processes"``: each worker is a process holding its own copy of the template library and its index;
        ``"threads"`` (the default): threads of the main process sharing one copy, the memory of one index
        instead of one per worker, and no worker start-up, library loading or frame pickling (model store seed
        0 with 2 workers: 0.87x the CPU seconds of processes, same detections; ``benchmarks/RESULTS.md``).
    rescale_tolerance
        A frame whose face depth differs from the shelf offset by more than this fraction is resized by
        depth / offset before recognition, so products show at the library's scale (a far frame's central
        window is enlarged, a near frame shrunk: :func:`~retailmap.recognition.rescale.to_library_scale`).
    max_rescale
        Frames that would need a larger factor (or smaller than its inverse) are skipped as ``off_scale``: too
        far for the products to be resolved, or too near to be seen whole.
    not_filmed_min_m
        Unfilmed stretches of a side at least this long are cut out of its departments and shown as "not
        filmed"; shorter gaps between views are bridged by the segmentation.
    min_views
        Frame selection (:func:`~retailmap.processing.selection.select_frames`): frames are recognized at most
        1 / ``min_views`` of a frame's shelf footprint apart, so every stretch of a side is in about this many
        recognized frames; the frames between are spared (used for coverage, not recognized). 0 recognizes
        every usable frame (the default). Measured on the model store at 4 frames/s
        (``benchmarks/tune_selection.py``, seeds 0 and 1): 2 recognizes a third of the frames but an object
        needs two views (the virtual map's ``min_observations``), so products with one missed view drop out
        (object recall 73-76 %) and on seed 1 the department length error rose from 0.84 % to 6.6 % (worst
        department 15 %); held out, seeds 3, 5 and 947 went to 5.0 / 13.4 / 7.7 % (worst department 17-40 %);
        1.5 and 1 are worse. It pays only where products stay in view for more frames (slower drive, higher
        frame rate).
    """

    edge_margin_frac: float = 0.08
    workers: int = 2
    rescale_tolerance: float = 0.1
    max_rescale: float = 2.0
    not_filmed_min_m: float = 0.3
    min_views: float = 0.0
    pool: str = "threads"

    def __post_init__(self) -> None:
        check(0 <= self.edge_margin_frac < 0.5, "edge_margin_frac must be in [0, 0.5)")
        check(self.workers >= 1, "workers must be >= 1")
        check(self.rescale_tolerance >= 0, "rescale_tolerance must be >= 0")
        check(self.max_rescale >= 1, "max_rescale must be >= 1")
        check(self.not_filmed_min_m >= 0, "not_filmed_min_m must be >= 0")
        check(0 <= self.min_views <= 100, "min_views must be in [0, 100]")
        check(self.pool in ("processes", "threads"), f"pool must be 'processes' or 'threads', got {self.pool!r}")


@dataclass(frozen=True, slots=True)
class StageParams:
    """Every stage's parameters, as one bundle for :func:`process_run`."""

    process: ProcessParams = field(default_factory=ProcessParams)
    ingest: IngestParams = field(default_factory=IngestParams)
    shelves: ShelfParams = field(default_factory=ShelfParams)
    recognition: RecognitionParams = field(default_factory=RecognitionParams)
    projection: ProjectionParams = field(default_factory=ProjectionParams)
    virtual_map: VirtualMapParams = field(default_factory=VirtualMapParams)
    segmentation: SegmentationParams = field(default_factory=SegmentationParams)
    scan_match: ScanMatchParams = field(default_factory=ScanMatchParams)
    coverage: CoverageParams = field(default_factory=CoverageParams)
