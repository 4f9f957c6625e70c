"""A checker without batch queries is asked only about what the search reaches, and the
search is the one a whole grid gives: the same statuses, expansions and paths as the
same checker with its batch queries (whose grid setup() builds whole). What a checker
answered is kept, shared by every planner on it, across clear(), time limits and new
queries; OMPL's two solve forms give the same answer."""

from __future__ import annotations

import math

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og

from gridplan_ompl import GridAStar, JumpAStar, JumpPointSearch, ModifiedAStar, ThetaStar

from ..support.gridworld import ArrayChecker, array_setup

PLANNERS = (GridAStar, ModifiedAStar, JumpAStar, JumpPointSearch, ThetaStar)
EXACT = ob.PlannerStatus.EXACT_SOLUTION


class OneByOne(ob.StateValidityChecker):
    """Another checker's answers through isValid alone (no batch queries); counts them."""

    def __init__(self, si: ob.SpaceInformation, answers: ob.StateValidityChecker) -> None:
        super().__init__(si)
        self.answers = answers
        self.calls = 0

    def isValid(self, state: ob.State) -> bool:
        self.calls += 1
        return self.answers.isValid(state)


class PostsOneByOne(OneByOne):
    """PostsChecker's answers, computed state by state in plain Python (as fast as a
    user's own checker would be), with no batch queries."""

    def isValid(self, state: ob.State) -> bool:
        self.calls += 1
        x, y = state[0], state[1]
        posts = self.answers
        return ArrayChecker.isValid(posts, state) and all(
            math.sqrt((x - px) * (x - px) + (y - py) * (y - py)) > posts.radius
            for px, py in posts.posts.tolist()
        )


def posts_problem(seed: int):
    """A random grid whose posts break some moves between free cells, and a query between
    points off the cell centres."""
    rng = np.random.default_rng(seed)
    shape = tuple(int(v) for v in rng.integers(10, 22, 2))
    free = rng.random(shape) >= rng.uniform(0.05, 0.3)
    posts = rng.integers(1, min(shape), (12, 2)) + rng.choice([0.0, 0.5], (12, 2))
    cells = np.argwhere(free)
    # From near one corner to near the other, across the grid.
    order = np.argsort(cells.sum(axis=1))
    start, goal = (cells[k] + rng.uniform(0.3, 0.7, 2) for k in (order[0], order[-1]))
    return free, posts, start, goal


def solved(ss: og.SimpleSetup, planner_class, start, goal, lazy: bool):
    """The planner's solve of start -> goal on ``ss``, its checker asked one state at a
    time (``lazy``) or in batches."""
    si = ss.getSpaceInformation()
    if lazy:
        ss.setStateValidityChecker(PostsOneByOne(si, si.getStateValidityChecker()))
    a, b = si.allocState(), si.allocState()
    (a[0], a[1]), (b[0], b[1]) = start, goal
    ss.setStartAndGoalStates(a, b)
    planner = planner_class(si, resolution=1.0)
    ss.setPlanner(planner)
    return ss.solve(30.0).getStatus(), planner


@pytest.mark.parametrize("planner_class", PLANNERS)
@pytest.mark.parametrize("seed", range(4))
def test_a_lazily_decided_grid_searches_as_the_whole_built_grid(planner_class, seed):
    free, posts, start, goal = posts_problem(seed)
    runs = []
    for lazy in (False, True):
        ss = array_setup(free, (0, 0), (0, 0), posts=posts)
        status, planner = solved(ss, planner_class, start, goal, lazy)
        runs.append((status, planner, planner.search_graph()))
    (status, eager, whole), (lazy_status, lazy, partial) = runs
    assert whole.complete and not partial.complete
    assert eager.stats.generated > 10
    assert lazy_status == status
    assert (lazy.stats.expanded, lazy.stats.generated) == (
        eager.stats.expanded,
        eager.stats.generated,
    )
    np.testing.assert_array_equal(lazy.expanded_cells(), eager.expanded_cells())
    if status == EXACT:
        np.testing.assert_array_equal(lazy.last_path, eager.last_path)
        np.testing.assert_array_equal(lazy.last_cells, eager.last_cells)
    # Wherever the lazy graph is ready, it is the whole graph.
    ready = partial.ready
    np.testing.assert_array_equal(partial.move_ok[:, ready], whole.move_ok[:, ready])
    np.testing.assert_array_equal(
        partial.arrays.marks[ready.reshape(-1)], whole.arrays.marks[ready.reshape(-1)]
    )


def counted_setup(free: np.ndarray, start, goal):
    ss = array_setup(free, start, goal)
    si = ss.getSpaceInformation()
    checker = OneByOne(si, ArrayChecker(si, free))
    ss.setStateValidityChecker(checker)
    return ss, checker


def test_the_checker_is_asked_about_what_the_search_reaches_not_the_grid():
    free = np.ones((200, 150), dtype=bool)
    free[100:103, 50:100] = False
    ss, checker = counted_setup(free, (90, 60), (110, 70))
    planner = ModifiedAStar(ss.getSpaceInformation(), resolution=1.0)
    ss.setPlanner(planner)
    assert ss.solve(10.0).getStatus() == EXACT
    graph = planner.search_graph()
    # The tiles made ready are those the search expanded a node in (or joined its start
    # or goal from): the graph is ready nowhere else.
    side = graph.tile
    expanded = {(int(i) // side, int(j) // side) for i, j in np.floor(planner.expanded_cells())}
    ready = {(int(i) // side, int(j) // side) for i, j in np.argwhere(graph.ready)}
    ends = {(c // side, d // side) for c, d in [(89, 59), (91, 61), (109, 69), (111, 71)]}
    assert expanded <= ready <= expanded | ends
    # Each state asked once: the cells decided are the calls (unit moves have no interior
    # states at this motion resolution), but for the start's and goal's own checks.
    decided = int((graph.validity.cells != 0).sum())
    assert decided <= checker.calls <= decided + 40
    assert checker.calls < free.size / 5


def test_planners_on_one_checker_share_what_it_answered():
    free = np.random.default_rng(3).random((60, 50)) >= 0.2
    free[5, 5] = free[55, 44] = True
    ss, checker = counted_setup(free, (5, 5), (55, 44))
    si = ss.getSpaceInformation()
    asked = {}
    for planner in (ModifiedAStar(si, 1.0), ModifiedAStar(si, 1.0), GridAStar(si, 1.0)):
        ss.clear()
        ss.setPlanner(planner)
        before = checker.calls
        ss.solve(10.0)
        asked.setdefault(type(planner).__name__, []).append(checker.calls - before)
    first, second = asked["ModifiedAStar"]
    # The second planner of the same rules asks about its start and goal alone; another
    # rule (corner cutting) asks only about the few cells its own search adds.
    assert first > 1000 and second < 40
    assert asked["GridAStar"][0] < first / 5


def test_clear_forgets_the_search_not_the_answers_and_a_new_query_is_planned():
    free = np.ones((40, 30), dtype=bool)
    free[20, 3:30] = False
    ss, checker = counted_setup(free, (5, 5), (35, 25))
    si = ss.getSpaceInformation()
    planner = JumpPointSearch(si, resolution=1.0)
    ss.setPlanner(planner)
    assert ss.solve(10.0).getStatus() == EXACT
    first = (checker.calls, planner.stats.expanded, ss.getSolutionPath().length())
    ss.clear()
    assert planner.stats.expanded == 0 and planner.last_path is None
    assert ss.solve(10.0).getStatus() == EXACT
    assert (planner.stats.expanded, ss.getSolutionPath().length()) == first[1:]
    assert checker.calls - first[0] < 40  # the start's and goal's own checks
    a, b = si.allocState(), si.allocState()
    a[0], a[1], b[0], b[1] = 35.5, 25.5, 5.5, 5.5
    ss.clear()
    ss.setStartAndGoalStates(a, b)
    assert ss.solve(10.0).getStatus() == EXACT
    path = ss.getSolutionPath()
    assert (path.getState(0)[0], path.getState(0)[1]) == (35.5, 25.5)
    assert path.length() == pytest.approx(first[2])


def test_short_solves_one_after_another_make_progress_and_ask_nothing_twice():
    free = np.ones((120, 90), dtype=bool)
    free[60, 0:85] = False
    whole, whole_checker = counted_setup(free, (10, 10), (110, 80))
    whole.setPlanner(JumpAStar(whole.getSpaceInformation(), resolution=1.0))
    assert whole.solve(30.0).getStatus() == EXACT
    ss, checker = counted_setup(free, (10, 10), (110, 80))
    planner = JumpAStar(ss.getSpaceInformation(), resolution=1.0)
    ss.setPlanner(planner)
    solves = 0
    while True:
        polls = 0

        def three_polls() -> bool:
            nonlocal polls
            polls += 1
            return polls > 3

        solves += 1
        status = ss.solve(ob.PlannerTerminationCondition(three_polls)).getStatus()
        if status == EXACT:
            break
        assert status == ob.PlannerStatus.TIMEOUT and solves < 200
        ss.clear()
    assert solves > 5
    # Nothing asked again but each solve's start and goal checks.
    assert checker.calls - whole_checker.calls < 30 * solves
    assert planner.stats.expanded == whole.getPlanner().stats.expanded


@pytest.mark.parametrize("planner_class", PLANNERS)
def test_solve_takes_seconds_or_a_termination_condition_as_ompls_planners_do(planner_class):
    free = np.ones((20, 20), dtype=bool)
    free[10, 2:20] = False
    ss = array_setup(free, (2, 2), (17, 17))
    si = ss.getSpaceInformation()
    start, goal = si.allocState(), si.allocState()
    start[0], start[1], goal[0], goal[1] = 2.5, 2.5, 17.5, 17.5
    lengths = []
    for condition in (1.0, 1, ob.timedPlannerTerminationCondition(1.0)):
        pdef = ob.ProblemDefinition(si)
        pdef.setStartAndGoalStates(start, goal)
        planner = planner_class(si, resolution=1.0)
        planner.setProblemDefinition(pdef)
        planner.setup()
        assert planner.solve(condition).getStatus() == EXACT
        lengths.append(pdef.getSolutionPath().length())
    assert lengths[0] == lengths[1] == lengths[2]


class WallMotions(ob.MotionValidator):
    """A motion validator of the user's own: no motion crosses x = 10.5."""

    def __init__(self, si: ob.SpaceInformation) -> None:
        super().__init__(si)
        self.calls = 0

    def checkMotion(self, a: ob.State, b: ob.State, *last_valid) -> bool:
        self.calls += 1
        return (a[0] < 10.5) == (b[0] < 10.5)


def test_a_motion_validator_of_the_users_own_decides_the_moves():
    free = np.ones((20, 10), dtype=bool)
    ss, _ = counted_setup(free, (2, 2), (17, 7))
    si = ss.getSpaceInformation()
    validator = WallMotions(si)
    si.setMotionValidator(validator)
    ss.setPlanner(ModifiedAStar(si, resolution=1.0))
    assert ss.solve(5.0).getStatus() == ob.PlannerStatus.INFEASIBLE
    assert validator.calls > 20
