"""JumpPointSearch: optimal on ModifiedAStar's graph (grids whose moves posts break, every
MovingAI scenario line, the lab; random occupancy grids in test_grid_planners), paths of single
cell moves, far fewer expansions, the reference search's exact counts; its irregular cells and
the order it expands a jump point's moves in."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gridplan_ompl import (
    JumpPointSearch,
    ModifiedAStar,
    make_setup,
)
from gridplan_ompl.grid.directions import DIRECTIONS
from gridplan_ompl.planners.jump_point_search import cells_between, irregular_cells
from gridplan_ompl.trajectory.inputs import path_points

from ..reference.astar import MOVES, MoveRules
from ..reference.jps import jump_point_search, single_moves
from ..support.gridworld import (
    EXACT,
    INFEASIBLE,
    MOVINGAI,
    array_setup,
    assert_searched_as,
    graph_dijkstra_length,
    movingai_queries,
    occupancy_problems,
    read_movingai_map,
    set_query,
    solve,
)
from .graphs import graph_of, whole_graph

SINGLE_MOVES = {(1, 0), (0, 1), (1, 1)}


def _moves(path) -> set[tuple[int, int]]:
    """The (|dx|, |dy|) of each segment of a path between unit cell centres."""
    steps = np.rint(np.abs(np.diff(path_points(path), axis=0))).astype(int)
    return {tuple(step) for step in steps.tolist()}


@st.composite
def problems_with_posts(draw):
    """An occupancy problem plus posts on cell corners (each breaks the diagonal moves
    through that corner) and on cell edges (each breaks the move across that edge)."""
    free, start, goal = draw(occupancy_problems(max_size=28, max_blocked=0.3))
    nx, ny = free.shape
    corner = st.tuples(st.integers(1, max(1, nx - 1)), st.integers(1, max(1, ny - 1)))
    edge = st.tuples(st.integers(1, max(1, nx - 1)), st.integers(0, ny - 1)).map(
        lambda p: (p[0], p[1] + 0.5)
    )
    posts = draw(st.lists(st.one_of(corner, edge), min_size=1, max_size=12))
    return free, start, goal, np.array(posts, dtype=float)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problem=problems_with_posts())
def test_length_is_optimal_on_the_graph_where_motions_break_single_moves(problem):
    """Posts leave cell centres valid but break moves between them: JPS's pruning rules
    assume the plain grid's moves, so it must search near broken moves without them."""
    free, start, goal, posts = problem
    ss = array_setup(free, start, goal, posts=posts)
    planner = JumpPointSearch(ss.getSpaceInformation(), resolution=1.0)
    status, length = solve(ss, planner)
    graph = planner.search_graph()
    expected = graph_dijkstra_length(graph.move_ok.reshape(8, *free.shape), start, goal)
    assert status == (EXACT if math.isfinite(expected) else INFEASIBLE)
    if math.isfinite(expected):
        assert length == pytest.approx(expected, abs=1e-9)
        assert ss.getSolutionPath().check()


def test_posts_on_corners_and_edges_do_break_moves():
    """The property above searches graphs that are not the plain grid's."""
    free = np.ones((6, 6), dtype=bool)
    ss = array_setup(free, (0, 0), (5, 5), posts=np.array([[3.0, 3.0], [2.0, 4.5]]))
    planner = JumpPointSearch(ss.getSpaceInformation(), resolution=1.0)
    assert solve(ss, planner)[0] == EXACT
    move_ok = planner.search_graph().move_ok.reshape(8, 6, 6)
    assert not move_ok[4, 2, 2] and not move_ok[5, 3, 2]  # NE and NW through (3, 3)
    assert not move_ok[0, 1, 4]  # east across the edge at (2, 4.5)
    assert move_ok[0, 2, 2] and move_ok[1, 2, 2]


@pytest.mark.parametrize("name", ["arena", "den312d"])
def test_every_movingai_scenario_line_gets_the_optimal_length(name):
    free = read_movingai_map(MOVINGAI / f"{name}.map")
    queries = list(movingai_queries(name))
    ss = array_setup(free, queries[0][0], queries[0][1])
    si = ss.getSpaceInformation()
    jump, modified = JumpPointSearch(si, resolution=1.0), ModifiedAStar(si, resolution=1.0)
    expanded = {jump: 0, modified: 0}
    for start, goal, optimal, tolerance in queries:
        lengths = {}
        for planner in (jump, modified):
            set_query(ss, start, goal)
            ss.setPlanner(planner)
            assert ss.solve(10.0).getStatus() == EXACT, (start, goal)
            lengths[planner] = ss.getSolutionPath().length()
            expanded[planner] += planner.stats.expanded
        assert lengths[jump] == pytest.approx(optimal, abs=tolerance), (start, goal)
        assert lengths[jump] == pytest.approx(lengths[modified], abs=1e-9), (start, goal)
        set_query(ss, start, goal)
        ss.setPlanner(jump)
        ss.solve(10.0)
        assert ss.getSolutionPath().check(), (start, goal)
    assert expanded[jump] < 0.15 * expanded[modified]


def test_stats_count_the_single_moves_of_the_path():
    free = np.ones((20, 12), dtype=bool)
    free[10, 2:] = False
    ss = array_setup(free, (1, 9), (18, 9))
    planner = JumpPointSearch(ss.getSpaceInformation(), resolution=1.0)
    modified = ModifiedAStar(ss.getSpaceInformation(), resolution=1.0)
    assert solve(ss, planner)[1] == pytest.approx(solve(ss, modified)[1])
    solve(ss, planner)
    assert planner.stats.path_steps == ss.getSolutionPath().getStateCount() - 1
    assert _moves(ss.getSolutionPath()) <= SINGLE_MOVES
    solve(ss, modified)
    steps, cost = modified.stats.path_steps, modified.stats.grid_cost
    solve(ss, planner)
    assert (planner.stats.path_steps, planner.stats.grid_cost) == (steps, cost)
    assert planner.stats.expanded < modified.stats.expanded / 4


def test_jump_points_expand_diagonal_moves_first():
    ny = 10
    jump_points = np.array([0 * ny + 0, 3 * ny + 1, 3 * ny + 4, 1 * ny + 4])
    cells = [divmod(int(n), ny) for n in cells_between(jump_points, ny)]
    assert cells == [(0, 0), (1, 1), (2, 1), (3, 1), (3, 2), (3, 3), (3, 4), (2, 4), (1, 4)]
    assert list(cells_between(jump_points[:1], ny)) == [0]


@pytest.mark.parametrize("case", ["case2", "case3"])
def test_lab_grid_cost_equals_modified_astar_with_far_fewer_expansions(case):
    ss = make_setup(scenario=case)
    si = ss.getSpaceInformation()
    costs, expanded = {}, {}
    for planner in (JumpPointSearch(si, resolution=0.05), ModifiedAStar(si, resolution=0.05)):
        ss.setPlanner(planner)
        assert ss.solve(10.0).getStatus() == EXACT
        costs[type(planner)] = planner.stats.grid_cost
        expanded[type(planner)] = planner.stats.expanded
        ss.clear()
    # Equally short on the grid (their cell paths may differ among equals).
    assert costs[JumpPointSearch] == costs[ModifiedAStar]
    assert expanded[JumpPointSearch] < 0.15 * expanded[ModifiedAStar]


def reference_problem(ss, planner, free):
    """(allowed, irregular) for the reference: the planner's graph moves (pinned against
    OMPL's own checks in grid/test_validity.py) and the cells within two moves (Chebyshev) of a
    cell where they differ from the plain grid's, every move between free cells without
    corner cutting."""
    graph = planner.search_graph()
    nx, ny = free.shape
    move_ok = graph.move_ok.reshape(8, nx, ny)
    index = {move: d for d, move in enumerate(MOVES)}
    plain = MoveRules(graph.accepted, corner_cutting=False)

    def allowed(cell, move):
        return 0 <= cell[0] < nx and 0 <= cell[1] < ny and bool(move_ok[index[move]][cell])

    odd = [
        (i, j)
        for i in range(nx)
        for j in range(ny)
        if any(allowed((i, j), move) != plain.allowed((i, j), move) for move in MOVES)
    ]
    irregular = {(i + a, j + b) for i, j in odd for a in range(-2, 3) for b in range(-2, 3)}
    return allowed, irregular


def assert_reference_search(free, start, goal, posts=None):
    ss = array_setup(free, start, goal, posts=posts)
    planner = JumpPointSearch(ss.getSpaceInformation(), resolution=1.0)
    status, _ = solve(ss, planner)
    allowed, irregular = reference_problem(ss, planner, free)
    expected = jump_point_search(allowed, irregular, start, goal)
    cells = None if expected.jump_points is None else single_moves(expected.jump_points)
    assert_searched_as(planner, status, expected.expanded, expected.generated, cells)
    return expected


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problem=occupancy_problems(max_size=24, max_blocked=0.35))
def test_the_search_is_the_reference_jump_point_search(problem):
    """Expanded and generated counts and the path equal an independent JPS written from
    the docstrings (tests/reference/jps.py)."""
    assert_reference_search(*problem)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problem=problems_with_posts())
def test_near_broken_moves_the_search_is_the_reference_one(problem):
    free, start, goal, posts = problem
    assert_reference_search(free, start, goal, posts)


def test_a_jump_that_ends_in_the_first_cell_is_a_jump_point():
    """Cell (0, 0) is node 0: a straight jump that ends there still reaches it, from the
    start or from a cell of a diagonal scan."""
    expected = assert_reference_search(np.ones((6, 1), dtype=bool), (5, 0), (0, 0))
    assert expected.jump_points == [(5, 0), (0, 0)]
    expected = assert_reference_search(np.ones((5, 4), dtype=bool), (3, 2), (0, 0))
    assert expected.jump_points == [(3, 2), (0, 0)]


def test_full_offer_buffers_end_diagonal_scans_as_the_reference_does():
    """On sparse 40 x 40 grids long diagonal scans find more jump points than the 16
    offers an expansion may make: the scan then offers its diagonal cell and stops."""
    rng = np.random.default_rng(3)
    overflows = 0
    for _ in range(8):
        free = rng.random((40, 40)) >= 0.04
        cells = np.argwhere(free)
        start, goal = (tuple(int(v) for v in cells[k]) for k in rng.choice(len(cells), 2))
        overflows += assert_reference_search(free, start, goal).overflows
    assert overflows >= 5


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
