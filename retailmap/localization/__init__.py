"""Localization: correct a run's recorded poses by registering its laser scans to the store map."""

from .icp import ScanMatch as ScanMatch
from .icp import ScanMatchParams as ScanMatchParams
from .icp import match_scan as match_scan
from .track import PoseError as PoseError
from .track import TrackCorrection as TrackCorrection
from .track import TrackParams as TrackParams
from .track import correct_track as correct_track
from .track import pose_error as pose_error
from .walls import WallModel as WallModel
from .walls import scan_points as scan_points
from .walls import wall_model as wall_model
