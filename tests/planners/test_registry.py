"""A planner registered in one place is known everywhere: the command line, a study, its
log, table and figures, and QuerySolver; unknown names are refused by name."""

from __future__ import annotations

import sqlite3

import pytest

from gridplan_ompl import GridplanInputError
from gridplan_ompl.benchmark import StudyConfig, run_study
from gridplan_ompl.cli import main
from gridplan_ompl.planners import GridAStar
from gridplan_ompl.planners.registry import (
    PlannerEntry,
    colour,
    grid_planners,
    make_planner,
    planner_entry,
    planner_names,
    register,
    unregister,
    weighted_planners,
)

from ..support.data import MOVINGAI


class ToyAStar(GridAStar):
    """A planner of the test's own: GridAStar under another name."""


@pytest.fixture
def toy():
    register(PlannerEntry("ToyAStar", ToyAStar, grid=True, weighted=True, colour="tab:olive"))
    yield
    unregister("ToyAStar")


def test_the_registry_knows_ours_and_ompls_with_what_each_takes():
    assert planner_names()[:5] == grid_planners()
    assert set(weighted_planners()) == set(grid_planners()) - {"ThetaStar"}
    assert planner_entry("kBITstar").planner == "ompl.geometric:BITstar"
    assert colour("JumpAStar") == "tab:red" and colour("NotAPlanner") == "tab:gray"
    with pytest.raises(GridplanInputError, match=r"unknown planner 'AStar'; choose one of Grid"):
        planner_entry("AStar")


def test_a_weight_goes_only_to_planners_that_take_one(tmp_path):
    from gridplan_ompl import make_setup

    si = make_setup(scenario="case2").getSpaceInformation()
    assert make_planner("JumpAStar", si, 0.1, weight=2.0).weight == 2.0
    with pytest.raises(GridplanInputError, match=r"planner ThetaStar takes no heuristic weight"):
        make_planner("ThetaStar", si, 0.1, weight=2.0)
    assert make_planner("RRTConnect", si, 0.1).getName() == "RRTConnect"


def test_a_registered_planner_plans_from_the_command_line(toy, tmp_path, capsys):
    scen = MOVINGAI / "arena.map.scen"
    out = tmp_path / "plan"
    status = main(
        ["plan", "--world", str(MOVINGAI / "arena.map"), "--scenarios", str(scen), "--case", "3",
         "--planner", "ToyAStar", "--out", str(out)]
    )  # fmt: skip
    assert status == 0
    printed = capsys.readouterr().out
    assert "ToyAStar" in printed and (out / "path.csv").exists()


def test_a_registered_planner_runs_in_a_study_with_its_log_and_figures(toy, tmp_path):
    config = StudyConfig(
        out=tmp_path, name="toy", planners=("ToyAStar", "GridAStar"), cases=("3",), runs=1,
        time_limit=2.0, world=MOVINGAI / "arena.map", scenarios=MOVINGAI / "arena.map.scen",
    )  # fmt: skip
    result = run_study(config, show_progress=False)
    with sqlite3.connect(result.database) as db:
        names = {name for (name,) in db.execute("SELECT name FROM plannerConfigs")}
    assert {"geometric_ToyAStar", "geometric_GridAStar"} <= names
    assert "ToyAStar" in result.table.read_text()
    assert {path.name for path in result.figures} >= {"paths_3.png", "expanded_3.png"}
