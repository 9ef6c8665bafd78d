"""Benchmark the ATSP solvers on every shared TSPLIB and DRPP instance (docs/design.md section 4).

Solves each instance through ATSP -> STSP with the exact solver (median of ``--repeats`` runs), LKH and greedy,
prints a markdown table and writes the section ``## ATSP and DRPP solvers`` of benchmarks/RESULTS.md.
Targets: every TSPLIB instance proven optimal in under 30 s (rbg323 included), every P80 DRPP under 10 s.

    PYTHONPATH=. python benchmarks/bench_solvers.py [--repeats 3] [--time-limit 60] [--no-write]
    PYTHONPATH=. python benchmarks/bench_solvers.py --scale [--no-write]
    PYTHONPATH=. python benchmarks/bench_solvers.py --repeats 1 --only p43 P80-10-1.0   (a smoke run, writes nothing)

``--scale`` instead solves bigger instances with the default solver ``auto`` under the issue's time limits and
writes the section ``## ATSP and DRPP at scale``: rbg323 and stacker-crane ATSPs of the rbg family's structure
(358-443 cities, generated: the real rbg358/403/443 are not in ../shared/data) within 30 s, and Campos-style
DRPP instances of 160-240 vertices (generated, :mod:`instances`) within 60 s; wall time is the whole solve
(transform, LKH and, for DRPP, reading and shortest paths), checked against the limit.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import instances
import numpy as np
from _results import cpu_s, machine, own_cpu_s, write_section

from retailmap.routing import SolverParams, read_atsp, read_drpp, solve_atsp, tour_to_arc_order
from retailmap.routing.drpp_walk import campos_to_atsp, expand_walk
from retailmap.routing.solvers.mip_portfolio import describe_second_copy

REPO = Path(__file__).resolve().parents[1]
DATA = Path(os.environ.get("RETAILMAP_SHARED_DATA", REPO.parent / "shared" / "data"))
SECTION = "ATSP and DRPP solvers"


@dataclass
class Row:
    kind: str
    name: str
    n: int
    optimum: int
    cost: int
    bound: int | None
    optimal: bool
    seconds: float
    cpu: float
    own_cpu: float
    lkh_cost: int
    lkh_seconds: float
    greedy_cost: int


def _table(path: Path, sep: str | None) -> list[list[str]]:
    return [line.split(sep) for line in path.read_text().splitlines() if line.strip() and not line.startswith("#")]


def _solve_all(costs: np.ndarray, offset: int, repeats: int, time_limit: float) -> tuple:
    cpu0, own0 = cpu_s(), own_cpu_s()
    runs = [
        solve_atsp(costs, solver="exact", params=SolverParams(time_limit_s=time_limit), rng=0) for _ in range(repeats)
    ]
    cpu, own = (cpu_s() - cpu0) / repeats, (own_cpu_s() - own0) / repeats
    exact = runs[-1]
    lkh = solve_atsp(costs, solver="lkh", params=SolverParams(time_limit_s=time_limit), rng=0)
    greedy = solve_atsp(costs, solver="greedy")
    bound = None if exact.lower_bound is None else exact.lower_bound + offset
    seconds = statistics.median(r.seconds for r in runs)
    return exact, bound, seconds, (cpu, own), lkh, greedy


def run(repeats: int, time_limit: float, only: set[str] | None = None) -> list[Row]:
    rows = []
    for name, _, opt in _table(DATA / "tsplib" / "OPTIMA.txt", None):
        if only is not None and name not in only:
            continue
        inst = read_atsp(DATA / "tsplib" / f"{name}.atsp")
        exact, bound, seconds, cpu, lkh, greedy = _solve_all(inst.costs, 0, repeats, time_limit)
        rows.append(
            Row(
                "ATSP",
                name,
                inst.n,
                int(opt),
                exact.cost,
                bound,
                exact.optimal,
                seconds,
                *cpu,
                lkh.cost,
                lkh.seconds,
                greedy.cost,
            )
        )
        print(_line(rows[-1]), flush=True)
    for name, _, _, opt in _table(DATA / "drpp" / "OPTIMA.tsv", "\t"):
        if only is not None and name not in only:
            continue
        inst = read_drpp(DATA / "drpp" / name)
        start = time.monotonic()
        transform, paths = campos_to_atsp(inst)
        prep = time.monotonic() - start
        offset = transform.required_total
        exact, bound, seconds, cpu, lkh, greedy = _solve_all(transform.costs, offset, repeats, time_limit)
        walk = expand_walk(inst, paths, tour_to_arc_order(transform, exact.tour))
        if walk.cost != transform.route_cost(exact.cost):
            raise RuntimeError(f"{name}: expanded walk costs {walk.cost}, the tour {transform.route_cost(exact.cost)}")
        rows.append(
            Row(
                "DRPP",
                name,
                transform.costs.shape[0],
                int(opt),
                walk.cost,
                bound,
                exact.optimal,
                seconds + prep,
                *cpu,
                transform.route_cost(lkh.cost),
                lkh.seconds,
                transform.route_cost(greedy.cost),
            )
        )
        print(_line(rows[-1]), flush=True)
    return rows


HEADER = (
    "| kind | instance | n | optimum | exact cost | bound | optimal? | exact s | exact CPU s | own CPU s | lkh cost | "
    "lkh s | "
    "greedy cost |\n"
    "|---|---|---:|---:|---:|---:|:---:|---:|---:|---:|---:|---:|---:|"
)


def _line(r: Row) -> str:
    ok = "yes" if r.optimal and r.cost == r.optimum else "**NO**"
    return (
        f"| {r.kind} | {r.name} | {r.n} | {r.optimum} | {r.cost} | {r.bound} | {ok} | {r.seconds:.2f} | "
        f"{r.cpu:.2f} | {r.own_cpu:.2f} | {r.lkh_cost} | {r.lkh_seconds:.2f} | {r.greedy_cost} |"
    )


def _speed_lines(atsp: list[Row], drpp: list[Row]) -> list[str]:
    """The findings on time, for the kinds that were run (a smoke run with ``--only`` may lack one)."""
    out = []
    if atsp:
        out.append(
            f"- TSPLIB exact: max {max(r.seconds for r in atsp):.2f} s (target < 30 s), median "
            f"{statistics.median(r.seconds for r in atsp):.2f} s; rbg323 "
            f"{next((r.seconds for r in atsp if r.name == 'rbg323'), float('nan')):.2f} s; own CPU max "
            f"{max(r.own_cpu for r in atsp):.2f} s ({max(atsp, key=lambda r: r.own_cpu).name})."
        )
    if drpp:
        out.append(
            f"- DRPP P80 exact: max {max(r.seconds for r in drpp):.2f} s (target < 10 s), median "
            f"{statistics.median(r.seconds for r in drpp):.2f} s; own CPU max {max(r.own_cpu for r in drpp):.2f} s "
            f"({max(drpp, key=lambda r: r.own_cpu).name})."
        )
    return out


def report(rows: list[Row], repeats: int, load: str) -> str:
    atsp = [r for r in rows if r.kind == "ATSP"]
    drpp = [r for r in rows if r.kind == "DRPP"]
    all_ok = all(r.optimal and r.cost == r.optimum for r in rows)
    lkh_opt = sum(r.lkh_cost == r.optimum for r in rows)
    gap = [100.0 * (r.greedy_cost - r.optimum) / r.optimum for r in rows if r.optimum]
    lines = [
        machine() + f" Load average at the start: {load}. Exact seconds = median of {repeats} runs (DRPP: + "
        "shortest paths); exact CPU s = CPU seconds per run of this process and its children (LKH; from 40 vertices "
        "on, the second MIP copy in a worker process: "
        + describe_second_copy()
        + "); own CPU s = this process alone, which works from start to "
        "proof, so about the exact seconds of an idle 2-core machine (plus LKH's part). Both do not depend on the "
        "machine's load.",
        "Every instance goes ATSP -> 3-node STSP -> solver -> decode -> verify; DRPP costs are total closed-route "
        "costs (required arcs included), DRPP n = ATSP vertices = required arcs.",
        "",
        f"- All {len(rows)} instances proven optimal at the published optimum: {'yes' if all_ok else 'NO'}.",
        *_speed_lines(atsp, drpp),
        f"- LKH (1 run, no proof) hit the optimum on {lkh_opt}/{len(rows)}; greedy (nearest unvisited) is "
        f"{statistics.median(gap):.1f} % above the optimum (median).",
        "",
        HEADER,
        *(_line(r) for r in rows),
        "",
    ]
    return "\n".join(lines)


SCALE_SECTION = "ATSP and DRPP at scale"
OVERSHOOT_S = 1.0  # stated: a solve may end this much after its time limit (child process teardown, decode)


@dataclass
class ScaleRow:
    kind: str
    name: str
    n: int
    cost: int
    bound: int | None
    optimal: bool
    wall: float
    cpu: float
    own_cpu: float
    limit: float

    def line(self) -> str:
        gap = "" if self.bound is None or self.cost == 0 else f"{100.0 * (self.cost - self.bound) / self.cost:.3f}"
        return (
            f"| {self.kind} | {self.name} | {self.n} | {self.cost} | {self.bound} | {gap} | "
            f"{'yes' if self.optimal else '**no**'} | {self.wall:.1f} | {self.cpu:.1f} | {self.own_cpu:.1f} | "
            f"{self.limit:.0f} | {'yes' if self.within else '**NO**'} |"
        )

    @property
    def within(self) -> bool:
        return self.wall <= self.limit + OVERSHOOT_S


def _scale_rows(tmp: Path) -> list[ScaleRow]:
    rows = []
    atsp = [("rbg323 (TSPLIB)", read_atsp(DATA / "tsplib" / "rbg323.atsp").costs)]
    atsp += [(f"stacker-crane n={n} seed 0", instances.stacker_crane_atsp(n, 0)) for n in (358, 403, 443)]
    for name, costs in atsp:
        t, cpu, own = time.monotonic(), cpu_s(), own_cpu_s()
        r = solve_atsp(costs, params=SolverParams(time_limit_s=30.0), rng=0)
        wall, cpu, own = time.monotonic() - t, cpu_s() - cpu, own_cpu_s() - own
        rows.append(ScaleRow("ATSP", name, costs.shape[0], r.cost, r.lower_bound, r.optimal, wall, cpu, own, 30))
        print(rows[-1].line(), flush=True)
    for v in (160, 200, 240):
        for seed in (0, 1):
            path = instances.campos_drpp(tmp / f"C{v}-{seed}", v, v // 8, seed, parallel=seed == 1)
            t, cpu, own = time.monotonic(), cpu_s(), own_cpu_s()
            inst = read_drpp(path)
            transform, paths = campos_to_atsp(inst)
            left = 60.0 - (time.monotonic() - t)
            r = solve_atsp(transform.costs, params=SolverParams(time_limit_s=left), rng=0)
            walk = expand_walk(inst, paths, tour_to_arc_order(transform, r.tour))
            bound = None if r.lower_bound is None else transform.route_cost(r.lower_bound)
            name = f"Campos-style V={v} seed {seed}" + (" (parallel arcs)" if seed == 1 else "")
            n = transform.costs.shape[0]
            wall, cpu, own = time.monotonic() - t, cpu_s() - cpu, own_cpu_s() - own
            rows.append(ScaleRow("DRPP", name, n, walk.cost, bound, r.optimal, wall, cpu, own, 60))
            print(rows[-1].line(), flush=True)
    return rows


def scale_report(rows: list[ScaleRow], load: str) -> str:
    proven = sum(r.optimal for r in rows)
    inside = sum(r.within for r in rows)
    worst = max(rows, key=lambda r: r.wall / r.limit)
    return "\n".join(
        [
            machine() + f" Load average at the start: {load}. Solver `auto` (exact on the whole budget); "
            f"second MIP copy: {describe_second_copy()}.",
            "Wall s = the whole solve: transform and LKH included; DRPP also reading the file and shortest paths. "
            "CPU s = this process and its children (LKH, the second MIP copy) over the same span; own CPU s = this "
            "process alone.",
            "",
            f"- Proven optimal: {proven}/{len(rows)}; within the limit + {OVERSHOOT_S:.0f} s: {inside}/{len(rows)}; "
            f"slowest relative to its limit: {worst.name}, {worst.wall:.1f} s of {worst.limit:.0f} s.",
            "- Stacker-crane instances stand in for rbg358/403/443 (same family structure, not those instances).",
            "",
            "| kind | instance | n | cost | bound | gap % | proven | wall s | CPU s | own CPU s | limit s | within |",
            "|---|---|---:|---:|---:|---:|:---:|---:|---:|---:|---:|:---:|",
            *(r.line() for r in rows),
            "",
        ]
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--scale", action="store_true", help="the generated at-scale instances instead")
    ap.add_argument("--only", nargs="+", help="these shared instances only (a smoke run; implies --no-write)")
    args = ap.parse_args()
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    if args.scale:
        with tempfile.TemporaryDirectory() as tmp:
            text = scale_report(_scale_rows(Path(tmp)), load)
        print(text)
        if not args.no_write:
            write_section(SCALE_SECTION, text)
        return
    print(HEADER)
    rows = run(args.repeats, args.time_limit, None if args.only is None else set(args.only))
    text = report(rows, args.repeats, load)
    print()
    print(text)
    if not args.no_write and args.only is None:
        write_section(SECTION, text)


if __name__ == "__main__":
    main()
