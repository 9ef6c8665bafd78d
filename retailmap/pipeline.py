"""The jobs end to end: what ``retailmap demo`` runs.

The demo generates the paper's model store (the simulator), plans its shelf route and writes the images a
person looks at first. Later stages (the robot run, processing and evaluation) extend :func:`run_demo`.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from .maps import load_map
from .render import render_shelves, save_image
from .render.route import render_route
from .routing.plan import PlanResult, plan_route
from .routing.route import write_route
from .sim.params import preset
from .sim.store import generate_store
from .sim.write import StorePaths, write_store

log = logging.getLogger(__name__)

Progress = Callable[[str], None]


def _quiet(_: str) -> None:
    return None


@dataclass(frozen=True, slots=True)
class DemoResult:
    """Where the demo wrote its outputs, and the plan it made."""

    out: Path
    store: StorePaths
    plan: PlanResult
    route_json: Path
    images: dict[str, Path]


def run_demo(out: str | Path, *, seed: int = 0, progress: Progress = _quiet) -> DemoResult:
    """Simulate the model store, plan its route and write the route files and images into ``out``.

    Parameters
    ----------
    out
        Output folder (created).
    seed
        Seed of the simulated store.
    progress
        Called with a short message at each stage.
    """
    root = Path(out)
    progress("generating the model store (map, catalog, ground truth)")
    store = generate_store(preset("model"), seed)
    paths = write_store(store, root / "store")
    grid = load_map(paths.map_yaml)
    progress("planning the shelf route")
    plan = plan_route(grid, progress=progress)
    route_json, _ = write_route(plan.route, root / "route.json")
    images = {
        "shelves": save_image(render_shelves(grid, plan.extraction.shelves, plan.sides.sides), root / "shelves.png"),
        "route": save_image(render_route(grid, plan.extraction.shelves, plan.route), root / "route.png"),
    }
    return DemoResult(root, paths, plan, route_json, images)
