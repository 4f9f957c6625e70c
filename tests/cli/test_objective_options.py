"""``--objective`` and ``--weight`` of ``gridplan plan`` and ``gridplan compare``: the
objective named is the one planned for, measured and drawn; bad values are refused."""

from __future__ import annotations

import contextlib
import io
import math
import sqlite3
from pathlib import Path

import numpy as np
import pytest

from gridplan_ompl import ClearanceObjective, make_setup
from gridplan_ompl.cli import main
from gridplan_ompl.cli.plan import plan_figure
from gridplan_ompl.planners.registry import ObjectiveChoice
from gridplan_ompl.robot import load_robot
from gridplan_ompl.runs.queries import QuerySolver
from gridplan_ompl.trajectory.inputs import path_points
from gridplan_ompl.world import load_world

from ..support.data import DEPOT

START, GOAL = (2.0, 2.0), (28.0, 13.0)
QUERY = [f"--start={START[0]},{START[1]}", f"--goal={GOAL[0]},{GOAL[1]}"]
CLEARANCE = ["--objective", "clearance:0.8,3"]
SHUT_IN = (18.3, 3.2)  # a goal in a closed room of the depot


def run(*arguments: object) -> tuple[int, str, str]:
    """``gridplan ARGUMENTS`` in this process: (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(argument) for argument in arguments])
    return status, out.getvalue(), err.getvalue()


def printed(output: str, label: str) -> float:
    line = next(line for line in output.splitlines() if line.startswith(f"{label} "))
    return float(line.split()[1])


def path_cost(path: np.ndarray, objective) -> float:
    si = objective.getSpaceInformation()
    a, b = si.allocState(), si.allocState()
    total = 0.0
    for (a[0], a[1]), (b[0], b[1]) in zip(path[:-1].tolist(), path[1:].tolist(), strict=True):
        total += objective.motionCost(a, b).value()
    return total


@pytest.fixture(scope="module")
def plans(tmp_path_factory) -> dict[str, tuple[int, str, Path]]:
    folder = tmp_path_factory.mktemp("objectives")
    options = {"length": [], "clearance": CLEARANCE, "weighted": ["--weight", "2"]}
    done = {}
    for name, extra in options.items():
        out = folder / name
        status, stdout, _ = run(
            "plan", "--world", DEPOT, *QUERY, "--planner", "ModifiedAStar", "--out", out, *extra
        )
        done[name] = (status, stdout, out)
    return done


@pytest.fixture(scope="module")
def depot_objective():
    """The objective of CLEARANCE on the depot, made independently of the command."""
    ss = make_setup(start=START, goal=GOAL, world=load_world(DEPOT))
    si = ss.getSpaceInformation()
    return ss, ClearanceObjective(si, 0.8, 3.0, integration_step=math.sqrt(2.0) * 0.05)


def read_path(out: Path) -> np.ndarray:
    return np.loadtxt(out / "path.csv", delimiter=",", skiprows=1)


def test_plan_optimises_and_reports_the_clearance_objective(plans, depot_objective):
    _, objective = depot_objective
    (status, stdout, out), (_, shortest_out, shortest) = plans["clearance"], plans["length"]
    assert status == 0
    assert "objective   clearance (inflation radius 0.8 m, cost scaling 3/m" in stdout
    path = read_path(out)
    cost = printed(stdout, "cost")
    assert cost == pytest.approx(path_cost(path, objective), abs=1e-3)
    assert cost > printed(stdout, "length")
    # The shortest path is shorter, and dearer under the objective.
    assert printed(shortest_out, "length") < printed(stdout, "length")
    assert path_cost(read_path(shortest), objective) > cost
    assert printed(shortest_out, "cost") == pytest.approx(printed(shortest_out, "length"))


def test_a_weighted_search_expands_fewer_nodes_within_its_bound(plans):
    (status, weighted, _), (_, optimal, _) = plans["weighted"], plans["length"]
    assert status == 0
    assert "weight 2" in weighted
    assert printed(weighted, "expanded") < printed(optimal, "expanded")
    assert printed(optimal, "length") <= printed(weighted, "length") + 1e-3
    assert printed(weighted, "length") <= 2 * printed(optimal, "length")


@pytest.mark.parametrize("objective", [ObjectiveChoice(), ObjectiveChoice("clearance", 0.8, 3.0)])
def test_the_plan_figure_colours_the_cost_field_of_an_objective_other_than_length(objective):
    world = load_world(DEPOT)
    solver = QuerySolver(world, load_robot(), "ModifiedAStar", 0.05, 10.0, objective=objective)
    result = solver.solve(START, GOAL)
    simplified, _ = solver.trajectory(result.path)
    figure = plan_figure(solver, result, path_points(simplified), START, GOAL)
    # A colour bar beside the floor plan, and the cost in the title.
    assert len(figure.axes) == (1 if objective.is_length else 2)
    assert ("cost" in figure.axes[0].get_title()) is not objective.is_length


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (["--objective", "smoothness"], "unknown objective 'smoothness'"),
        (["--objective", "clearance:0.6"], "give clearance:RADIUS,SCALE"),
        (["--objective", "clearance:wide,3"], "'wide' is not a number"),
        (["--objective", "clearance:-1,3"], "inflation radius (m) must be a finite number > 0"),
        (["--objective", "length:2"], "length takes no parameters"),
        (["--weight", "0.5"], "weight 0.5 is below 1"),
        (["--planner", "ThetaStar", "--weight", "1.5"], "ThetaStar takes no heuristic weight"),
    ],
)
def test_bad_objectives_and_weights_are_refused_before_anything_is_written(
    tmp_path, options, message
):
    status, _, stderr = run("plan", "--world", DEPOT, *QUERY, "--out", tmp_path / "p", *options)
    assert status == 2
    assert message in stderr and len(stderr.strip().splitlines()) == 1
    assert not (tmp_path / "p").exists()


def test_a_study_records_the_objective_and_each_runs_cost(tmp_path):
    scenarios = tmp_path / "scenarios.yaml"
    scenarios.write_text(
        f"across: {{start: {list(START)}, goal: {list(GOAL)}}}\n"
        f"shut_in: {{start: {list(START)}, goal: {list(SHUT_IN)}}}\n"
    )
    status, _, _ = run(
        "compare", "--world", DEPOT, "--scenarios", scenarios, "--planners",
        "ModifiedAStar,RRTConnect", "--runs", "1", "--time-limit", "1", *CLEARANCE,
        "--weight", "1.5", "--out", tmp_path, "--no-progress",
    )  # fmt: skip
    assert status == 0
    folder = tmp_path / "depot"
    table = (folder / "table1.md").read_text()
    assert "The objective was clearance:0.8,3" in table
    assert "searched with weight 1.5" in table
    assert "| length (m) | cost |" in table
    with sqlite3.connect(folder / "depot.db") as db:
        recorded = set(db.execute("SELECT objective, heuristic_weight FROM experiments"))
        assert recorded == {("clearance:0.8,3", 1.5)}
        runs = db.execute(
            "SELECT plannerConfigs.name, solution_length, objective_cost FROM runs "
            "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id WHERE solved = 1"
        ).fetchall()
    assert {name for name, *_ in runs} == {"geometric_ModifiedAStar", "geometric_RRTConnect"}
    costs = {name.removeprefix("geometric_"): (length, cost) for name, length, cost in runs}
    assert all(cost >= length for length, cost in costs.values())
    length, cost = costs["ModifiedAStar"]
    assert cost > length
    assert (folder / "paths_across.png").exists()
    # Every status is named in the log and the database, INFEASIBLE too.
    log = (folder / "depot.shut_in.log").read_text()
    assert "|Crash|Abort|Infeasible\n" in log
    with sqlite3.connect(folder / "depot.db") as db:
        (status,) = db.execute(
            "SELECT enums.description FROM runs JOIN experiments ON runs.experimentid = "
            "experiments.id JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id JOIN "
            "enums ON enums.name = 'status' AND enums.value = runs.status WHERE "
            "experiments.scenario = 'shut_in' AND plannerConfigs.name = 'geometric_ModifiedAStar'"
        ).fetchone()
    assert status == "Infeasible"
