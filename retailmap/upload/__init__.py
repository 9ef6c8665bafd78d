"""Uploaded robot runs: camera model, in-memory records, bundle folder and rosbag readers/writers."""
