"""Seeds whose drives used to fall short (issue 8: 12 passed 43 % of its waypoints, 6 60 %, 947 62 %) now
drive the whole route around the box and film every side with products."""

from __future__ import annotations

import numpy as np
import pytest

from retailmap.camera import CameraModel
from retailmap.routing.plan import plan_route
from retailmap.routing.retrace import retrace_route
from retailmap.shelves.masks import rasterize_polygons
from retailmap.sim import generate_store, preset
from retailmap.sim.controller import ControllerParams, follow_path
from retailmap.sim.drive_truth import true_coverage, waypoint_pass_rate
from retailmap.sim.sensing import costmap_sensor
from retailmap.upload.records import PoseTrack


@pytest.mark.parametrize(
    "seed", [12, pytest.param(6, marks=pytest.mark.slow), pytest.param(947, marks=pytest.mark.slow)]
)
def test_seed_that_used_to_fall_short_drives_its_whole_route(seed: int) -> None:
    """Completed with no stuck event, >= 97 % of the planned waypoints passed, every product side >= 90 % seen."""
    store = generate_store(preset("model"), seed)
    assert store.obstacle is not None
    plan = plan_route(store.grid, rng=0)
    box = (store.obstacle.footprint,)
    route = retrace_route(plan, store.grid, rasterize_polygons(box, store.grid.frame))
    truth = follow_path(route.waypoints, costmap_sensor(store.grid, box), ControllerParams())
    assert truth.completed and truth.events == () and truth.stop_reason is None
    # a static waypoint under the box cannot be passed; everything else is
    assert waypoint_pass_rate(plan.route.waypoints, truth.poses) >= 0.97
    assert waypoint_pass_rate(route.waypoints, truth.poses) >= 0.99
    stamps = np.arange(truth.stamps[0], truth.stamps[-1], 1.0)  # 1 frame/s is enough to see every side
    poses, _ = PoseTrack(truth.stamps, truth.poses).interpolate_many(stamps)
    coverage = true_coverage(store, CameraModel(), poses)
    assert len(coverage) == sum(1 for f in store.faces if f.departments) >= 18
    worst = min(coverage, key=lambda c: c.filmed_fraction)
    assert worst.filmed_fraction >= 0.9, worst
