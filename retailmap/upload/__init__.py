"""Uploaded robot runs: in-memory records, camera calibration files, bundle folder and rosbag readers/writers.

The camera geometry itself (:class:`~retailmap.camera.CameraModel`, shelf planes) is sensor geometry and lives in
:mod:`retailmap.camera` and :mod:`retailmap.planes`.

The input contract of processing is documented in ``docs/upload_format.md``. :func:`read_upload` opens either
form by looking at the path.
"""

from .any_upload import read_upload as read_upload
from .bag_topics import BagFrameIds as BagFrameIds
from .bag_topics import BagTopics as BagTopics
from .bundle import read_bundle as read_bundle
from .bundle_writer import write_bundle as write_bundle
from .camera_io import load_camera_yaml as load_camera_yaml
from .camera_io import save_camera_yaml as save_camera_yaml
from .ingest import IngestParams as IngestParams
from .ingest import SkipReason as SkipReason
from .ingest import iter_frames as iter_frames
from .ingest import plan_frames as plan_frames
from .records import Frame as Frame
from .records import PoseTrack as PoseTrack
from .records import ScanSet as ScanSet
from .records import Upload as Upload
from .rosbag import read_bag as read_bag
from .rosbag import write_bag as write_bag
