import xml.etree.ElementTree as ET

import numpy as np

from retailmap.geometry import GridFrame, Pose2D
from retailmap.maps import OccupancyGrid
from retailmap.service.svg import department_map_svg

NS = {"s": "http://www.w3.org/2000/svg"}


def _grid(yaw: float = 0.0) -> OccupancyGrid:
    return OccupancyGrid(np.zeros((40, 60), np.int8), GridFrame(0.1, Pose2D(-1.0, -2.0, yaw), 40, 60))


def _doc():
    return {
        "sides": [
            {
                "side_id": 3,
                "shelf_id": 1,
                "face_start": [0.0, 0.0],
                "face_end": [2.0, 0.0],
                "departments": [
                    {
                        "department_id": "soda",
                        "department_name": "Soda <&>",
                        "start_m": 0.5,
                        "end_m": 1.5,
                        "length_m": 1.0,
                    }
                ],
            }
        ]
    }


def test_spans_land_where_the_grid_frame_puts_them():
    """A span from 0.5 to 1.5 m along a side starting at the origin is drawn at world_to_pixel of its ends."""
    grid = _grid()
    svg = department_map_svg(grid, _doc(), {"soda": "#17becf"}, "/m.png", scale=4)
    root = ET.fromstring(svg)
    (span,) = root.findall("s:polygon[@class='span']", NS)
    quad = np.array([[float(v) for v in p.split(",")] for p in span.get("points").split()])
    want = grid.frame.world_to_pixel(np.array([[0.5, 0.0], [1.5, 0.0]]), 4)
    # the band is centred on the face line: its two ends' midpoints are the span's ends
    np.testing.assert_allclose([(quad[0] + quad[3]) / 2, (quad[1] + quad[2]) / 2], want, atol=0.06)
    assert span.get("fill") == "#17becf" and span.get("data-metres") == "1.00" and span.get("data-side") == "3"
    assert root.get("viewBox") == "0 0 240 160"


def test_names_are_escaped_and_unfilmed_stretches_drawn():
    """Department names cannot inject markup; a not-filmed stretch gets its own dashed line."""
    svg = department_map_svg(
        _grid(0.3), _doc(), {}, "/m.png", not_filmed=[{"side_id": 3, "start_m": 1.5, "end_m": 2.0}]
    )
    root = ET.fromstring(svg)  # parses: nothing unescaped
    assert root.find("s:polygon[@class='span']", NS).get("data-name") == "Soda <&>"
    assert len(root.findall("s:polygon[@class='not-filmed']", NS)) == 1
