"""The plan's driving distances fit its time limit: probe, project, coarsen with a warning."""

import numpy as np
import pytest

from retailmap.config import ConfigError
from retailmap.geometry import GridFrame, Pose2D
from retailmap.maps import load_map
from retailmap.routing.costs import PathParams
from retailmap.routing.graph_budget import fit_graph
from retailmap.routing.plan import PlanParams, plan_route
from retailmap.routing.solvers.base import SolverParams
from tests.conftest import REPO

MODEL = REPO / "store_maps" / "model_store.yaml"


def _aisles() -> tuple[np.ndarray, GridFrame]:
    """A 20 x 12 m floor at 0.05 m with three 1.2 m aisles between solid blocks."""
    free = np.ones((240, 400), dtype=bool)
    for c0 in (60, 160, 260):
        free[40:200, c0 : c0 + 76] = False
    return free, GridFrame(0.05, Pose2D(0.0, 0.0, 0.0), *free.shape)


def test_ample_budget_keeps_the_graph_asked_for():
    free, frame = _aisles()
    fit = fit_graph(free, frame, PathParams(resolution_m=0.10), 50, budget_s=1e6, max_resolution_m=0.3)
    assert fit.warning is None
    assert fit.graph.frame.resolution == pytest.approx(0.10)
    assert fit.projected_s > 0


def test_short_budget_coarsens_to_the_cap_and_says_so():
    """A budget far below the projection coarsens up to max_resolution_m; distances stay drivable and close."""
    free, frame = _aisles()
    fine = fit_graph(free, frame, PathParams(resolution_m=0.10), 50, budget_s=1e6, max_resolution_m=0.3).graph
    fit = fit_graph(free, frame, PathParams(resolution_m=0.10), 50, budget_s=1e-9, max_resolution_m=0.3)
    assert fit.graph.frame.resolution == pytest.approx(0.30)
    assert fit.warning is not None and "0.30 m path graph instead of 0.10 m" in fit.warning
    assert fit.graph.n_nodes < fine.n_nodes / 6
    # round the blocks from one corner to the far one: coarse cells cost a little length, never much
    a, b = np.array([[1.0, 1.0]]), np.array([[19.0, 11.0]])
    d_fine = fine.distances(fine.snap(a), fine.snap(b))[0, 0]
    d_coarse = fit.graph.distances(fit.graph.snap(a), fit.graph.snap(b))[0, 0]
    assert np.isfinite(d_coarse) and abs(d_coarse - d_fine) < 0.05 * d_fine


def test_plan_setup_share_is_validated():
    with pytest.raises(ConfigError):
        PlanParams(setup_share=1.0)
    with pytest.raises(ConfigError):
        PlanParams(max_path_resolution_m=0.0)


def _slow_probe(monkeypatch):
    """Make every distance matrix project at 1000 s, so the plan's budget is exceeded whatever the load."""
    from retailmap.routing import graph_budget

    monkeypatch.setattr(graph_budget, "_probe_seconds", lambda graph, n: 1000.0)


def test_plan_over_its_setup_share_coarsens_and_warns(monkeypatch):
    """A plan whose distances cannot fit its share of the limit is planned on a coarser graph, with a warning."""
    _slow_probe(monkeypatch)
    route = plan_route(
        load_map(MODEL),
        solver_params=SolverParams(time_limit_s=4.0),
        plan_params=PlanParams(max_path_resolution_m=0.2),
        solver="lkh",
    ).route
    assert any("0.20 m path graph" in w for w in route.warnings), route.warnings
    assert route.seconds < 4.0 + 2.0
    assert len(route.segments) > 0


def test_plan_cli_states_the_coarsening_on_stderr_and_in_route_json(tmp_path, capsys, monkeypatch):
    """`plan` writes what degraded the plan into route.json `warnings` and prints each on stderr."""
    _slow_probe(monkeypatch)
    from retailmap.cli import main
    from retailmap.documents.route import read_route

    cfg = tmp_path / "c.toml"
    cfg.write_text("[plan]\nmax_path_resolution_m = 0.2\n", encoding="utf-8")
    out = tmp_path / "r.json"
    argv = ["plan", str(MODEL), "--out", str(out), "--solver", "lkh", "--time-limit", "4", "--config", str(cfg)]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "warning: driving distances on a 0.20 m path graph" in err
    doc = read_route(out)
    assert any("0.20 m path graph" in w for w in doc.get("warnings", []))
