"""Parameters of shelf extraction and shelf sides, all lengths in metres (never cells).

Defaults describe stores in general, not one map: walls are thinner than shelving units, a shelf section is at
least about 2 ft long, chair legs and pillars are smaller than that, the robot is a small base.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from ..config import check


class CameraSide(Enum):
    """Which side of the robot the shelf camera looks to."""

    RIGHT = "right"
    LEFT = "left"


#: Largest length (metres) and area (square metres) a shelf parameter may take.
MAX_LENGTH_M, MAX_AREA_M2 = 50.0, 2500.0


@dataclass(frozen=True, slots=True)
class ShelfParams:
    """Everything shelf extraction and shelf sides need; loadable from a TOML ``[shelves]`` table.

    Attributes
    ----------
    close_gap_m
        Gaps up to this width in occupied outlines are closed (a square closing); SLAM outlines break by a cell.
    dash_gap_m
        Collinear occupied dashes (rack legs) whose facing ends are at most this far apart are joined.
    dash_max_length_m
        Only blobs up to this long can be dashes.
    dash_min_aspect
        Length / thickness a blob needs to count as a dash.
    dash_angle_tol_deg
        Two dashes are collinear if their directions differ by at most this ...
    dash_lateral_tol_m
        ... and each one's end lies within this distance of the other's axis.
    speck_max_m2
        Enclosed free pockets smaller than this are filled (SLAM rays that leaked into a shelf outline).
    interior_min_m2
        An enclosed inside at least this large seeds its own shelf (SLAM outlines that touch are split).
    outline_max_m
        Obstacle cells up to this far from a shelf's inside belong to that shelf (its outline).
    neck_width_m
        A blob joined to another only by a neck thinner than this is split there (touching racks).
    wall_thickness_m
        The store's wall thickness; 0 (default): estimated from the map (the median crest thickness of the outer
        wall's stretches thinner than ``wall_max_thickness_m``, see :func:`~retailmap.shelves.walls.wall_thickness`).
    wall_max_thickness_m
        Walls are at most this thick (the cap of the estimate).
    wall_shelf_ratio, wall_shelf_extra_m
        A stretch of the outer wall at least ``max(ratio * t, t + extra)`` thick (``t`` the wall thickness) is
        shelving against the wall, whatever lies beyond the wall.
    thin_max_m
        Blobs no thicker than this (a joined dashed rack, slightly bent) are always output as their rectangle.
    joint_max_fill, joint_min_width_m, joint_min_cover, joint_max_units
        A blob filling less than ``joint_max_fill`` of its minimum-area rectangle may be joined gondolas (T, L,
        comb, twins back to back of different lengths): it is cut into rectangles at least ``joint_min_width_m``
        wide, longest first, if at most ``joint_max_units`` of them cover ``joint_min_cover`` of the blob.
    wall_enclose_min_m2
        A blob whose holes hold at least this much free floor is a wall (it encloses the store).
    min_length_m, min_area_m2
        Smaller blobs (chair legs, thin pillars, noise) are dropped: not even fixtures.
    max_depth_m
        Blobs whose shorter side is longer than this are not shelves (unmapped rooms, large machinery).
    rect_min_fill
        A blob filling at least this fraction of its minimum-area rectangle is output as that rectangle,
        otherwise as its simplified contour.
    simplify_tol_m
        Douglas-Peucker tolerance of simplified contours.
    free_probe_m
        A point of an edge is free if most cells between half this and this far outside it are free ...
    free_min_fraction, free_min_stretch_m
        ... along at least this fraction of the edge, or along one stretch at least ``free_min_stretch_m`` long
        (the front unit of twin gondolas of different lengths shows its face beyond the back unit's end; the
        side's driving line is then clipped to that stretch).
    rail_max_depth_m
        Classification: a blob at most this deep is a ``fixture`` (a rail, a barrier), unless it is a rack of
        joined dashes.
    round_max_fill, round_min_solidity, round_max_aspect
        ... a blob filling less than ``round_max_fill`` of its minimum-area rectangle (a disc fills 79 %, a
        rectangle of cells >= 88 %) but at least ``round_min_solidity`` of its convex hull (not ragged), at
        most ``round_max_aspect`` long for its width, is a round ``fixture`` (a round table, a column, a
        curved desk);
    fixture_min_fill
        ... a blob filling less than this of its minimum-area rectangle is a ``fixture`` (a counter, a desk
        with a return, a curved deli counter);
    shelf_min_length_m, shelf_min_aspect
        ... a unit shorter than this, or with length / depth below this, is a ``fixture`` in a drawn plan (a
        desk, a bin, a pallet, a display table, a column), unless it stands in a run of units end to end that
        is (bookshelves in a row);
    unit_max_depth_m, unit_min_aspect
        ... a short free-standing SLAM outline (the laser saw only its outside) is shelving when it is at most
        ``unit_max_depth_m`` deep and at least ``unit_min_aspect`` times as long as deep: a one-sided unit, a
        bookcase (0.3-0.6 m deep; the outline adds up to a cell a side: the real bookstore's bookcases measure
        0.60-0.70 m), not a table, a desk or a pallet (0.7-1.2 m) nor a column (square);
    row_gap_m, row_max_ratio
        ... a deeper or squarish short outline is shelving only in a row with a unit that is shelving by its
        own shape and of its size (at most ``row_max_ratio`` times longer, or shorter): axes parallel or
        perpendicular, centres within ``run_lateral_tol_m`` of one line, at most ``row_gap_m`` apart (the
        bookstore's square bookcases, each beside a narrow one 0.7-1.2 m away); a pallet, a table, a column
        alone or beside a long gondola is a ``fixture``;
    small_outlines_are_shelves
        ... or keep every short SLAM outline a shelf (the rule before the cues above; a store whose small
        shelving units stand alone sets it ``true``, or reviews the layer);
    run_gap_m, run_lateral_tol_m, run_depth_tol_m
        ... units are in one run if they point the same way (10 degrees), their facing ends are at most
        ``run_gap_m`` apart, their axes at most ``run_lateral_tol_m`` apart and their depths differ by at most
        ``run_depth_tol_m``;
    checkout_min_count, checkout_max_length_m, checkout_max_gap_m
        ... at least ``checkout_min_count`` parallel units at most ``checkout_max_length_m`` long standing side
        by side at most ``checkout_max_gap_m`` apart are checkout counters with their lanes (``fixture``).
    route_fixtures
        Route fixtures as shelves too (default: they are kept in the shelf layer, not filmed).
    offset_m
        Distance between a shelf face and the robot's driving line (paper: 2 ft).
    camera_side
        The camera looks right: each shelf is circled clockwise; left: counter-clockwise.
    robot_radius_m
        Obstacles are inflated by this much before checking that a driving line is free.
    min_edge_m
        Shelf edges shorter than this get no side.
    min_side_m
        A driving line clipped to its longest free stretch is dropped if that is shorter than this.
    """

    close_gap_m: float = 0.05
    dash_gap_m: float = 1.2
    dash_max_length_m: float = 2.5
    dash_min_aspect: float = 3.0
    dash_angle_tol_deg: float = 15.0
    dash_lateral_tol_m: float = 0.15
    speck_max_m2: float = 0.5
    interior_min_m2: float = 0.05
    outline_max_m: float = 0.15
    neck_width_m: float = 0.2
    wall_thickness_m: float = 0.0
    wall_max_thickness_m: float = 0.6
    wall_shelf_ratio: float = 1.8
    wall_shelf_extra_m: float = 0.2
    thin_max_m: float = 0.3
    joint_max_fill: float = 0.95
    joint_min_width_m: float = 0.3
    joint_min_cover: float = 0.85
    joint_max_units: int = 12
    wall_enclose_min_m2: float = 4.0
    min_length_m: float = 0.6
    min_area_m2: float = 0.25
    max_depth_m: float = 3.0
    rect_min_fill: float = 0.85
    simplify_tol_m: float = 0.1
    rail_max_depth_m: float = 0.2
    fixture_min_fill: float = 0.6
    shelf_min_length_m: float = 2.0
    shelf_min_aspect: float = 2.0
    unit_max_depth_m: float = 0.75
    unit_min_aspect: float = 1.5
    row_gap_m: float = 1.5
    row_max_ratio: float = 2.0
    round_max_fill: float = 0.85
    round_min_solidity: float = 0.9
    round_max_aspect: float = 1.5
    small_outlines_are_shelves: bool = False
    run_gap_m: float = 0.8
    run_lateral_tol_m: float = 0.4
    run_depth_tol_m: float = 0.3
    checkout_min_count: int = 3
    checkout_max_length_m: float = 3.5
    checkout_max_gap_m: float = 1.3
    route_fixtures: bool = False
    free_probe_m: float = 0.3
    free_min_fraction: float = 0.5
    free_min_stretch_m: float = 1.0
    offset_m: float = 0.61
    camera_side: CameraSide = CameraSide.RIGHT
    robot_radius_m: float = 0.25
    min_edge_m: float = 0.3
    min_side_m: float = 0.3

    def __post_init__(self) -> None:
        if isinstance(self.camera_side, str):
            try:
                object.__setattr__(self, "camera_side", CameraSide(self.camera_side.lower()))
            except ValueError:
                check(False, f"camera_side must be 'right' or 'left', got {self.camera_side!r}")
        non_negative = (
            "close_gap_m",
            "dash_gap_m",
            "dash_lateral_tol_m",
            "speck_max_m2",
            "outline_max_m",
            "neck_width_m",
            "min_area_m2",
            "wall_thickness_m",
            "wall_shelf_extra_m",
            "rail_max_depth_m",
            "shelf_min_length_m",
            "run_gap_m",
            "run_lateral_tol_m",
            "run_depth_tol_m",
            "checkout_max_length_m",
            "checkout_max_gap_m",
            "row_gap_m",
        )
        for name in non_negative:
            value = getattr(self, name)
            check(value >= 0, f"{name} must be >= 0, got {value}")
        positive = (
            "dash_max_length_m",
            "wall_max_thickness_m",
            "wall_enclose_min_m2",
            "interior_min_m2",
            "min_length_m",
            "max_depth_m",
            "thin_max_m",
            "joint_min_width_m",
            "simplify_tol_m",
            "free_probe_m",
            "offset_m",
            "min_edge_m",
            "min_side_m",
            "unit_max_depth_m",
            "free_min_stretch_m",
        )
        for name in positive:
            value = getattr(self, name)
            check(value > 0, f"{name} must be > 0, got {value}")
        check(self.robot_radius_m >= 0, f"robot_radius_m must be >= 0, got {self.robot_radius_m}")
        for name in (*non_negative, *positive, "robot_radius_m"):  # each sizes a kernel in cells: bound them
            value = getattr(self, name)
            limit = MAX_AREA_M2 if name.endswith("_m2") else MAX_LENGTH_M
            check(value <= limit, f"{name} must be <= {limit}, got {value}")
        check(self.dash_min_aspect >= 1, f"dash_min_aspect must be >= 1, got {self.dash_min_aspect}")
        check(
            0 <= self.dash_angle_tol_deg < 90, f"dash_angle_tol_deg must be in [0, 90), got {self.dash_angle_tol_deg}"
        )
        check(self.wall_shelf_ratio >= 1, f"wall_shelf_ratio must be >= 1, got {self.wall_shelf_ratio}")
        check(self.shelf_min_aspect >= 1, f"shelf_min_aspect must be >= 1, got {self.shelf_min_aspect}")
        check(0 < self.joint_max_fill <= 1, f"joint_max_fill must be in (0, 1], got {self.joint_max_fill}")
        check(0 < self.joint_min_cover <= 1, f"joint_min_cover must be in (0, 1], got {self.joint_min_cover}")
        check(self.joint_max_units >= 1, f"joint_max_units must be >= 1, got {self.joint_max_units}")
        for name in ("unit_min_aspect", "row_max_ratio", "round_max_aspect"):
            value = getattr(self, name)
            check(1 <= value <= 100, f"{name} must be in [1, 100], got {value}")
        for name in ("round_max_fill", "round_min_solidity"):
            value = getattr(self, name)
            check(0 <= value <= 1, f"{name} must be in [0, 1], got {value}")
        check(self.checkout_min_count >= 2, f"checkout_min_count must be >= 2, got {self.checkout_min_count}")
        check(0 <= self.fixture_min_fill <= 1, f"fixture_min_fill must be in [0, 1], got {self.fixture_min_fill}")
        check(0 < self.rect_min_fill <= 1, f"rect_min_fill must be in (0, 1], got {self.rect_min_fill}")
        check(0 < self.free_min_fraction <= 1, f"free_min_fraction must be in (0, 1], got {self.free_min_fraction}")
