"""The grid planners' shared behaviour: optimal lengths against an independent Dijkstra on
occupancy arrays and the MovingAI optimum, JumpAStar's completeness, the OMPL statuses and
messages of every way a query fails, how the start and goal join the grid, the solution path
and its statistics, a resumable search; and on the lab with real FCL: valid paths, the
paper's cases, stopping, cached validity (counted in checker queries), and
ompl.tools.Benchmark."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from ompl import base as ob
from ompl import geometric as og
from ompl import tools as ot
from ompl import util as ou

from gridplan_ompl import (
    CollisionModel,
    FclValidityChecker,
    GridAStar,
    GridplanInputError,
    JumpAStar,
    JumpPointSearch,
    ModifiedAStar,
    ThetaStar,
    load_scenarios,
    make_setup,
)
from gridplan_ompl.planners import search
from gridplan_ompl.planners.base import SearchStats
from gridplan_ompl.trajectory.inputs import path_points

from ..support.gridworld import (
    EXACT,
    INFEASIBLE,
    MOVINGAI,
    ArrayChecker,
    array_setup,
    dense,
    dijkstra_length,
    inflate,
    movingai_queries,
    occupancy_problems,
    read_movingai_map,
    set_query,
    solve,
)
from .graphs import random_free, whole_graph

PROPERTY = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.mark.parametrize(
    ("planner_class", "corner_cutting"),
    [(ModifiedAStar, False), (JumpPointSearch, False), (GridAStar, True)],
)
@PROPERTY
@given(problem=occupancy_problems())
def test_length_equals_dijkstra_on_the_planners_own_graph(planner_class, corner_cutting, problem):
    """ModifiedAStar and JumpPointSearch: no corner cutting; GridAStar: diagonals between
    any two free cells."""
    free, start, goal = problem
    ss = array_setup(free, start, goal)
    status, length = solve(ss, planner_class(ss.getSpaceInformation(), resolution=1.0))
    expected = dijkstra_length(free, start, goal, corner_cutting=corner_cutting)
    assert status == (EXACT if math.isfinite(expected) else INFEASIBLE)
    if math.isfinite(expected):
        assert length == pytest.approx(expected, abs=1e-9)
        assert ss.getSolutionPath().check()


@settings(
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(occupancy_problems(max_size=40, max_blocked=0.15), st.sampled_from([1.0, 1.5, 2.0, 2.3]))
def test_modified_astar_with_robot_radius_equals_dijkstra_on_the_inflated_grid(problem, radius):
    free, start, goal = problem
    inflated = inflate(free, radius)
    assume(inflated[start] and inflated[goal])
    ss = array_setup(free, start, goal)
    planner = ModifiedAStar(ss.getSpaceInformation(), resolution=1.0, robot_radius=radius)
    status, length = solve(ss, planner)
    expected = dijkstra_length(inflated, start, goal, corner_cutting=False)
    assert status == (EXACT if math.isfinite(expected) else INFEASIBLE)
    if math.isfinite(expected):
        assert length == pytest.approx(expected, abs=1e-9)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(occupancy_problems())
def test_jump_astar_is_complete_and_never_beats_the_optimum(problem):
    free, start, goal = problem
    ss = array_setup(free, start, goal)
    si = ss.getSpaceInformation()
    status, length = solve(ss, JumpAStar(si, resolution=1.0))
    expected = dijkstra_length(free, start, goal, corner_cutting=False)
    if not math.isfinite(expected):
        assert status == INFEASIBLE
        return
    assert status == EXACT
    assert length >= expected - 1e-9
    path = ss.getSolutionPath()
    assert path.check()
    for k in range(path.getStateCount() - 1):  # single steps or jumps of two cells
        a, b = path.getState(k), path.getState(k + 1)
        step = (abs(b[0] - a[0]), abs(b[1] - a[1]))
        assert step in {(1, 0), (0, 1), (1, 1), (2, 0), (0, 2), (2, 2)}


def test_jump_astar_expands_fewer_nodes_than_modified_astar_in_open_space():
    free = np.ones((60, 40), dtype=bool)
    free[30, 5:35] = False
    ss = array_setup(free, (3, 20), (55, 21))
    si = ss.getSpaceInformation()
    modified, jump = ModifiedAStar(si, resolution=1.0), JumpAStar(si, resolution=1.0)
    assert solve(ss, modified)[0] == EXACT
    assert solve(ss, jump)[0] == EXACT
    assert jump.stats.expanded < 0.55 * modified.stats.expanded


def test_grid_astar_squeezes_between_diagonal_obstacles_modified_astar_does_not():
    free = np.ones((2, 2), dtype=bool)
    free[1, 0] = free[0, 1] = False
    ss = array_setup(free, (0, 0), (1, 1))
    si = ss.getSpaceInformation()
    status, length = solve(ss, GridAStar(si, resolution=1.0))
    assert status == EXACT and length == pytest.approx(math.sqrt(2))
    assert solve(ss, ModifiedAStar(si, resolution=1.0))[0] == INFEASIBLE
    assert solve(ss, JumpAStar(si, resolution=1.0))[0] == INFEASIBLE


def test_stats_count_steps_and_cost_in_the_papers_units():
    free = np.ones((10, 10), dtype=bool)
    ss = array_setup(free, (0, 0), (7, 3))
    planner = ModifiedAStar(ss.getSpaceInformation(), resolution=1.0)
    assert solve(ss, planner)[0] == EXACT
    assert planner.stats.path_steps == 7  # 3 diagonal + 4 orthogonal
    assert planner.stats.grid_cost == 3 * 14 + 4 * 10
    assert planner.stats.expanded >= planner.stats.path_steps + 1
    assert planner.stats.generated >= planner.stats.expanded
    jump = JumpAStar(ss.getSpaceInformation(), resolution=1.0)
    assert solve(ss, jump)[0] == EXACT
    assert jump.stats.grid_cost == 3 * 14 + 4 * 10
    assert jump.stats.path_steps < 7


@pytest.mark.parametrize("heuristic", ["octile", "euclidean", "paper"])
@pytest.mark.parametrize("planner_class", [GridAStar, ModifiedAStar, JumpAStar, JumpPointSearch])
def test_every_heuristic_keeps_the_optimal_length(planner_class, heuristic):
    rng = np.random.default_rng(3)
    free = rng.random((50, 50)) > 0.25
    free[2, 2] = free[47, 45] = True
    ss = array_setup(free, (2, 2), (47, 45))
    planner = planner_class(ss.getSpaceInformation(), resolution=1.0, heuristic=heuristic)
    status, length = solve(ss, planner)
    default = planner_class(ss.getSpaceInformation(), resolution=1.0)
    assert status == EXACT
    assert length == pytest.approx(solve(ss, default)[1], abs=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"resolution": 0.0}, "must be a finite number > 0"),
        ({"resolution": float("nan")}, "finite"),
        ({"resolution": 50.0}, "coarser than the space"),
        ({"resolution": 1e-4}, "more than"),
        ({"heuristic": "manhattan"}, "unknown heuristic"),
    ],
)
def test_bad_planner_settings_are_refused_at_construction(kwargs, message):
    ss = array_setup(np.ones((10, 10), dtype=bool), (0, 0), (9, 9))
    with pytest.raises(GridplanInputError, match=message):
        ModifiedAStar(ss.getSpaceInformation(), **kwargs)
    with pytest.raises(GridplanInputError, match="robot_radius"):
        ModifiedAStar(ss.getSpaceInformation(), robot_radius=-1.0)


@pytest.mark.parametrize("name", ["arena", "den312d"])
def test_modified_astar_reproduces_every_movingai_optimal_length(name):
    free = read_movingai_map(MOVINGAI / f"{name}.map")
    queries = list(movingai_queries(name))
    assert len(queries) > 100
    ss = array_setup(free, queries[0][0], queries[0][1])
    planner = ModifiedAStar(ss.getSpaceInformation(), resolution=1.0)
    jump = JumpAStar(ss.getSpaceInformation(), resolution=1.0)
    for start, goal, optimal, tolerance in queries:
        set_query(ss, start, goal)
        ss.setPlanner(planner)
        assert ss.solve(10.0).getStatus() == EXACT, (start, goal)
        length = ss.getSolutionPath().length()
        assert length == pytest.approx(optimal, abs=tolerance), (start, goal)
        set_query(ss, start, goal)
        ss.setPlanner(jump)
        assert ss.solve(10.0).getStatus() == EXACT, (start, goal)
        assert ss.getSolutionPath().length() >= optimal - tolerance


ALL_PLANNERS = (GridAStar, ModifiedAStar, JumpAStar, JumpPointSearch, ThetaStar)


def state(si: ob.SpaceInformation, x: float, y: float) -> ob.State:
    s = si.allocState()
    s[0], s[1] = x, y
    return s


def solve_between(ss, planner, start, goal, budget: float = 10.0):
    """Solve from the exact states ``start`` to ``goal`` (x, y) with ``planner``."""
    si = ss.getSpaceInformation()
    ss.clear()
    ss.setStartAndGoalStates(state(si, *start), state(si, *goal))
    ss.setPlanner(planner)
    return ss.solve(budget).getStatus()


@pytest.fixture
def informed():
    """OMPL's INFO lines printed too (the session shows warnings and errors only)."""
    ou.setLogLevel(ou.LOG_INFO)
    yield
    ou.setLogLevel(ou.LOG_WARN)


def logged(output: str, level: str, planner, message: str) -> bool:
    """Does OMPL's ``output`` hold the line ``level: <planner>: message``, exactly?"""
    return any(
        head.strip() == level and rest.strip() == f"{planner.getName()}: {message}"
        for head, _, rest in (line.partition(":") for line in output.splitlines())
    )


@pytest.mark.parametrize("planner_class", ALL_PLANNERS)
def test_each_failing_query_gets_its_status_and_a_log_line(planner_class, capfd, informed):
    free = np.ones((6, 5), dtype=bool)
    free[3, :] = False  # a wall: the right part is unreachable from the left
    ss = array_setup(free, (0, 0), (5, 4))
    si = ss.getSpaceInformation()
    planner = planner_class(si, resolution=1.0)
    cases = {
        "infeasible": ((0.5, 0.5), (5.5, 4.5), INFEASIBLE),
        "start in the wall": ((3.5, 2.5), (0.5, 0.5), ob.PlannerStatus.INVALID_START),
        "goal in the wall": ((0.5, 0.5), (3.2, 1.5), ob.PlannerStatus.INVALID_GOAL),
        "goal out of bounds": ((0.5, 0.5), (6.5, 1.5), ob.PlannerStatus.INVALID_GOAL),
    }
    for name, (start, goal, expected) in cases.items():
        capfd.readouterr()
        assert solve_between(ss, planner, start, goal) == expected, name
        captured = capfd.readouterr()  # OMPL prints INFO lines on stdout, the rest on stderr
        log = captured.out + captured.err
        message = {
            INFEASIBLE: "no path found (reachable cells exhausted)",
            ob.PlannerStatus.INVALID_START: "the start state is invalid or out of bounds",
            ob.PlannerStatus.INVALID_GOAL: "the goal is invalid or out of bounds",
        }[expected]
        # An exhausted search is news, not a warning: INFO (stdout); the others warn.
        stream, level = (
            (captured.out, "Info") if expected == INFEASIBLE else (captured.err, "Warning")
        )
        assert logged(stream, level, planner, message), (name, log)
        assert "Traceback" not in log
        assert planner.last_path is None
    assert planner.stats.expanded == 0 and len(planner.expanded_cells()) == 0


class MiscountingChecker(ArrayChecker):
    """Answers batches of more than ten states with one answer too few."""

    def are_valid(self, points: np.ndarray) -> np.ndarray:
        valid = np.array([self.free[int(x), int(y)] for x, y in points])
        return valid[:-1] if len(points) > 10 else valid


@pytest.mark.parametrize("planner_class", ALL_PLANNERS)
def test_an_error_inside_a_solve_is_a_crash_with_its_traceback_in_the_log(planner_class, capfd):
    """An exception escaping into OMPL would abort a whole Benchmark: the solve reports
    CRASH and logs the exception, then its traceback (OMPL cuts a message at 1 KB)."""
    ss = array_setup(np.ones((6, 6), dtype=bool), (0, 0), (5, 5))
    si = ss.getSpaceInformation()
    ss.setStateValidityChecker(MiscountingChecker(si, np.ones((6, 6), dtype=bool)))
    planner = planner_class(si, resolution=1.0)
    ss.setPlanner(planner)
    capfd.readouterr()
    assert ss.solve(10.0).getStatus() == ob.PlannerStatus.CRASH
    err = capfd.readouterr().err
    message = (
        "GridplanInputError: the validity checker's are_valid returned shape (35,) for 36 "
        "queries; it must return one bool per query"
    )
    assert f"Error:   {planner.getName()}: {message}\nTraceback (most recent call last):" in err


class PointGoal(ob.Goal):
    """A goal that is no region: it says whether a state satisfies it, nothing more."""

    def isSatisfied(self, state: ob.State) -> bool:
        return state[0] > 4.0


@pytest.mark.parametrize("planner_class", ALL_PLANNERS)
def test_a_goal_that_is_no_region_is_refused_by_name(planner_class, capfd):
    ss = array_setup(np.ones((5, 5), dtype=bool), (0, 0), (4, 4))
    si = ss.getSpaceInformation()
    ss.getProblemDefinition().setGoal(PointGoal(si))
    planner = planner_class(si, resolution=1.0)
    ss.setPlanner(planner)
    capfd.readouterr()
    assert ss.solve(5.0).getStatus() == ob.PlannerStatus.UNRECOGNIZED_GOAL_TYPE
    log = capfd.readouterr().err
    assert logged(
        log,
        "Error",
        planner,
        "a goal of type PointGoal is not one the grid planners plan for: give a GoalState, "
        "GoalStates or a GoalRegion with distanceGoal",
    )
    assert "Traceback" not in log


def test_a_start_or_goal_whose_neighbouring_cells_are_all_refused_is_invalid(capfd):
    """The cells around a valid state are all too close to a blocked cell for the robot.

    The footprint refuses every cell within the robot radius (2.3) of the blocked cell
    (6, 6) or of the grid's border: the 3 x 3 cells around ``near`` are all within
    sqrt(5) of (6, 6); ``far``'s cell (2, 2) and (10, 2) are clear of both."""
    free = np.ones((13, 13), dtype=bool)
    free[6, 6] = False
    ss = array_setup(free, (0, 0), (12, 12))
    si = ss.getSpaceInformation()
    planner = ModifiedAStar(si, resolution=1.0, robot_radius=2.3)
    far, near = (2.5, 2.5), (6.5, 5.5)  # near: next to the blocked cell
    capfd.readouterr()
    assert solve_between(ss, planner, near, far) == ob.PlannerStatus.INVALID_START
    message = "the start reaches no free grid cell"
    assert logged(capfd.readouterr().err, "Warning", planner, message)
    assert solve_between(ss, planner, far, near) == ob.PlannerStatus.INVALID_GOAL
    message = "the goal reaches no free grid cell"
    assert logged(capfd.readouterr().err, "Warning", planner, message)
    assert solve_between(ss, planner, far, (10.5, 2.5)) == EXACT


def test_the_robot_radius_is_in_metres_at_any_resolution():
    """At 0.5 m cells a 1 m radius reaches 2 cells: a cell is accepted when every cell
    whose centre is within 1 m of its centre is free (cells beyond the grid are not)."""
    free = random_free(3, shape=(12, 10), blocked=0.05)
    free[0, 0] = free[-1, -1] = True  # the query's ends
    ss = array_setup(free, (0, 0), (11, 9))
    si = ss.getSpaceInformation()
    planner = ModifiedAStar(si, resolution=0.5, robot_radius=1.0)
    solve(ss, planner)
    graph = planner.search_graph()
    valid, spec = graph.validity.cell_valid, graph.spec
    nx, ny = spec.shape
    for i, j in np.ndindex(nx, ny):
        near = [
            (a, b)
            for a, b in itertools.product(range(i - 2, i + 3), range(j - 2, j + 3))
            if math.dist(spec.centre(i, j), spec.centre(a, b)) <= 1.0
        ]
        expected = all(0 <= a < nx and 0 <= b < ny and valid[a, b] for a, b in near)
        assert graph.accepted[i, j] == expected, (i, j)
    assert graph.accepted.any() and not graph.accepted[valid].all()
    with pytest.raises(GridplanInputError) as refused:
        ModifiedAStar(si, robot_radius=-1.0)
    assert str(refused.value) == "robot_radius (m) must be a finite number >= 0, got -1.0"


@pytest.mark.parametrize("planner_class", ALL_PLANNERS)
def test_a_stop_request_before_the_search_is_a_timeout_that_expands_nothing(planner_class, capfd):
    ss = array_setup(random_free(1), (0, 0), (13, 10))
    ss.getProblemDefinition().clearSolutionPaths()
    si = ss.getSpaceInformation()
    ss.setPlanner(planner_class(si, resolution=1.0))
    # The first solve builds the shared validity grid; the second finds it built.
    planner = planner_class(si, resolution=1.0)
    set_query(ss, (0, 0), (0, 1))
    solve(ss, planner_class(si, resolution=1.0))
    set_query(ss, (0, 0), (13, 10))
    ss.setPlanner(planner)
    capfd.readouterr()
    assert ss.solve(ob.PlannerTerminationCondition(lambda: True)).getStatus() == (
        ob.PlannerStatus.TIMEOUT
    )
    assert planner.stats.expanded == 0 and planner.last_path is None
    # A timeout is OMPL's to report: the planner adds no warning of its own.
    assert f"{planner.getName()}:" not in capfd.readouterr().err


def test_the_start_joins_its_own_cell_when_it_can_else_the_nearest_accepted_one():
    free = np.ones((8, 8), dtype=bool)
    free[3, 3] = False
    ss = array_setup(free, (0, 0), (7, 7))
    si = ss.getSpaceInformation()
    goal = (6.5, 6.5)
    # On the border between cells (0, 0) and (1, 0), as near to either centre: its own,
    # the cell it lies in (the upper one), wins.
    planner = ModifiedAStar(si, resolution=1.0)
    assert solve_between(ss, planner, (1.0, 0.5), goal) == EXACT
    assert planner.last_cells[0].tolist() == [1.5, 0.5]
    # Cell (3, 2) touches the blocked cell: refused for a robot of one cell's radius, so
    # the start in it joins the nearest accepted centre, (3, 1)'s (0.7 away; (2, 2)'s and
    # (4, 2)'s, also accepted, are 1.04 away).
    planner = ModifiedAStar(si, resolution=1.0, robot_radius=1.0)
    assert solve_between(ss, planner, (3.5, 2.2), goal) == EXACT
    assert planner.last_cells[0].tolist() == [3.5, 1.5]
    assert ss.getSolutionPath().check()


@pytest.mark.parametrize("planner_class", ALL_PLANNERS)
def test_the_path_runs_start_cell_centres_goal_without_repeating_a_point(planner_class):
    free = np.ones((9, 7), dtype=bool)
    ss = array_setup(free, (0, 0), (8, 6))
    si = ss.getSpaceInformation()
    planner = planner_class(si, resolution=1.0)
    for start, goal in [((0.5, 0.5), (8.5, 6.5)), ((0.2, 0.7), (8.9, 6.1))]:
        assert solve_between(ss, planner, start, goal) == EXACT
        path = ss.getSolutionPath()
        points = np.array(
            [(path.getState(k)[0], path.getState(k)[1]) for k in range(path.getStateCount())]
        )
        np.testing.assert_array_equal(points, planner.last_path)
        assert points[0].tolist() == list(start) and points[-1].tolist() == list(goal)
        inner = points[1:-1] if start[0] != 0.5 else points[:-1]
        assert np.all((inner - 0.5) % 1.0 == 0)  # cell centres between the exact ends
        assert (np.abs(np.diff(points, axis=0)).sum(axis=1) > 0).all()
        assert len(ss.getProblemDefinition().getSolutionPath().getStates()) == len(points)
        assert ss.getSolutionPlannerName() == planner.getName()
        pdef = ss.getProblemDefinition()
        assert pdef.hasExactSolution() and pdef.getSolutionDifference() == 0.0


@pytest.mark.parametrize("planner_class", ALL_PLANNERS)
def test_the_recorded_times_lie_within_the_solve(planner_class):
    """validity_time and search_time are parts of the solve OMPL timed itself: a relation
    between the planner's timings and OMPL's, read from both (the test reads no clock)."""
    ss = array_setup(np.ones((12, 12), dtype=bool), (0, 0), (11, 7))
    planner = planner_class(ss.getSpaceInformation(), resolution=1.0)
    ss.setPlanner(planner)
    assert ss.solve(10.0).getStatus() == EXACT
    stats = planner.stats
    assert stats.validity_time > 0 and stats.search_time > 0
    assert stats.validity_time + stats.search_time <= ss.getLastPlanComputationTime()


def test_statistics_count_the_cell_moves_in_the_papers_units():
    free = np.ones((12, 12), dtype=bool)
    ss = array_setup(free, (0, 0), (7, 3))
    si = ss.getSpaceInformation()
    expected = {  # (moves, cost): 3 diagonal + 4 straight cells
        GridAStar: (7, 3 * 14 + 4 * 10),
        ModifiedAStar: (7, 3 * 14 + 4 * 10),
        JumpPointSearch: (7, 3 * 14 + 4 * 10),
        ThetaStar: (1, round(10 * math.hypot(7, 3))),  # one any-angle segment
    }
    for planner_class, counts in expected.items():
        planner = planner_class(si, resolution=1.0)
        assert solve(ss, planner)[0] == EXACT
        assert (planner.stats.path_steps, planner.stats.grid_cost) == counts, planner_class
    jump = JumpAStar(si, resolution=1.0)  # jumps of two cells: 20 or 28 each
    assert solve(ss, jump)[0] == EXACT
    assert jump.stats.grid_cost == 3 * 14 + 4 * 10 and jump.stats.path_steps < 7
    # Five diagonal moves count 70, not 10 sqrt(2) each (which would round to 71); beside
    # an any-angle segment too.
    from gridplan_ompl.planners.base import _grid_steps

    cells = np.array([(0, 0), (5, 5), (11, 6), (11, 9)])
    assert _grid_steps(cells[:, 0] * 12 + cells[:, 1], 12) == (
        3,
        round(5 * 14 + 10 * math.hypot(6, 1) + 3 * 10),
    )
    set_query(ss, (0, 0), (11, 5))
    for planner_class in (GridAStar, ModifiedAStar, JumpPointSearch):
        planner = planner_class(si, resolution=1.0)
        assert solve(ss, planner)[0] == EXACT
        assert (planner.stats.path_steps, planner.stats.grid_cost) == (11, 5 * 14 + 6 * 10)


@pytest.mark.parametrize("planner_class", ALL_PLANNERS)
def test_expanded_cells_are_the_expanded_nodes_centres_sorted_and_clear_forgets_them(
    planner_class,
):
    ss = array_setup(random_free(2), (0, 0), (13, 10))
    si = ss.getSpaceInformation()
    planner = planner_class(si, resolution=1.0)
    assert planner.expanded_cells().shape == (0, 2) and planner.search_graph() is None
    assert solve(ss, planner)[0] == EXACT
    cells = planner.expanded_cells()
    assert len(cells) == planner.stats.expanded > 0
    nodes = (cells[:, 0] - 0.5) * 11 + (cells[:, 1] - 0.5)
    assert (np.diff(nodes) > 0).all()  # sorted, each once
    assert planner.stats.generated >= planner.stats.expanded
    assert planner.stats.search_time > 0 and planner.stats.validity_time > 0
    assert planner.search_graph().spec.shape == (14, 11)
    ss.clear()
    assert planner.expanded_cells().shape == (0, 2)
    assert planner.last_path is None and planner.stats.expanded == 0


def test_a_planner_built_with_defaults_has_the_documented_settings():
    si = array_setup(np.ones((4, 4), dtype=bool), (0, 0), (3, 3)).getSpaceInformation()
    for planner_class in ALL_PLANNERS:
        planner = planner_class(si)
        assert planner.resolution == 0.05 and planner.getName() == planner_class.__name__
        assert planner.heuristic == ("euclidean" if planner_class is ThetaStar else "octile")
        # Before any solve: no statistics, no path, no expanded cells, no graph.
        assert planner.stats == SearchStats() and planner.last_path is None
        assert planner.expanded_cells().shape == (0, 2) and planner.search_graph() is None
    given = GridAStar(si, resolution=0.5, heuristic="paper")
    given.setName("A* at 50 cm")
    assert (given.resolution, given.heuristic, given.getName()) == (0.5, "paper", "A* at 50 cm")


def test_the_paper_heuristic_is_half_manhattan_for_grid_astar_euclidean_for_the_others():
    free = random_free(3, shape=(20, 16), blocked=0.2)
    free[0, 0] = free[19, 15] = True
    ss = array_setup(free, (0, 0), (19, 15))
    si = ss.getSpaceInformation()

    def counts(planner_class, heuristic):
        planner = planner_class(si, resolution=1.0, heuristic=heuristic)
        assert solve(ss, planner)[0] == EXACT
        return planner.stats.expanded, planner.stats.generated

    for planner_class in (ModifiedAStar, JumpAStar):
        assert counts(planner_class, "paper") == counts(planner_class, "euclidean")
        assert counts(planner_class, "paper") != counts(planner_class, "octile")
    assert counts(GridAStar, "paper") != counts(GridAStar, "euclidean")
    assert counts(GridAStar, "paper") != counts(GridAStar, "octile")
    assert counts(ThetaStar, "euclidean") == counts(ThetaStar, "paper")


@pytest.mark.parametrize("planner_class", [GridAStar, JumpAStar, JumpPointSearch])
@pytest.mark.parametrize("budget", [1, 3, 7])
def test_a_search_cut_into_calls_of_any_budget_is_the_one_call_search(planner_class, budget):
    free = random_free(4, shape=(16, 13), blocked=0.3)
    free[1, 1] = free[14, 12] = True
    ss = array_setup(free, (1, 1), (14, 12))
    planner = planner_class(ss.getSpaceInformation(), resolution=1.0)
    solve(ss, planner)
    graph = whole_graph(ss, planner)
    start, goal = graph.node((1, 1)), graph.node((14, 12))
    query = search.Query(start, goal, search.OCTILE)

    def run(state: search.SearchState, budget: int) -> tuple[int, int]:
        outcome = search.search_kernel(
            planner.expansion_rule, graph.arrays, query, state.arrays, budget
        )
        return outcome, state.expanded

    whole = search.SearchState(graph.spec.cell_count)
    outcome, expanded = run(whole, 10**6)
    assert outcome == search.FOUND and expanded == planner.stats.expanded
    pieces = search.SearchState(graph.spec.cell_count)
    calls = 0
    while True:
        outcome, done = run(pieces, budget)
        calls += 1
        if outcome != search.RUNNING:
            break
        assert done == calls * budget  # a call that does not finish uses its whole budget
    assert outcome == search.FOUND and calls == math.ceil(expanded / budget)
    np.testing.assert_array_equal(pieces.expanded_nodes(), whole.expanded_nodes())
    assert pieces.generated == whole.generated
    np.testing.assert_array_equal(
        search.trace_path(pieces.parent, goal), search.trace_path(whole.parent, goal)
    )


def test_a_search_with_nothing_left_to_expand_says_so_and_reset_forgets_it():
    free = np.ones((5, 5), dtype=bool)
    free[2, :] = False
    ss = array_setup(free, (0, 0), (4, 4))
    planner = ModifiedAStar(ss.getSpaceInformation(), resolution=1.0)
    assert solve(ss, planner)[0] == INFEASIBLE
    graph = whole_graph(ss, planner)
    state = search.SearchState(25)

    def run(start, goal, budget=100):
        query = search.Query(start, goal, search.OCTILE)
        return search.search_kernel(
            planner.expansion_rule, graph.arrays, query, state.arrays, budget
        )

    assert run(0, 24) == search.EXHAUSTED and state.expanded == 10  # the two left columns
    assert state.generated == 10
    assert state.expanded_nodes().dtype == np.int64
    state.reset()
    assert state.expanded == 0 and state.generated == 0
    assert run(0, 9) == search.FOUND
    assert state.g[9] == pytest.approx(math.sqrt(2) * 1 + 3 * 1)  # (0, 0) to (1, 4)
    assert state.g[24] == np.inf and state.parent[24] == -1 and not state.closed[24]


# Planners whose paths move from cell centre to neighbouring cell centre (JumpAStar's
# jumps also two cells).
PLANNERS = [GridAStar, ModifiedAStar, JumpAStar, JumpPointSearch]


CLOSET = (13.72, 8.27)  # free, but behind the closet's closed door


@pytest.mark.parametrize("case", ["case2", "case3"])
@pytest.mark.parametrize("planner_class", PLANNERS)
def test_lab_paths_are_valid_and_join_the_exact_start_and_goal(case, planner_class, lab_model):
    ss = make_setup(scenario=case)
    planner = planner_class(ss.getSpaceInformation(), resolution=0.05)
    ss.setPlanner(planner)
    assert ss.solve(10.0).getStatus() == EXACT
    path = ss.getSolutionPath()
    assert path.check()
    points = path_points(path)
    scenario = load_scenarios()[case]
    np.testing.assert_allclose(points[0], scenario.start)
    np.testing.assert_allclose(points[-1], scenario.goal)
    assert lab_model.are_valid(dense(points, 0.01)).all()
    # Between the exact endpoints, the path moves from cell centre to cell centre.
    centres = points[1:-1]
    steps = np.rint(np.abs(np.diff(centres, axis=0)) / 0.05).astype(int)
    allowed = {(1, 0), (0, 1), (1, 1)}
    if planner_class is JumpAStar:
        allowed |= {(2, 0), (0, 2), (2, 2)}
    assert {tuple(step) for step in steps} <= allowed
    # The start and goal (off the cell centres here) go straight to the second and
    # last-but-one cells of the search's path: the cells they were snapped to are not on it.
    spec = planner.search_graph().spec
    snapped = [spec.centre(*spec.cell_of(*point)) for point in (scenario.start, scenario.goal)]
    assert not any(np.allclose(centre, point) for centre in snapped for point in centres)
    assert planner.stats.path_steps == len(centres) + 1
    assert planner.stats.expanded > 0 and planner.stats.generated >= planner.stats.expanded


@pytest.mark.parametrize("case", ["case2", "case3"])
def test_jump_astar_expands_fewer_nodes_than_modified_astar_on_the_lab(case):
    ss = make_setup(scenario=case)
    si = ss.getSpaceInformation()
    counts = {}
    for planner_class in (ModifiedAStar, JumpAStar):
        planner = planner_class(si, resolution=0.05)
        ss.setPlanner(planner)
        assert ss.solve(10.0).getStatus() == EXACT
        counts[planner_class] = planner.stats.expanded
    assert counts[JumpAStar] < 0.55 * counts[ModifiedAStar]


@pytest.mark.parametrize("planner_class", ALL_PLANNERS)
def test_case1_start_inside_the_hexagonal_table_is_invalid_start(planner_class):
    ss = make_setup(scenario="case1")
    ss.setPlanner(planner_class(ss.getSpaceInformation()))
    assert ss.solve(5.0).getStatus() == ob.PlannerStatus.INVALID_START
    assert not ss.haveSolutionPath()


def test_goal_in_collision_is_invalid_goal():
    ss = make_setup(start=(1.6, 7.3), goal=(3.4, 4.8))
    ss.setPlanner(JumpAStar(ss.getSpaceInformation()))
    assert ss.solve(5.0).getStatus() == ob.PlannerStatus.INVALID_GOAL


class CountingChecker(FclValidityChecker):
    """The lab's FCL checker, counting the states it is asked about, alone or in batches."""

    def __init__(self, si: ob.SpaceInformation, model: CollisionModel) -> None:
        super().__init__(si, model)
        self.queries = 0

    def isValid(self, state: ob.State) -> bool:
        self.queries += 1
        return super().isValid(state)

    def are_valid(self, points: np.ndarray) -> np.ndarray:
        self.queries += len(points)
        return super().are_valid(points)

    def free_radii(self, points: np.ndarray) -> np.ndarray:
        self.queries += len(points)
        return super().free_radii(points)

    def interior_motions_valid(
        self, starts: np.ndarray, ends: np.ndarray, segments: int
    ) -> np.ndarray:
        self.queries += len(starts) * max(segments - 1, 0)
        return super().interior_motions_valid(starts, ends, segments)


def counting_setup(**query) -> tuple[og.SimpleSetup, CountingChecker]:
    ss = make_setup(**query)
    si = ss.getSpaceInformation()
    checker = CountingChecker(si, si.getStateValidityChecker().model)
    ss.setStateValidityChecker(checker)
    return ss, checker


@pytest.mark.parametrize("planner_class", ALL_PLANNERS)
def test_unreachable_goal_is_infeasible_after_expanding_each_reachable_cell_once(
    planner_class, lab_model
):
    assert lab_model.is_valid(*CLOSET)
    ss = make_setup(start=(1.6, 7.3), goal=CLOSET)
    planner = planner_class(ss.getSpaceInformation())
    ss.setPlanner(planner)
    assert ss.solve(30.0).getStatus() == ob.PlannerStatus.INFEASIBLE
    expanded = planner.expanded_cells()
    assert planner.stats.expanded == len(expanded) == len(np.unique(expanded, axis=0))
    assert 0 < len(expanded) < planner.search_graph().accepted.sum()  # the closet is never reached
    assert np.linalg.norm(expanded - np.array(CLOSET), axis=1).min() > 0.5  # behind its door


def test_setup_builds_the_grid_before_the_time_limit_starts():
    ss, checker = counting_setup(scenario="case2")
    planner = ModifiedAStar(ss.getSpaceInformation(), resolution=0.05)
    ss.setPlanner(planner)
    ss.setup()
    built = checker.queries
    assert built > 290 * 182  # every cell centre of the 5 cm grid, and then some moves
    status = ss.solve(ob.PlannerTerminationCondition(lambda: True))
    # The solve met its stop request before the search, not in the grid: it asked the
    # checker only about its start and goal.
    assert status.getStatus() == ob.PlannerStatus.TIMEOUT
    assert planner.stats.expanded == 0
    assert 0 < checker.queries - built < 30  # the ends, their cells and their free radii


def test_a_grid_build_cut_short_keeps_what_it_built_and_goes_on_from_there():
    ss, checker = counting_setup(scenario="case2")
    si = ss.getSpaceInformation()
    planner = ModifiedAStar(si, resolution=0.01)  # 1450 x 910 cells, in blocks of 219 rows
    ss.setPlanner(planner)
    ss.setup()
    whole = checker.queries
    # A new checker after setup: the first solve builds its grid, and is cut short once
    # it has finished a block of rows.
    _, fresh = counting_setup(scenario="case2")
    ss.setStateValidityChecker(fresh)

    def stop_after_a_block() -> bool:
        graph = planner.search_graph()
        return graph is not None and graph.validity.built_rows > 0

    status = ss.solve(ob.PlannerTerminationCondition(stop_after_a_block))
    assert status.getStatus() == ob.PlannerStatus.TIMEOUT
    validity = planner.search_graph().validity
    assert 0 < validity.built_rows < 1450 and fresh.queries < whole / 2
    # The next solve goes on from there: at most the block it was in is asked again.
    assert ss.solve(60.0).getStatus() == EXACT
    assert validity.complete and whole <= fresh.queries < whole + 219 * 910


def test_valid_start_with_an_invalid_cell_centre_connects_to_a_neighbouring_centre(lab_model):
    start = (9.0 - 0.178, 3.52)  # 1 mm clear of the interior wall; its cell centre is not
    assert lab_model.is_valid(*start) and not lab_model.is_valid(8.825, 3.525)
    ss = make_setup(start=start, goal=(6.0, 3.0))
    ss.setPlanner(ModifiedAStar(ss.getSpaceInformation(), resolution=0.05))
    assert ss.solve(5.0).getStatus() == EXACT
    points = path_points(ss.getSolutionPath())
    np.testing.assert_allclose(points[0], start)
    # The path leaves by a neighbouring cell (or the one after it, straight away).
    assert np.abs(points[1] - np.array([8.825, 3.525])).max() <= 0.1 + 1e-9
    assert not np.allclose(points[1], (8.825, 3.525))
    assert ss.getSolutionPath().check()


def checked_cell(si, graph, point, towards_cell):
    """The cell a start (``towards_cell``) or goal at ``point`` joins, asking only
    ``si.checkMotion``: its own cell, else the nearest neighbouring one, by cell index
    among equally near ones."""
    spec, (x, y) = graph.spec, point
    home = spec.cell_of(x, y)
    candidates = sorted(
        (np.hypot(cx - x, cy - y), (di, dj) != (0, 0), i, j)
        for di in (-1, 0, 1)
        for dj in (-1, 0, 1)
        for i, j in [(home[0] + di, home[1] + dj)]
        if 0 <= i < spec.shape[0] and 0 <= j < spec.shape[1] and graph.accepted[i, j]
        for cx, cy in [spec.centre(i, j)]
    )
    state, centre = si.allocState(), si.allocState()
    state[0], state[1] = x, y
    for _, _, i, j in candidates:
        centre[0], centre[1] = spec.centre(i, j)
        if si.checkMotion(state, centre) if towards_cell else si.checkMotion(centre, state):
            return (i, j)
    return None


@pytest.mark.parametrize("resolution", [0.05, 0.2])
def test_start_and_goal_join_the_cells_check_motion_alone_would_choose(
    resolution, lab_world, lab_model
):
    ss = make_setup(scenario="case2")
    si = ss.getSpaceInformation()
    planner = ModifiedAStar(si, resolution=resolution)
    ss.setPlanner(planner)
    assert ss.solve(10.0).getStatus() == EXACT
    graph, model = planner.search_graph(), si.getStateValidityChecker().model
    points = np.random.default_rng(3).uniform(*lab_world.bounds, size=(6000, 2))
    radii = lab_model.free_radii(points)
    # Valid states near the surfaces, where the free radii certify only some motions.
    near = points[(radii >= 0) & (radii < 0.03)][:150]
    assert len(near) == 150
    state = si.allocState()
    asked_fcl = []
    for towards_cell in (True, False):
        for point in near:
            state[0], state[1] = point
            before = model.fcl_queries
            cell = planner._connect(graph, state, towards_cell)
            asked_fcl.append(model.fcl_queries > before)
            assert cell == checked_cell(si, graph, point, towards_cell), point
    assert 0 < sum(asked_fcl) < len(asked_fcl)  # both certified and checked motions


def test_validity_grid_is_reused_across_clear_and_rebuilt_for_a_new_checker():
    ss, checker = counting_setup(scenario="case3")
    si = ss.getSpaceInformation()
    planner = JumpAStar(si)
    ss.setPlanner(planner)
    ss.solve(5.0)
    cells = planner.search_graph().accepted.size
    first = (checker.queries, planner.stats.expanded, ss.getSolutionPath().length())
    assert first[0] >= cells  # every cell centre, then the moves between valid ones
    ss.clear()
    ss.solve(5.0)
    again = (checker.queries - first[0], planner.stats.expanded, ss.getSolutionPath().length())
    assert again[1:] == first[1:]
    assert again[0] < 100  # the start and goal and their links to cell centres
    _, inflated_checker = counting_setup(scenario="case3", safety_margin=0.15)
    ss.setStateValidityChecker(inflated_checker)
    ss.clear()
    ss.solve(5.0)
    assert inflated_checker.queries >= cells
    assert ss.getSolutionPath().length() > first[2]


def test_ompl_benchmark_runs_the_grid_planners_beside_rrtconnect():
    ss = make_setup(scenario="case3")
    si = ss.getSpaceInformation()
    benchmark = ot.Benchmark(ss, "grid planners on case3")
    for planner in (GridAStar(si), ModifiedAStar(si), JumpAStar(si), og.RRTConnect(si)):
        benchmark.addPlanner(planner)
    request = ot.Request(5.0, 1024.0, 5)
    request.displayProgress = False
    request.saveConsoleOutput = False  # it would write a .console file into the cwd
    benchmark.benchmark(request)
    experiment = benchmark.getRecordedExperimentData()
    names = [p.name for p in experiment.planners]
    assert len(names) == 4
    for planner in experiment.planners:
        assert len(planner.runs) == 5
        if "RRTConnect" not in planner.name:
            assert all(run["solved BOOLEAN"] == "1" for run in planner.runs), planner.name
