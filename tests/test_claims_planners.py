"""The grid planners' claims beyond path lengths and search counts, each against a
reference computed in the test: the OMPL statuses and messages of every way a query
fails, how the start and goal join the grid, the solution path and its statistics, a
resumable search, and each planner's own sets of cells (JumpAStar's key cells, Jump
Point Search's irregular cells and expanded jump points, Theta*'s line of sight)."""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest
from ompl import base as ob
from ompl import util as ou

from gridplan_ompl import (
    GridAStar,
    GridplanInputError,
    JumpAStar,
    JumpPointSearch,
    ModifiedAStar,
    ThetaStar,
)
from gridplan_ompl.grid.directions import DIRECTIONS, MOVE_COSTS, node_offsets
from gridplan_ompl.planners import search
from gridplan_ompl.planners.base import SearchStats
from gridplan_ompl.planners.jump_astar import _is_key, frontier_cells
from gridplan_ompl.planners.jump_point_search import cells_between, irregular_cells
from gridplan_ompl.planners.theta_star import _SEEN, line_of_sight, sight_line_cells

from .gridworld import EXACT, INFEASIBLE, ArrayChecker, array_setup, set_query, solve

ALL_PLANNERS = (GridAStar, ModifiedAStar, JumpAStar, JumpPointSearch, ThetaStar)


def random_free(seed: int, shape=(14, 11), blocked=0.25) -> np.ndarray:
    return np.random.default_rng(seed).random(shape) >= blocked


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


# --- failing queries: status and message --------------------------------------------------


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


# --- joining the start and goal to the grid, the solution path ----------------------------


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


# --- the search loop ----------------------------------------------------------------------


def whole_graph(ss, planner):
    """The planner's graph after its last solve, made ready everywhere (a checker without
    batch queries has it made ready only where the search went)."""
    graph = planner.search_graph()
    assert graph.make_all_ready(ss.getSpaceInformation())
    return graph


def graph_of(move_ok: np.ndarray) -> search.Graph:
    """A search graph record of (8, nx, ny) allowed moves, every node ready."""
    _, nx, ny = move_ok.shape
    bits = move_ok.reshape(8, -1).astype(np.uint8) << np.arange(8, dtype=np.uint8)[:, None]
    return search.Graph(
        moves=np.bitwise_or.reduce(bits, axis=0).astype(np.uint8),
        marks=np.zeros(nx * ny, dtype=np.uint8),
        ready=np.ones(nx * ny, dtype=np.bool_),
        offsets=node_offsets(ny),
        costs=MOVE_COSTS,
        ny=ny,
    )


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


# --- JumpAStar's key cells ----------------------------------------------------------------


def frontier_by_loops(move_ok: np.ndarray) -> np.ndarray:
    """Cells around which some move between two cells of their 3 x 3 block (the grid's
    outside counting as cells no move reaches) is not allowed, cell by cell."""
    _, nx, ny = move_ok.shape
    frontier = np.zeros((nx, ny), dtype=bool)
    for i, j in np.ndindex(nx, ny):
        block = [(i + a, j + b) for a, b in itertools.product((-1, 0, 1), repeat=2)]
        every_move_allowed = True
        for (a, b), (d, (di, dj)) in itertools.product(block, enumerate(DIRECTIONS.tolist())):
            if (a + di, b + dj) in block:
                inside = 0 <= a < nx and 0 <= b < ny
                every_move_allowed &= inside and bool(move_ok[d, a, b])
        frontier[i, j] = not every_move_allowed
    return frontier


@pytest.mark.parametrize("seed", range(4))
def test_frontier_cells_are_those_near_a_move_that_is_not_allowed(seed):
    free = random_free(seed, shape=(10, 9), blocked=0.15)
    free[0, 0] = free[-1, -1] = True  # the query's ends
    ss = array_setup(free, (0, 0), (9, 8))
    planner = ModifiedAStar(ss.getSpaceInformation(), resolution=1.0)
    solve(ss, planner)
    move_ok = whole_graph(ss, planner).move_ok
    np.testing.assert_array_equal(frontier_marks(move_ok), frontier_by_loops(move_ok))


def frontier_marks(move_ok: np.ndarray) -> np.ndarray:
    """``frontier_cells`` over a whole grid of allowed moves."""
    graph = graph_of(move_ok)
    _, nx, ny = move_ok.shape
    frontier_cells(graph, np.ones(nx * ny, dtype=np.bool_), nx, (0, nx, 0, ny))
    return graph.marks.reshape(nx, ny).astype(bool)


@pytest.mark.parametrize("seed", range(4))
def test_a_single_refused_move_between_free_cells_makes_its_block_frontier(seed):
    # A motion check can refuse a move between two accepted cells (a thin obstacle between
    # their centres): every block holding both its ends is frontier, whichever row it is in.
    rng = np.random.default_rng(seed)
    move_ok = np.ones((8, 12, 11), dtype=bool)
    for d, i, j in np.ndindex(8, 12, 11):  # no move leaves the grid
        a, b = i + DIRECTIONS[d, 0], j + DIRECTIONS[d, 1]
        move_ok[d, i, j] = 0 <= a < 12 and 0 <= b < 11
    for _ in range(2):
        d = int(rng.integers(8))
        i, j = int(rng.integers(2, 10)), int(rng.integers(2, 9))
        move_ok[d, i, j] = False
    np.testing.assert_array_equal(frontier_marks(move_ok), frontier_by_loops(move_ok))


def test_key_cells_are_the_start_lattice_the_frontier_and_the_goal():
    rng = np.random.default_rng(7)
    frontier = (rng.random((9, 8)) < 0.2).astype(np.uint8)
    for start, goal in [((0, 0), (8, 7)), ((3, 2), (4, 4)), ((1, 5), (1, 6))]:
        for i, j in np.ndindex(9, 8):
            on_lattice = (i - start[0]) % 2 == 0 and (j - start[1]) % 2 == 0
            expected = on_lattice or bool(frontier[i, j]) or (i, j) == goal
            query = search.Query(start[0] * 8 + start[1], goal[0] * 8 + goal[1], search.OCTILE)
            assert _is_key(i * 8 + j, query, 8, frontier.reshape(-1)) == expected


# --- Jump Point Search's irregular cells and its path -------------------------------------


def test_irregular_cells_lie_within_two_moves_of_a_move_the_plain_grid_would_have():
    free = np.ones((12, 10), dtype=bool)
    free[6, 6] = False
    posts = np.array([[3.0, 3.0], [9.0, 5.5]])  # a corner and an edge: broken moves
    ss = array_setup(free, (0, 0), (11, 9), posts=posts)
    planner = JumpPointSearch(ss.getSpaceInformation(), resolution=1.0)
    assert solve(ss, planner)[0] == EXACT
    graph = whole_graph(ss, planner)
    move_ok = graph.move_ok
    irregular = graph.arrays.marks.reshape(12, 10).astype(bool)
    again = graph_of(move_ok)
    irregular_cells(again, graph.accepted.reshape(-1), 12, (0, 12, 0, 10))
    np.testing.assert_array_equal(again.marks.reshape(12, 10).astype(bool), irregular)
    odd = set()
    for d, (di, dj) in enumerate(DIRECTIONS.tolist()):
        for i, j in np.ndindex(12, 10):
            a, b = i + di, j + dj
            plain = 0 <= a < 12 and 0 <= b < 10 and graph.accepted[i, j] and graph.accepted[a, b]
            if di and dj:
                plain = plain and graph.accepted[a, j] and graph.accepted[i, b]
            if plain != move_ok[d, i, j]:
                odd.add((i, j))
    assert odd  # the posts broke some moves
    for i, j in np.ndindex(12, 10):
        near = any(max(abs(i - a), abs(j - b)) <= 2 for a, b in odd)
        assert irregular[i, j] == near, (i, j)


def test_jump_points_expand_into_the_cells_diagonal_moves_first():
    ny = 10
    points = np.array([(0, 0), (3, 5), (3, 9), (7, 5), (5, 3), (5, 3)])
    cells = cells_between(np.array([i * ny + j for i, j in points]), ny)
    expected = [(0, 0)]
    for (i, j), (a, b) in itertools.pairwise(points.tolist()):
        while (i, j) != (a, b):
            i, j = i + np.sign(a - i), j + np.sign(b - j)
            expected.append((int(i), int(j)))
    assert [divmod(int(c), ny) for c in cells] == expected
    assert cells.dtype == np.int64


# --- Theta*'s line of sight ---------------------------------------------------------------


def segment_meets_square(a, b, i: int, j: int, open_square: bool) -> bool:
    """Does the segment from cell a's centre to cell b's meet the square of cell (i, j)
    (its interior if ``open_square``)? Exact: Liang-Barsky clipping in fractions."""
    (ax, ay), (bx, by) = ((Fraction(2 * c + 1, 2) for c in cell) for cell in (a, b))
    low, high = Fraction(0), Fraction(1)
    for start, delta, lo, hi in ((ax, bx - ax, i, i + 1), (ay, by - ay, j, j + 1)):
        if delta == 0:
            inside = lo < start < hi if open_square else lo <= start <= hi
            if not inside:
                return False
            continue
        t0, t1 = sorted(((lo - start) / delta, (hi - start) / delta))
        low, high = max(low, t0), min(high, t1)
    return low < high if open_square else low <= high


@pytest.mark.parametrize("seed", range(3))
def test_line_of_sight_is_every_cell_the_segment_touches_being_accepted(seed):
    """On an occupancy grid (every move between accepted cells allowed, no corner
    cutting), the segment between two centres is seen exactly when every cell whose
    closed square it meets is accepted; the cells walked are those whose inside it
    crosses, in order, from a to b."""
    free = random_free(seed, shape=(9, 8), blocked=0.12)
    ss = array_setup(free, (0, 0), (8, 7))
    planner = ModifiedAStar(ss.getSpaceInformation(), resolution=1.0)
    solve(ss, planner)
    graph, offsets = whole_graph(ss, planner).arrays, node_offsets(8)
    cells = [(int(i), int(j)) for i, j in np.argwhere(free)]
    rng = np.random.default_rng(seed)
    seen = 0
    for k in rng.choice(len(cells) ** 2, 150, replace=False):
        a, b = cells[k // len(cells)], cells[k % len(cells)]
        touched = [
            (i, j)
            for i, j in np.ndindex(9, 8)
            if segment_meets_square(a, b, i, j, open_square=False)
        ]
        expected = all(free[cell] for cell in touched)
        na, nb = a[0] * 8 + a[1], b[0] * 8 + b[1]
        assert (line_of_sight(na, nb, graph) == _SEEN) == expected, (a, b)
        seen += expected
        walked = [divmod(int(n), 8) for n in sight_line_cells(na, nb, 8, offsets)]
        crossed = {(i, j) for i, j in np.ndindex(9, 8) if segment_meets_square(a, b, i, j, True)}
        assert set(walked) == crossed and walked[0] == a and walked[-1] == b
        steps = np.abs(np.diff(np.array(walked), axis=0))
        assert len(steps) == 0 or steps.max() == 1
        along = [(c[0] - a[0]) * (b[0] - a[0]) + (c[1] - a[1]) * (b[1] - a[1]) for c in walked]
        assert along == sorted(along)
    assert 10 < seen < 140
