"""The seeded store-plan families (retailmap.sim.plans): seeded, and their truth consistent with the grid."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.ops import unary_union

from retailmap.maps import OCCUPIED
from retailmap.sim.plans import FAMILIES, store_plan


def test_plans_are_seeded():
    """The same seed gives the same plan; another seed a different one."""
    a, b, c = store_plan("open", 3), store_plan("open", 3), store_plan("open", 4)
    assert np.array_equal(a.grid.data, b.grid.data)
    assert [o.name for o in a.objects] == [o.name for o in b.objects]
    assert a.grid.data.shape != c.grid.data.shape or not np.array_equal(a.grid.data, c.grid.data)


@pytest.mark.parametrize("family", FAMILIES)
def test_truth_objects_are_painted_and_apart(family):
    """Every truth object lies on the grid, covers occupied cells, and units overlap each other at most along
    an edge (joined gondolas touch); the walled family has twins, wall runs and a wall-joined gondola."""
    plan = store_plan(family, 5)
    g = plan.grid
    w, h = g.frame.width * g.resolution, g.frame.height * g.resolution
    for o in plan.objects:
        x0, y0, x1, y1 = o.polygon.bounds
        assert 0 <= x0 < x1 <= w and 0 <= y0 < y1 <= h, o.name
        c = o.polygon.representative_point()
        rc = g.frame.world_to_cell(np.array([[c.x, c.y]]))[0]
        assert g.data[int(rc[0]), int(rc[1])] == OCCUPIED, o.name
    polys = [o.polygon for o in plan.objects]
    assert abs(unary_union(polys).area - sum(p.area for p in polys)) < 1e-6
    names = " ".join(o.name for o in plan.objects)
    if family == "walled":
        assert "twin front" in names and "twin back" in names and "gondola joined to wall" in names
        assert sum(o.kind == "wall_shelf" for o in plan.objects) == 3 and len(plan.walls) == 5
    else:
        assert plan.walls == () and sum(o.kind == "fixture" for o in plan.objects) >= 10
    with pytest.raises(ValueError, match="unknown plan family"):
        store_plan("round", 0)
