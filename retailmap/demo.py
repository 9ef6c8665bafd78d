"""The whole story end to end: what ``retailmap demo`` runs.

simulate the paper's model store (map, catalog, truth) -> plan its shelf route -> drive and film it (the upload)
-> process the upload into a department map -> evaluate against the truth. Every stage is the same library
call a user makes on real data; only the inputs come from the simulator.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from .mapping.departments import SegmentationParams
from .maps import load_map
from .processing.job import RunResult, process_run
from .processing.params import ProcessParams, StageParams
from .render import render_shelves, save_image
from .render.route import render_route
from .routing.plan import plan_route
from .sim.params import preset
from .sim.run import RunParams, RunPaths, simulate_run
from .sim.store import generate_store
from .sim.write import StorePaths, write_store

log = logging.getLogger(__name__)

#: ``stage(message)`` at each stage; ``frames(what, done, total)`` while frames are rendered or processed.
Stage = Callable[[str], None]
Frames = Callable[[str, int, int], None]


def _quiet(_: str) -> None:
    return None


def _quiet_frames(_: str, done: int, total: int) -> None:
    return None


@dataclass(frozen=True, slots=True)
class DemoResult:
    """Where the demo wrote everything, and what processing found."""

    out: Path
    store: StorePaths
    run: RunPaths
    result: RunResult
    images: dict[str, Path]


def run_demo(
    out: str | Path,
    *,
    seed: int = 0,
    fps: float = 4.0,
    workers: int = 2,
    stage: Stage = _quiet,
    frames: Frames = _quiet_frames,
) -> DemoResult:
    """Simulate, plan, drive, process and evaluate the model store into ``out``.

    Parameters
    ----------
    out
        Output folder: ``store/`` (map, catalog, truth, route, upload, bag), ``run/`` (the processed run) and
        the top-level images ``route.png``, ``shelves.png``, ``department_map.png``, ``virtual_map.png``.
    seed
        Seed of the store and of the run.
    fps
        Camera frame rate of the simulated run.
    workers
        Recognition worker processes.
    stage, frames
        Progress callbacks.
    """
    root = Path(out)
    stage("generating the model store: map, catalog with packaging art, ground truth")
    store = generate_store(preset("model"), seed)
    paths = write_store(store, root / "store")
    stage("planning the shelf route")
    grid = load_map(paths.map_yaml)
    plan = plan_route(grid)
    r = plan.route
    proof = "proven optimal" if r.optimal else "not proven optimal"
    stage(f"route {r.cost_m:.1f} m over {len(r.segments)} sides ({proof}, greedy {r.greedy_cost_m:.1f} m)")
    stage("driving the route around the box and filming it")
    run = simulate_run(
        store,
        paths.truth,
        paths.root,
        params=RunParams(fps=fps),
        rng=seed,
        plan=plan,
        progress=lambda d, n: frames("rendering", d, n),
    )
    images = {
        "shelves": save_image(render_shelves(grid, plan.extraction.shelves, plan.sides.sides), root / "shelves.png"),
        "route": save_image(render_route(grid, plan.extraction.shelves, plan.route), root / "route.png"),
    }
    stage("processing the upload: recognition, virtual map, departments")
    result = process_run(
        run.bundle,
        paths.map_yaml,
        paths.catalog,
        root / "run",
        # the operator knows the store's shelving standard: boundaries snap to its sections (measured to help)
        params=StageParams(
            process=ProcessParams(workers=workers),
            segmentation=SegmentationParams(section_width_m=store.params.section_width_m),
        ),
        truth_path=paths.truth,
        progress=lambda d, n: frames("processing", d, n),
    )
    for name in ("department_map", "virtual_map"):
        target = root / f"{name}.png"
        target.write_bytes((root / "run" / f"{name}.png").read_bytes())
        images[name] = target
    return DemoResult(root, paths, run, result, images)
