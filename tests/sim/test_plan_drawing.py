"""Drawing store plans: seeded round dimensions, painting (drawn or SLAM-style), turning."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import box

from retailmap.maps import FREE, OCCUPIED, UNKNOWN
from retailmap.sim.plan_drawing import PlanObject, rasterize_plan, turn_plan, uniform_round


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.0, 50.0), st.floats(0.5, 20.0), st.sampled_from([0.05, 0.5]))
def test_uniform_round_is_a_multiple_of_its_step_within_range(seed, a, span, step):
    v = uniform_round(np.random.default_rng(seed), a, a + span, step)
    assert abs(v / step - round(v / step)) < 1e-9
    assert a - step / 2 - 1e-9 <= v <= a + span + step / 2 + 1e-9


def test_rasterize_drawn_and_slam_style():
    """Drawn: a 2 x 1 m solid is a solid block of 40 x 20 cells (a cell more each way where its edges fall on
    cell borders) on the free floor, unknown outside the floor. SLAM style: only the block's border ring stays
    occupied, its inside is unknown."""
    floor, solid = box(0.5, 0.5, 5.5, 3.5), box(1.0, 1.0, 3.0, 2.0)
    drawn = rasterize_plan((6.0, 4.0), [solid], UNKNOWN, floor, 0.05, "d")
    assert drawn.data.shape == (80, 120) and drawn.name == "d"
    rows, cols = np.nonzero(drawn.data == OCCUPIED)
    nr, nc = rows.max() - rows.min() + 1, cols.max() - cols.min() + 1
    assert nr in (20, 21) and nc in (40, 41) and len(rows) == nr * nc
    assert drawn.data[0, 0] == UNKNOWN and drawn.data[20, 20] == FREE
    slam = rasterize_plan((6.0, 4.0), [solid], UNKNOWN, floor, 0.05, "s", outline=True)
    assert int((slam.data == OCCUPIED).sum()) == 2 * nc + 2 * (nr - 2)
    assert int(((slam.data == UNKNOWN) & (drawn.data == OCCUPIED)).sum()) == (nr - 2) * (nc - 2)
    assert np.array_equal(slam.data[drawn.data != OCCUPIED], drawn.data[drawn.data != OCCUPIED])


def test_turn_plan_keeps_shapes_and_a_1_m_margin():
    objs = [PlanObject("a", "shelf", box(1.0, 1.0, 5.0, 2.0)), PlanObject("b", "fixture", box(6.0, 3.0, 7.0, 4.0))]
    wall = box(0.0, 0.0, 8.0, 0.3)
    assert turn_plan((8.0, 5.0), objs, [wall], 0.0) == ((8.0, 5.0), objs, [wall])
    size, turned, (w,) = turn_plan((8.0, 5.0), objs, [wall], 30.0)
    assert [o.name for o in turned] == ["a", "b"] and [o.kind for o in turned] == ["shelf", "fixture"]
    for before, after in zip([*objs, PlanObject("w", "", wall)], [*turned, PlanObject("w", "", w)], strict=True):
        assert abs(before.polygon.area - after.polygon.area) < 1e-9
    xs = [c for o in [*turned, PlanObject("w", "", w)] for c in o.polygon.bounds[0::2]]
    ys = [c for o in [*turned, PlanObject("w", "", w)] for c in o.polygon.bounds[1::2]]
    assert abs(min(xs) - 1.0) < 1e-9 and abs(min(ys) - 1.0) < 1e-9
    assert abs(size[0] - (max(xs) + 1.0)) < 1e-9 and abs(size[1] - (max(ys) + 1.0)) < 1e-9
