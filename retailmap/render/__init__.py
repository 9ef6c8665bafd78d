"""Images the toolkit draws: a map canvas with world-frame drawing helpers, and one renderer per image."""

from .canvas import Canvas as Canvas
from .canvas import save_image as save_image
from .shelves import render_shelves as render_shelves
