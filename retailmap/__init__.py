"""retailmap: department maps of retail stores from a shelf-scanning robot's runs.

The pipeline follows Cleveland et al., CASE 2015 (see ``docs/design.md``):

1. :mod:`retailmap.maps` and :mod:`retailmap.shelves` read a ROS occupancy-grid map and extract shelf
   polygons and the directed shelf sides the camera must see;
2. :mod:`retailmap.routing` plans the shortest route over all sides (DRPP -> ATSP -> STSP -> solve);
3. :mod:`retailmap.recognition` recognizes products in the uploaded video against a catalog;
4. :mod:`retailmap.mapping` builds the virtual map and segments each side into departments.

Coordinates everywhere are metres in the map frame (x right, y up, yaw counter-clockwise); see
:mod:`retailmap.geometry`.
"""

import logging

from .errors import RetailmapError as RetailmapError

__version__ = "0.1.0"

logging.getLogger(__name__).addHandler(logging.NullHandler())
