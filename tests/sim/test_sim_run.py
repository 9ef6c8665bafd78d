import numpy as np

from retailmap.documents.route import read_route
from retailmap.documents.truth import read_truth
from retailmap.upload.bundle import read_bundle
from retailmap.upload.rosbag import read_bag


def test_run_completes_and_truth_has_trajectory(model_run):
    """The robot finishes its route (around the box) and the truth file gains the run with its trajectory."""
    doc = read_truth(model_run["truth"])
    run = doc["run"]
    assert run["completed"] is True and run["stop_reason"] is None and run["events"] == []
    assert run["waypoints_passed"] >= 0.97 and run["pose_noise"] == "typical"
    cov = run["coverage"]
    product_sides = {s["id"] for s in doc["sides"] if s["departments"]}
    assert {c["side_id"] for c in cov["per_side"]} == product_sides and cov["sides_total"] == len(product_sides)
    assert cov["sides_filmed"] == cov["sides_total"]  # the whole route driven: every side filmed
    assert min(c["filmed_fraction"] for c in cov["per_side"]) >= 0.9
    traj = np.array(run["trajectory"]["poses"])
    route = read_route(model_run["route"])
    # the robot passes within 0.3 m of every shelf side's middle: it filmed every side it was asked to
    for seg in route["segments"]:
        mid = 0.5 * (np.array(seg["start"]) + np.array(seg["end"]))
        assert np.hypot(*(traj[:, :2] - mid).T).min() < 0.3
    box = np.array(doc["obstacle"]["center"])
    assert np.hypot(*(traj[:, :2] - box).T).min() > 0.15 + 0.2  # never drove into the box


def test_bundle_and_bag_hold_the_same_run(model_run):
    """The bundle and the bag read back to the same poses, scans and frames (within compression error)."""
    a, b = read_bundle(model_run["bundle"]), read_bag(model_run["bag"])
    assert a.frame_count == b.frame_count > 100
    np.testing.assert_allclose(a.frame_stamps, b.frame_stamps, atol=1e-6)
    np.testing.assert_allclose(a.poses.poses, b.poses.poses, atol=1e-4)
    np.testing.assert_allclose(a.scans.ranges, b.scans.ranges, atol=1e-3)
    for fa, fb in zip(a.frames(), b.frames(), strict=True):
        if fa.index % 40 == 0:
            diff = np.abs(fa.image.astype(int) - fb.image.astype(int)).mean()
            assert diff < 6.0
