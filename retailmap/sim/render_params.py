"""Parameters of the simulated camera's scene: texture resolution, the unit's top, the room, the glass."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..config import check


@dataclass(frozen=True, slots=True)
class RenderParams:
    """How the store is drawn for the side camera (lengths in metres, heights ``z`` above the floor).

    Attributes
    ----------
    px_per_m
        Texels per metre of the shelf-face atlases (the camera sees ~900 px/m at 0.61 m, so about one texel per
        pixel; deliberately not the catalog templates' resolution, so shelves hold no pixel-identical copies).
    pyramid_levels
        Texture pyramid depth (level of detail for far, minified surfaces).
    unit_top_m
        Height of the shelving units (a top panel covers what lies above the highest shelf level).
    upright_m
        Width of the metal uprights drawn at section boundaries.
    label_width_m, label_height_m
        Price labels on the shelf edge, one under the first facing of each product run.
    shadow_m, shadow_strength
        The shelf above darkens the top ``shadow_m`` of each level's clear space by up to ``shadow_strength``.
    light_variation, light_spacing_m
        Ceiling lights every ``light_spacing_m`` make the shelf faces brighter under them and darker between them
        by up to ``light_variation`` (a fraction), and the top of a face a little brighter than its foot.
    ceiling_m, wall_px_per_m, floor_px_per_m, floor_tile_m
        The room: ceiling height, texture resolutions and floor tile size.
    glass_offset_m, glass_tint, glass_frame_m
        A glass door stands ``glass_offset_m`` in front of the face; it tints what is behind it by
        ``glass_tint`` (blend fraction) and has an aluminium frame ``glass_frame_m`` wide.
    reflection_strength, reflection_depth_m, reflection_px_per_m
        Reflections: bright diagonal streaks on a virtual plane ``reflection_depth_m`` behind the glass (so they
        move with the viewer like a mirrored scene), added with this strength.
    near_m
        Near clipping plane of the camera.
    atlas_cache_faces
        How many full-resolution face atlases are kept in memory (built lazily, least recently used dropped).
    far_level
        Pyramid levels from this one on (a face farther than about ``2^far_level f / px_per_m``) are kept for
        every face once built, so long views across the store do not rebuild full atlases.
    texture_seed
        Seeds the texture details (label marks, panel grain, streaks); per face, independent of drawing order.
    """

    px_per_m: float = 900.0
    pyramid_levels: int = 5
    unit_top_m: float = 0.80
    upright_m: float = 0.015
    label_width_m: float = 0.045
    label_height_m: float = 0.022
    shadow_m: float = 0.06
    shadow_strength: float = 0.35
    light_variation: float = 0.06
    light_spacing_m: float = 2.4
    ceiling_m: float = 3.0
    wall_px_per_m: float = 60.0
    floor_px_per_m: float = 80.0
    floor_tile_m: float = 0.3048
    glass_offset_m: float = 0.02
    glass_tint: float = 0.12
    glass_frame_m: float = 0.02
    reflection_strength: float = 0.55
    reflection_depth_m: float = 1.5
    reflection_px_per_m: float = 120.0
    near_m: float = 0.02
    atlas_cache_faces: int = 10
    far_level: int = 2
    texture_seed: int = 0

    def __post_init__(self) -> None:
        positive = ("px_per_m", "unit_top_m", "upright_m", "label_width_m", "label_height_m", "ceiling_m",
                    "wall_px_per_m", "floor_px_per_m", "floor_tile_m", "glass_offset_m", "reflection_depth_m",
                    "reflection_px_per_m", "near_m")  # fmt: skip
        for name in positive:
            v = getattr(self, name)
            check(isinstance(v, int | float) and math.isfinite(v) and v > 0, f"{name} must be positive, got {v!r}")
        check(self.pyramid_levels >= 1, f"pyramid_levels must be >= 1, got {self.pyramid_levels}")
        check(self.atlas_cache_faces >= 1, f"atlas_cache_faces must be >= 1, got {self.atlas_cache_faces}")
        check(
            1 <= self.far_level < self.pyramid_levels,
            f"far_level must be in [1, pyramid_levels), got {self.far_level}",
        )
        check(0 <= self.shadow_strength < 1, f"shadow_strength must be in [0, 1), got {self.shadow_strength}")
        check(0 <= self.light_variation < 0.5, f"light_variation must be in [0, 0.5), got {self.light_variation}")
        check(self.light_spacing_m > 0, f"light_spacing_m must be positive, got {self.light_spacing_m}")
        check(0 <= self.glass_tint < 1, f"glass_tint must be in [0, 1), got {self.glass_tint}")
        check(self.glass_frame_m >= 0 and self.shadow_m >= 0, "glass_frame_m and shadow_m must be >= 0")
        check(self.reflection_strength >= 0, f"reflection_strength must be >= 0, got {self.reflection_strength}")
        check(self.ceiling_m > self.unit_top_m, "ceiling_m must be above unit_top_m")
