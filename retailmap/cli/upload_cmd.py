"""``retailmap upload-info UPLOAD``: check an uploaded run (bundle folder or bag) before processing it."""

from __future__ import annotations

import argparse
import json

from ..upload.any_upload import read_upload, summarize_upload
from ..upload.bag_topics import BagTopics


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``upload-info`` subcommand."""
    d = BagTopics()
    p = sub.add_parser(
        "upload-info",
        help="check and summarize an uploaded robot run (bundle folder or rosbag2/ROS1 bag)",
        description=(
            "Read an upload exactly as processing does (see docs/upload_format.md) and print a JSON summary: "
            "frames, poses and scans with their time spans, the camera, and how many frames fall outside the "
            "pose track. Bad uploads give a one-line error and exit code 2."
        ),
    )
    p.add_argument("upload", help="bundle folder, rosbag2 folder (or its .mcap file), or ROS1 .bag")
    p.add_argument("--decode", action="store_true", help="decode every frame to prove the video is complete")
    p.add_argument("--image-topic", default=d.image, help=f"bag image topic (default {d.image})")
    p.add_argument("--camera-info-topic", default=d.camera_info, help=f"(default {d.camera_info})")
    p.add_argument("--pose-topic", default=d.pose, help=f"(default {d.pose})")
    p.add_argument("--scan-topic", default=d.scan, help=f"(default {d.scan})")
    p.add_argument("--tf-static-topic", default=d.tf_static, help=f"(default {d.tf_static})")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the summary of one upload."""
    topics = BagTopics(args.image_topic, args.camera_info_topic, args.pose_topic, args.scan_topic, args.tf_static_topic)
    upload = read_upload(args.upload, topics=topics)
    print(json.dumps(summarize_upload(upload, decode_frames=args.decode), indent=2))
    return 0
