"""Into the map: detections projected onto shelf sides, the virtual map, department segmentation."""
