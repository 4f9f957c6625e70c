"""OMPL's own demos and tests with our planners swapped in, nothing else changed: the
Point2D maze demo (examples/point2d_maze.py, on OMPL's maze images), the 2D problem of
OMPL's Python test suite (a free square whose checker takes 1 ms a state) and the flow
of OptimalPlanning.py (a planner driven alone, ``solve(seconds)``)."""

from __future__ import annotations

import math
import time

import pytest
from ompl import base as ob

from gridplan_ompl import GridAStar, JumpAStar, JumpPointSearch, ModifiedAStar, ThetaStar

from ..support.data import OMPL_MAZES
from ..support.ompl_demos import (
    free_square,
    maze_setup,
    optimal_planning_problem,
    point2d_demo,
)

EXACT = ob.PlannerStatus.EXACT_SOLUTION
# Our cell is 4 x 4 pixels: the mazes' corridors are 10 pixels wide or more.
CELL = 4.0


@pytest.fixture(scope="module")
def point2d():
    return point2d_demo()


def demo_maze(point2d, name: str, planner_class):
    return maze_setup(
        point2d, OMPL_MAZES / f"{name}.ppm", lambda si: planner_class(si, resolution=CELL)
    )


@pytest.fixture
def checker_calls(point2d, monkeypatch):
    """Counts the calls of the demo's own checker (patched before the environment binds it)."""
    calls = [0]
    original = point2d.Plane2DEnvironment.isStateValid

    def counting(self, state):
        calls[0] += 1
        return original(self, state)

    monkeypatch.setattr(point2d.Plane2DEnvironment, "isStateValid", counting)
    return calls


@pytest.mark.parametrize(
    ("name", "planner_class"),
    [("normal", JumpAStar), ("thick", ModifiedAStar), ("thin", JumpPointSearch)],
)
def test_each_connected_maze_is_solved_asking_the_checker_less_than_once_a_pixel(
    point2d, checker_calls, name, planner_class
):
    # How fast (within SimpleSetup's default second) is benchmarks/ompl_demos_benchmark.py's to
    # measure; what makes it fast is checked here: the cells and moves the search reaches
    # are asked about, not the whole grid (an eager grid asks about 3 times per pixel).
    environment, start, goal = demo_maze(point2d, name, planner_class)
    ss = environment.ss_
    assert ss.solve(60.0).getStatus() == EXACT
    pixels = environment.ppm_.getWidth() * environment.ppm_.getHeight()
    assert 0 < checker_calls[0] < pixels
    path = ss.getSolutionPath()
    assert path.check()
    first, last = path.getState(0), path.getState(path.getStateCount() - 1)
    assert (first[0], first[1]) == start and (last[0], last[1]) == goal


def test_the_maze_without_a_way_through_is_infeasible_not_a_timeout(point2d):
    environment, _, _ = demo_maze(point2d, "big", ModifiedAStar)
    # Within 1 s on a quiet machine (benchmarks/ompl_demos_benchmark.py); here, whenever it ends.
    assert environment.ss_.solve(60.0).getStatus() == ob.PlannerStatus.INFEASIBLE


def test_the_demos_ten_solves_after_clear_each_find_the_path(point2d):
    environment, start, goal = demo_maze(point2d, "thin", ThetaStar)
    assert environment.plan(start, goal)
    assert environment.ss_.getProblemDefinition().getSolutionCount() == 10


def test_the_test_suites_one_millisecond_checker_is_solved_within_its_five_seconds():
    calls = 0

    def is_valid(state) -> bool:
        nonlocal calls
        calls += 1
        time.sleep(0.001)
        return True

    ss = free_square(is_valid)
    ss.setPlanner(ModifiedAStar(ss.getSpaceInformation(), resolution=0.05))
    assert ss.solve(5.0).getStatus() == EXACT
    # The grid has 1,600 cells and 6,200 moves of two or three states each: a search
    # along the diagonal asks about a fraction of them.
    assert calls < 3000


@pytest.mark.parametrize("planner_class", [GridAStar, ModifiedAStar, JumpAStar, ThetaStar])
@pytest.mark.parametrize("resolution", [0.1, 0.02])
def test_in_free_space_the_path_runs_straight_from_the_exact_start_to_the_exact_goal(
    planner_class, resolution
):
    ss = free_square(lambda state: True)
    planner = planner_class(ss.getSpaceInformation(), resolution=resolution)
    ss.setPlanner(planner)
    assert ss.solve(5.0).getStatus() == EXACT
    path = ss.getSolutionPath()
    points = [(path.getState(k)[0], path.getState(k)[1]) for k in range(path.getStateCount())]
    assert points[0] == (-0.5, -0.5) and points[-1] == (0.5, 0.5)
    # No detour through the centres of the cells the ends lie on (at 0.02 those centres
    # are (-0.49, -0.49) and (0.51, 0.51): past the goal and back).
    assert path.length() == pytest.approx(math.sqrt(2.0), abs=1e-12)
    if planner_class is ThetaStar:
        assert len(points) == 2


@pytest.mark.parametrize(
    "planner_class", [GridAStar, ModifiedAStar, JumpAStar, JumpPointSearch, ThetaStar]
)
def test_optimal_plannings_flow_runs_with_the_planner_alone(planner_class):
    si, pdef = optimal_planning_problem()
    objective = ob.PathLengthOptimizationObjective(si)
    pdef.setOptimizationObjective(objective)
    planner = planner_class(si, resolution=0.05)
    planner.setProblemDefinition(pdef)
    planner.setup()
    assert planner.solve(1.0).getStatus() == EXACT
    path = pdef.getSolutionPath()
    assert path.check()
    # Round the disc: the shortest way is two tangents and an arc. A grid path is longer,
    # by at most the octile metric's 8 % and a cell's detour round the disc; Theta*'s
    # any-angle path, whose corners are cell centres, by a few per cent.
    corner = math.sqrt(0.5)
    shortest = 2 * math.sqrt(corner**2 - 0.25**2) + 0.25 * (math.pi - 2 * math.acos(0.25 / corner))
    bound = 1.05 if planner_class is ThetaStar else 1.12
    assert shortest < path.length() < bound * shortest
    assert path.cost(objective).value() == pytest.approx(path.length())
