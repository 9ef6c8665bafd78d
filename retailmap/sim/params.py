"""Parameters of a simulated store and the two presets, ``model`` and ``large``.

The ``model`` preset is the lab model store of Cleveland et al. (CASE 2015, section III-A; docs/design.md section 11):
six departments (Cereal, Medicine, Superbowl, Skin care, Seasonal flu, Soda), over 60 product types, Seasonal
flu sharing three product types with Medicine and one with Skin care, aisles of at least 5 ft, shelving units two
shelves high with four sides (some against the walls), a section over 2 ft behind glass and a movable 1 sq ft
box. ``large`` is the paper's stated scale-up: ~1,000 product types in ~120 departments on ~40 shelving units.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from ..config import check
from ..errors import ConfigError
from ..inputs import MAX_MAP_CELLS

#: 5 ft: the retailer's minimum aisle width (docs/design.md section 11).
MIN_AISLE_M = 1.524
#: 2 ft: a glass section must be longer than this.
MIN_GLASS_M = 0.6096
#: 1 ft: the side of the movable 1 sq ft object.
ONE_FOOT_M = 0.3048

WALLS = ("top", "left", "bottom", "right")

MODEL_DEPARTMENTS = ("Cereal", "Medicine", "Superbowl", "Skin care", "Seasonal flu", "Soda")


def _tuple(value: Any) -> Any:
    """Turn lists from TOML into (nested) tuples, so the params stay hashable and frozen."""
    if isinstance(value, list | tuple):
        return tuple(_tuple(v) for v in value)
    return value


@dataclass(frozen=True, slots=True)
class StoreParams:
    """Everything that shapes a generated store (lengths in metres, heights ``z`` above the floor).

    Attributes
    ----------
    preset
        Name written into the truth file.
    floor_width_m, floor_depth_m
        Outer size of the building along x and y (the walls lie inside it).
    wall_thickness_m
        Outer walls; thinner than any shelving unit so perimeter shelving can be told from the wall.
    resolution_m
        Map cell size.
    aisle_width_m
        Minimum free width between units and between units and walls (>= 5 ft); the layout spreads any slack.
    section_width_m
        The standard section width: every department span is a whole number of sections.
    unit_sections, unit_depth_m
        Free-standing (four-sided) units: long sides of ``unit_sections`` sections, ends ``unit_depth_m`` deep.
    unit_rows, unit_cols
        The free-standing units stand in a ``rows x cols`` grid.
    perimeter_walls
        One entry per perimeter unit: the wall (``top``, ``left``, ``bottom``, ``right``) it stands against.
    perimeter_sections, perimeter_depth_m
        Perimeter (one-sided) units: front of ``perimeter_sections`` sections; their short ends are panels.
    end_stands
        Whether the ends of free-standing units carry products (end-stands) when at least a section wide.
    shelf_levels
        ``(z_bottom, z_top)`` of each shelf level's clear space (bottom = top of the shelf board).
    shelf_edge_m
        Height of the shelf board edge / price-label strip just below each level's bottom.
    glass_sections, glass_span_sections
        How many glass doors, and how many sections each covers (must exceed 2 ft).
    obstacle, obstacle_size_m, obstacle_height_m
        The movable box (1 sq ft footprint by default), placed at random in free space.
    obstacle_clearance_m, robot_radius_m
        The box keeps this clearance from shelves and walls, and the free space inflated by the robot radius
        must stay connected with it in place.
    departments
        Department names.
    products_per_department
        Own product types per department (one number for all, or one per department).
    shared_products
        ``(home department, other department, count)``: ``count`` products of the home department may also be
        stocked in the other one.
    random_shared_products
        Further products shared between random department pairs (for large stores).
    variants_per_brand
        ``(min, max)`` variants of one brand (a family that shares most of its design).
    department_run_sections
        ``(min, max)`` sections of one contiguous department span.
    facings
        ``(min, max)`` adjacent facings of one product.
    product_spacing_m
        ``(min, max)`` gap between neighbouring products on a shelf.
    out_of_stock_prob
        Chance that a product slot is left empty.
    gap_min_m
        Empty stretches of a shelf level at least this long are listed as gaps in the truth.
    template_px_per_m
        Resolution of the catalog template images.
    """

    preset: str = "model"
    floor_width_m: float = 11.0
    floor_depth_m: float = 8.0
    wall_thickness_m: float = 0.10
    resolution_m: float = 0.05
    aisle_width_m: float = MIN_AISLE_M
    section_width_m: float = 0.9
    unit_sections: int = 3
    unit_depth_m: float = 0.9
    unit_rows: int = 2
    unit_cols: int = 2
    perimeter_walls: tuple[str, ...] = ("top", "left")
    perimeter_sections: int = 4
    perimeter_depth_m: float = 0.45
    end_stands: bool = True
    shelf_levels: tuple[tuple[float, float], ...] = ((0.20, 0.45), (0.48, 0.73))
    shelf_edge_m: float = 0.03
    glass_sections: int = 1
    glass_span_sections: int = 1
    obstacle: bool = True
    obstacle_size_m: float = ONE_FOOT_M
    obstacle_height_m: float = ONE_FOOT_M
    obstacle_clearance_m: float = 0.30
    robot_radius_m: float = 0.25
    departments: tuple[str, ...] = MODEL_DEPARTMENTS
    products_per_department: tuple[int, ...] = (11, 12, 11, 11, 8, 11)
    shared_products: tuple[tuple[str, str, int], ...] = (
        ("Medicine", "Seasonal flu", 3),
        ("Skin care", "Seasonal flu", 1),
    )
    random_shared_products: int = 0
    variants_per_brand: tuple[int, int] = (1, 4)
    department_run_sections: tuple[int, int] = (2, 4)
    facings: tuple[int, int] = (1, 3)
    product_spacing_m: tuple[float, float] = (0.005, 0.02)
    out_of_stock_prob: float = 0.05
    gap_min_m: float = 0.04
    template_px_per_m: float = 600.0

    def __post_init__(self) -> None:
        for name in ("perimeter_walls", "shelf_levels", "departments", "products_per_department",
                     "shared_products", "variants_per_brand", "department_run_sections", "facings",
                     "product_spacing_m"):  # fmt: skip
            object.__setattr__(self, name, _tuple(getattr(self, name)))
        if isinstance(self.products_per_department, int):
            object.__setattr__(self, "products_per_department", (self.products_per_department,) * len(self.departments))
        positive = ("floor_width_m", "floor_depth_m", "wall_thickness_m", "resolution_m", "section_width_m",
                    "unit_depth_m", "perimeter_depth_m", "shelf_edge_m", "obstacle_size_m", "obstacle_height_m",
                    "template_px_per_m")  # fmt: skip
        for name in positive:
            v = getattr(self, name)
            check(isinstance(v, int | float) and math.isfinite(v) and v > 0, f"{name} must be positive, got {v!r}")
        cells = (self.floor_width_m / self.resolution_m) * (self.floor_depth_m / self.resolution_m)
        check(cells <= MAX_MAP_CELLS, f"the floor makes {cells:.3g} map cells, more than the {MAX_MAP_CELLS:.0e} limit")
        check(self.template_px_per_m <= 5000, f"template_px_per_m must be <= 5000, got {self.template_px_per_m}")
        check(
            self.unit_rows * self.unit_cols <= 10_000 and sum(_tuple(self.products_per_department)) <= 100_000,
            "at most 10,000 shelving units and 100,000 products",
        )
        check(
            self.aisle_width_m >= MIN_AISLE_M - 1e-9,
            f"aisle_width_m must be at least 5 ft ({MIN_AISLE_M} m), got {self.aisle_width_m}",
        )
        check(
            self.wall_thickness_m < min(self.unit_depth_m, self.perimeter_depth_m),
            "wall_thickness_m must be thinner than every shelving unit (perimeter shelving must stand out)",
        )
        check(self.unit_sections >= 1 and self.unit_rows >= 0 and self.unit_cols >= 0, "unit counts must be >= 0")
        check(all(w in WALLS for w in self.perimeter_walls), f"perimeter_walls must name walls from {WALLS}")
        check(self.perimeter_sections >= 1, "perimeter_sections must be >= 1")
        check(len(self.shelf_levels) >= 1, "shelf_levels needs at least one (z_bottom, z_top) pair")
        prev_top = 0.0
        for z0, z1 in self.shelf_levels:
            check(z0 - self.shelf_edge_m >= prev_top - 1e-9 and z1 > z0, f"shelf_levels must stack upward: {z0}, {z1}")
            prev_top = z1
        check(self.glass_sections >= 0, "glass_sections must be >= 0")
        check(
            self.glass_sections == 0 or self.glass_span_sections * self.section_width_m > MIN_GLASS_M,
            f"a glass section must be longer than 2 ft ({MIN_GLASS_M} m)",
        )
        check(self.robot_radius_m >= 0 and self.obstacle_clearance_m >= 0, "clearances must be >= 0")
        check(len(self.departments) >= 1, "at least one department")
        check(len(set(self.departments)) == len(self.departments), "department names must be unique")
        check(
            len(self.products_per_department) == len(self.departments),
            "products_per_department needs one count per department",
        )
        check(all(n >= 1 for n in self.products_per_department), "every department needs at least one product")
        for home, other, n in self.shared_products:
            check(home in self.departments and other in self.departments, f"shared_products: unknown {home}/{other}")
            check(
                0 < n <= self.products_per_department[self.departments.index(home)],
                f"shared_products: {n} too many for {home}",
            )
        check(self.random_shared_products >= 0, "random_shared_products must be >= 0")
        for name in ("variants_per_brand", "department_run_sections", "facings"):
            lo, hi = getattr(self, name)
            check(1 <= lo <= hi, f"{name} must be (min, max) with 1 <= min <= max, got {(lo, hi)}")
        lo_s, hi_s = self.product_spacing_m
        check(0 <= lo_s <= hi_s, f"product_spacing_m must be (min, max) >= 0, got {(lo_s, hi_s)}")
        check(0 <= self.out_of_stock_prob < 1, "out_of_stock_prob must be in [0, 1)")
        check(self.gap_min_m >= 0, "gap_min_m must be >= 0")

    @property
    def level_clear_height_m(self) -> float:
        """The lowest clear height of a shelf level: no product may be taller."""
        return min(z1 - z0 for z0, z1 in self.shelf_levels)


def _large_departments() -> tuple[str, ...]:
    from .names import LARGE_DEPARTMENTS

    return LARGE_DEPARTMENTS


def preset(name: str, **overrides: Any) -> StoreParams:
    """Return the named preset (``model`` or ``large``), with fields overridden by keyword.

    Raises
    ------
    ConfigError
        On an unknown preset name or an invalid override.
    """
    if name == "model":
        base = StoreParams()
    elif name == "large":
        depts = _large_departments()
        base = StoreParams(
            preset="large",
            floor_width_m=42.0,
            floor_depth_m=24.0,
            section_width_m=1.2,
            unit_sections=4,
            unit_depth_m=1.2,
            unit_rows=6,
            unit_cols=6,
            perimeter_walls=("top", "bottom", "top", "bottom"),
            perimeter_sections=8,
            perimeter_depth_m=0.6,
            glass_sections=3,
            departments=depts,
            products_per_department=tuple(8 + (i % 3 == 0) for i in range(len(depts))),
            shared_products=(),
            random_shared_products=40,
            department_run_sections=(2, 5),
        )
    else:
        raise ConfigError(f"unknown store preset {name!r} (model, large)")
    try:
        return dataclasses.replace(base, **overrides)
    except TypeError as exc:
        raise ConfigError(f"preset {name}: {exc}") from None


PRESETS = ("model", "large")
