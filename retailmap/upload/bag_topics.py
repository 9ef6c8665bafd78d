"""Topic and tf frame names of an upload bag, and the stamp conversion both directions share."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class BagTopics:
    """Topic names of an upload bag."""

    image: str = "/camera/image_raw/compressed"
    camera_info: str = "/camera/camera_info"
    pose: str = "/amcl_pose"
    scan: str = "/scan"
    tf_static: str = "/tf_static"


@dataclass(frozen=True, slots=True)
class BagFrameIds:
    """tf frame names used when writing a bag."""

    map: str = "map"
    base: str = "base_link"
    camera: str = "camera_optical_frame"
    laser: str = "laser"


def stamp_to_ns(t: float) -> int:
    """Seconds (float) to integer nanoseconds, rounded."""
    return round(t * 1e9)


def stamp_to_seconds(sec: int, nanosec: int) -> float:
    """Convert a ROS ``builtin_interfaces/Time`` to float seconds."""
    return float(sec) + float(nanosec) * 1e-9


#: The topics the simulator writes and processing reads by default.
DEFAULT_TOPICS = BagTopics()
#: The tf frame names the simulator writes.
DEFAULT_FRAME_IDS = BagFrameIds()
