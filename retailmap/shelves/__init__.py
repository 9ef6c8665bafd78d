"""Shelves: shelf polygons from an occupancy grid, and the directed shelf sides the camera must see."""

from .records import Shelf as Shelf
from .records import ShelfSide as ShelfSide
