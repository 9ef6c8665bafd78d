"""Shelves: shelf polygons from an occupancy grid, and the directed shelf sides the camera must see."""

from .extract import DroppedBlob as DroppedBlob
from .extract import ShelfExtraction as ShelfExtraction
from .extract import extract_shelves as extract_shelves
from .geojson import from_geojson as from_geojson
from .geojson import read_geojson as read_geojson
from .geojson import to_geojson as to_geojson
from .geojson import write_geojson as write_geojson
from .masks import inflated_free_mask as inflated_free_mask
from .params import CameraSide as CameraSide
from .params import ShelfParams as ShelfParams
from .records import Shelf as Shelf
from .records import ShelfSide as ShelfSide
from .sides import SideIssue as SideIssue
from .sides import SideResult as SideResult
from .sides import shelf_sides as shelf_sides
