"""Every image the toolkit draws: detections, maps and routes."""
