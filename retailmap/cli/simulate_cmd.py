"""``retailmap simulate --out DIR``: generate a simulated store (map, catalog, ground truth)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tqdm import tqdm

from ..config import load_toml, params_from_config
from ..sim.localization import POSE_NOISE, LocalizationParams, pose_noise
from ..sim.params import PRESETS, StoreParams, preset
from ..sim.records import Store
from ..sim.revisit import RevisitParams, revisit_store
from ..sim.revisit_files import load_base_store, write_revisit, write_store_planogram
from ..sim.robot_run import RobotRunParams
from ..sim.run import RunParams, simulate_run
from ..sim.store import generate_store
from ..sim.write import StorePaths, write_store
from .args import non_negative_int, positive_float


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``simulate`` subcommand."""
    p = sub.add_parser(
        "simulate",
        help="generate a simulated store: map, planogram catalog with packaging images, ground truth",
        description=(
            "Generate a store from a seed, as the paper's lab model store ('model': six departments, >60 "
            "products, 5 ft aisles, a glass section, a movable box) or a full store ('large': ~1,000 products, "
            "~120 departments, ~40 shelving units). Writes DIR/map.yaml + map.pgm, DIR/planogram_db/ and "
            "DIR/truth.json, then plans the shelf route, drives it with a reactive controller around the "
            "movable box, renders the side camera and writes the upload twice: DIR/upload/ (bundle folder) and "
            "DIR/upload_bag/ (rosbag2 MCAP). The same seed gives byte-identical truth and catalog and the same "
            "frames."
        ),
    )
    p.add_argument("--out", required=True, type=Path, help="output folder (created)")
    p.add_argument("--preset", choices=PRESETS, default="model", help="store preset (default: model)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="random seed (default: 0)")
    p.add_argument(
        "--config",
        type=Path,
        help="TOML file whose [store] table overrides preset fields (e.g. aisle_width_m, unit_rows)",
    )
    p.add_argument(
        "--pose-noise",
        choices=POSE_NOISE,
        default="typical",
        help="localization error of the recorded poses: 'typical' (a few cm, < 1 deg; default) or 'harsh' (real "
        "AMCL in long aisles: 0.1-0.3 m drifting along the aisle, 2-5 deg, re-localization jumps); a "
        "[localization] table in --config overrides its fields",
    )
    p.add_argument(
        "--fps", type=positive_float, default=4.0, help="camera frame rate of the run (default: 4, the paper's)"
    )
    p.add_argument("--store-only", action="store_true", help="write the store but do not simulate a run")
    p.add_argument("--no-bag", action="store_true", help="write only the bundle form of the upload")
    p.add_argument(
        "--revisit",
        type=Path,
        metavar="DIR1",
        help=(
            "simulate DIR1's store again after seeded changes (departments swapped / resized by whole sections, "
            "products moved, facings emptied; counts from the [revisit] table of --config): same map and "
            "catalog, changes in DIR/truth.json 'changes', DIR1's planogram in DIR/planogram_db/"
        ),
    )
    p.set_defaults(func=run)


def store_params(args: argparse.Namespace) -> StoreParams:
    """Return the preset, with the ``[store]`` table of ``--config`` applied."""
    return params_from_config(StoreParams, args.config, "store", base=preset(args.preset))


def run_params(args: argparse.Namespace) -> RunParams:
    """Run settings from the command line: frame rate, bag, pose noise (with ``[localization]`` overrides)."""
    loc = params_from_config(LocalizationParams, args.config, "localization", base=pose_noise(args.pose_noise))
    table = {} if args.config is None else load_toml(args.config).get("localization", {})
    name = args.pose_noise if not table else f"{args.pose_noise}+config"
    return RunParams(fps=args.fps, write_bag=not args.no_bag, robot=RobotRunParams(localization=loc), pose_noise=name)


def revisit(args: argparse.Namespace) -> tuple[StorePaths, Store]:
    """Regenerate DIR1's store, change it with seed ``--seed`` and write it to ``--out``."""
    base, _ = load_base_store(args.revisit, store_params(args) if args.config else None)
    rp = params_from_config(RevisitParams, args.config, "revisit")
    store, changes = revisit_store(base, rp, args.seed)
    paths = write_revisit(args.revisit, store, changes, args.out)
    print(
        f"revisit of {args.revisit} (seed {args.seed}): {len(changes['departments'])} department changes, "
        f"{len(changes['products_moved'])} products moved, {len(changes['emptied'])} facings emptied"
    )
    return paths, store


def simulate_store(args: argparse.Namespace) -> tuple[StorePaths, Store]:
    """Generate and write the store, with a progress bar over the template images."""
    if args.revisit is not None:
        return revisit(args)
    params = store_params(args)
    store = generate_store(params, args.seed)
    with tqdm(total=len(store.catalog.designs), desc="packaging", unit="img", leave=False) as bar:

        def tick(done: int, total: int) -> None:
            bar.update(done - bar.n)

        paths = write_store(store, args.out, tick)
    write_store_planogram(store, paths.catalog)
    print(
        f"store '{params.preset}' seed {args.seed}: {len(store.units)} shelving units, {len(store.faces)} sides, "
        f"{len(store.catalog.catalog.departments)} departments, {len(store.catalog.catalog.products)} products, "
        f"{len(store.placements)} facings"
    )
    return paths, store


def run(args: argparse.Namespace) -> int:
    """Write the store, then the simulated run and its upload."""
    paths, store = simulate_store(args)
    print(f"map:     {paths.map_yaml}")
    print(f"catalog: {paths.catalog}")
    if not args.store_only:
        with tqdm(desc="rendering frames", unit="frame") as bar:

            def tick(done: int, total: int) -> None:
                bar.total = total
                bar.update(done - bar.n)

            rp = simulate_run(
                store,
                paths.truth,
                paths.root,
                params=run_params(args),
                rng=args.seed,
                progress=tick,
            )
        if not rp.completed:
            print(f"warning: the robot did not drive its whole route: {rp.stop_reason}", file=sys.stderr)
        if rp.unfilmed_sides:
            print(f"warning: side(s) {list(rp.unfilmed_sides)} less than 90 % filmed", file=sys.stderr)
        print(f"route:   {rp.route}")
        print(f"upload:  {rp.bundle} (bundle, {rp.frames} frames over {rp.duration_s:.0f} s)")
        if rp.bag is not None:
            print(f"bag:     {rp.bag} (rosbag2 MCAP)")
    print(f"truth:   {paths.truth}")
    return 0
