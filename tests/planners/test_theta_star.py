"""ThetaStar: valid any-angle paths (check(), a dense re-check, segments that fail
checkMotion repaired), shorter than ModifiedAStar's optimum with fewer turns, on random
grids, on every MovingAI scenario line and on the lab with real FCL; its line of sight is
every cell the segment touches being accepted."""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from ompl import util as ou

from gridplan_ompl import (
    ModifiedAStar,
    ThetaStar,
    load_scenarios,
    make_setup,
)
from gridplan_ompl.grid.directions import node_offsets
from gridplan_ompl.planners.theta_star import _SEEN, line_of_sight
from gridplan_ompl.planners.theta_star import sight_line_cells as planner_cells
from gridplan_ompl.trajectory.inputs import path_points

from ..reference.astar import MoveRules
from ..reference.theta import repaired, sight_line_cells, theta_star
from ..support.gridworld import (
    EXACT,
    INFEASIBLE,
    MOVINGAI,
    PostsChecker,
    array_setup,
    assert_searched_as,
    dense,
    dijkstra_length,
    movingai_queries,
    occupancy_problems,
    parse_drawn_map,
    path_cells,
    read_movingai_map,
    set_query,
    solve,
    turns,
)
from .graphs import random_free, whole_graph


def all_valid(si, points: np.ndarray) -> bool:
    state = si.allocState()
    for x, y in points.tolist():
        state[0], state[1] = x, y
        if not si.isValid(state):
            return False
    return True


def assert_valid(ss, planner, step: float) -> None:
    """check(), every state every ``step`` valid, and no segment needed repair (on the
    occupancy grids the line of sight implies a valid motion)."""
    path = ss.getSolutionPath()
    assert path.check()
    assert all_valid(ss.getSpaceInformation(), dense(path_points(path), step))
    assert planner.repaired_segments == 0


@pytest.mark.parametrize("lazy", [True, False])
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problem=occupancy_problems(max_size=64))
def test_paths_are_valid_and_never_much_longer_than_the_grid_optimum(lazy, problem):
    """Theta* is never longer than the optimum of the 8-connected graph; Lazy Theta* may
    be, rarely, by a few per cent."""
    free, start, goal = problem
    ss = array_setup(free, start, goal)
    planner = ThetaStar(ss.getSpaceInformation(), resolution=1.0, lazy=lazy)
    status, length = solve(ss, planner)
    optimum = dijkstra_length(free, start, goal, corner_cutting=False)
    assert status == (EXACT if math.isfinite(optimum) else INFEASIBLE)
    if math.isfinite(optimum):
        assert_valid(ss, planner, 0.05)
        assert length <= optimum * (1.05 if lazy else 1.0) + 1e-6


def _compare(ss, queries, planners) -> dict:
    """Per planner: the (length, turns) of each query, every path checked."""
    results = {planner: [] for planner in planners}
    for start, goal in queries:
        for planner in planners:
            set_query(ss, start, goal)
            ss.setPlanner(planner)
            assert ss.solve(10.0).getStatus() == EXACT, (start, goal)
            if isinstance(planner, ThetaStar):
                assert_valid(ss, planner, 0.1)
            path = ss.getSolutionPath()
            results[planner].append((path.length(), turns(path_points(path))))
    return {planner: np.array(rows) for planner, rows in results.items()}


def _assert_shorter_with_fewer_turns(theta: np.ndarray, modified: np.ndarray) -> None:
    ratios = theta[:, 0] / modified[:, 0]
    assert ratios.mean() <= 0.98
    assert ratios.max() <= 1.05
    assert theta[:, 1].sum() < modified[:, 1].sum()


@pytest.mark.parametrize("name", ["arena", "den312d"])
def test_on_every_movingai_scenario_line_shorter_with_fewer_turns(name):
    free = read_movingai_map(MOVINGAI / f"{name}.map")
    queries = [(start, goal) for start, goal, _, _ in movingai_queries(name)]
    ss = array_setup(free, *queries[0])
    si = ss.getSpaceInformation()
    theta, modified = ThetaStar(si, resolution=1.0), ModifiedAStar(si, resolution=1.0)
    results = _compare(ss, queries, [theta, modified])
    _assert_shorter_with_fewer_turns(results[theta], results[modified])


@pytest.mark.parametrize("blocked", [0.1, 0.2, 0.3])
def test_on_random_grids_shorter_on_average_with_fewer_turns(blocked):
    rng = np.random.default_rng(14)
    free = rng.random((64, 64)) >= blocked
    cells = np.argwhere(free)
    queries = []
    while len(queries) < 25:
        start, goal = (tuple(map(int, cells[k])) for k in rng.choice(len(cells), 2, False))
        if math.isfinite(dijkstra_length(free, start, goal, corner_cutting=False)):
            queries.append((start, goal))
    ss = array_setup(free, *queries[0])
    si = ss.getSpaceInformation()
    theta, modified = ThetaStar(si, resolution=1.0), ModifiedAStar(si, resolution=1.0)
    results = _compare(ss, queries, [theta, modified])
    _assert_shorter_with_fewer_turns(results[theta], results[modified])


@pytest.mark.parametrize("case", ["case2", "case3"])
def test_lab_paths_are_valid_shorter_and_turn_less(case, lab_model):
    ss = make_setup(scenario=case)
    si = ss.getSpaceInformation()
    lengths, turn_counts = {}, {}
    for planner in (ThetaStar(si, resolution=0.05), ModifiedAStar(si, resolution=0.05)):
        ss.setPlanner(planner)
        assert ss.solve(10.0).getStatus() == EXACT
        path = ss.getSolutionPath()
        assert path.check()
        points = path_points(path)
        assert lab_model.are_valid(dense(points, 0.01)).all()
        scenario = load_scenarios()[case]
        np.testing.assert_allclose(points[[0, -1]], [scenario.start, scenario.goal])
        lengths[type(planner)], turn_counts[type(planner)] = path.length(), turns(points)
        ss.clear()
    assert lengths[ThetaStar] < 0.97 * lengths[ModifiedAStar]
    assert turn_counts[ThetaStar] < turn_counts[ModifiedAStar]


def test_a_segment_that_fails_check_motion_is_split_along_its_cells():
    """A post off every move between cell centres, but on the straight line from the
    start to the goal: the grid sees through, checkMotion does not."""
    free = np.ones((20, 5), dtype=bool)
    post = np.array([[6.2, 1.4]])  # on the line from (0.5, 0.5) to (19.5, 3.5)
    ss = array_setup(free, (0, 0), (19, 3), posts=post, post_radius=0.05)
    si = ss.getSpaceInformation()
    planner = ThetaStar(si, resolution=1.0)
    status, length = solve(ss, planner)
    assert status == EXACT
    assert planner.repaired_segments == 1
    path = ss.getSolutionPath()
    assert path.check()
    assert all_valid(si, dense(path_points(path), 0.02))
    assert math.hypot(19, 3) < length < 19 + 3  # the cells' chain, edge by edge
    unobstructed = array_setup(free, (0, 0), (19, 3))
    planner = ThetaStar(unobstructed.getSpaceInformation(), resolution=1.0)
    assert solve(unobstructed, planner)[1] == pytest.approx(math.hypot(19, 3))
    assert planner.repaired_segments == 0


def test_line_of_sight_needs_every_cell_the_line_touches():
    """Through a cell corner the line touches all four cells: a blocked side cell there
    breaks the sight line even though the line only grazes it."""
    free = np.ones((3, 3), dtype=bool)
    free[1, 0] = False
    ss = array_setup(free, (0, 0), (2, 2))
    planner = ThetaStar(ss.getSpaceInformation(), resolution=1.0)
    status, length = solve(ss, planner)
    assert status == EXACT
    assert length > 2 * math.sqrt(2) + 1e-9


def test_stats_count_segments_and_their_length_in_the_papers_units():
    ss = array_setup(np.ones((30, 30), dtype=bool), (1, 2), (25, 11))
    planner = ThetaStar(ss.getSpaceInformation(), resolution=1.0)
    status, length = solve(ss, planner)
    assert status == EXACT and length == pytest.approx(math.hypot(24, 9))
    assert planner.stats.path_steps == 1
    assert planner.stats.grid_cost == round(10 * math.hypot(24, 9))


def assert_reference_search(free, start, goal, lazy: bool):
    """Solve with ThetaStar; its counts and path equal the reference's, which it returns."""
    expected = theta_star(MoveRules(free, corner_cutting=False), start, goal, lazy)
    ss = array_setup(free, start, goal)
    planner = ThetaStar(ss.getSpaceInformation(), resolution=1.0, lazy=lazy)
    status, _ = solve(ss, planner)
    assert_searched_as(planner, status, expected.expanded, expected.generated, expected.path)
    return planner, expected


@pytest.mark.parametrize("lazy", [True, False])
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problem=occupancy_problems(max_size=12))
def test_the_search_is_the_reference_theta_star(lazy, problem):
    """Expanded and generated counts and the path equal an independent Theta* (or Lazy
    Theta*) written from the docstrings (tests/reference/theta.py)."""
    planner, expected = assert_reference_search(*problem, lazy)
    if expected.path is not None:
        assert planner.stats.path_steps == len(expected.path) - 1
        assert planner.stats.grid_cost == papers_cost(expected.path)


def papers_cost(path: list[tuple[int, int]]) -> int:
    """SearchStats.grid_cost as documented: 10 per straight cell, 14 per diagonal one, 10
    per cell of Euclidean length for a segment at any other angle; rounded once."""
    total = 0.0
    for (ai, aj), (bi, bj) in itertools.pairwise(path):
        di, dj = abs(bi - ai), abs(bj - aj)
        if min(di, dj) in (0, max(di, dj)):
            total += 14 * min(di, dj) + 10 * (max(di, dj) - min(di, dj))
        else:
            total += 10 * math.hypot(di, dj)
    return round(total)


# Lazy Theta* re-parents expanded nodes that cannot see their parent on these grids
# (# blocked, S start, G goal; the top line is the highest y); on the third, two expanded
# neighbours offer a node the same cost, and the first in move order is its parent.
REPARENTING_GRIDS = [
    """
    ..........
    ....##....
    ....##..G.
    .S..##....
    ..........
    """,
    """
    ...#......
    ...#.###..
    .S.#...#G.
    .......#..
    ....#.....
    """,
    """
    .#....
    #S....
    .#.#..
    .#...#
    .....#
    ......
    ......
    ......
    .G....
    """,
]


@pytest.mark.parametrize("lazy", [True, False])
@pytest.mark.parametrize("text", REPARENTING_GRIDS)
def test_lazy_theta_star_reparents_as_the_reference_does(lazy, text):
    _, expected = assert_reference_search(*parse_drawn_map(text), lazy)
    assert expected.path is not None
    assert expected.reparented > 0 if lazy else expected.reparented == 0


def test_sight_line_cells_are_the_cells_the_segment_walks_as_integers():
    from gridplan_ompl.grid.directions import node_offsets

    ny = 9
    for a, b in [((0, 0), (7, 3)), ((6, 8), (0, 2)), ((3, 0), (3, 8)), ((1, 7), (6, 1))]:
        cells = planner_cells(a[0] * ny + a[1], b[0] * ny + b[1], ny, node_offsets(ny))
        assert cells.dtype.kind == "i"
        assert [divmod(int(c), ny) for c in cells] == sight_line_cells(a, b)


def centres_motion(si):
    """``checkMotion`` between the centres of two unit cells, as a function of the cells."""

    def motion_ok(a, b) -> bool:
        sa, sb = si.allocState(), si.allocState()
        sa[0], sa[1], sb[0], sb[1] = a[0] + 0.5, a[1] + 0.5, b[0] + 0.5, b[1] + 0.5
        return si.checkMotion(sa, sb)

    return motion_ok


# Posts on the segment between the centres of cells (0, 0) and (19, 3), off every move
# between neighbouring cell centres; the second set makes a piece of two moves fail.
POST_SETS = [
    [(6.2, 1.4)],
    [(3.73, 1.01), (10.0, 1.75), (12.3, 2.06)],
]


@pytest.mark.parametrize("posts", POST_SETS)
def test_a_failing_segment_keeps_the_cells_halving_gives(posts):
    """A segment that fails checkMotion is split at its middle cell, and so on, until
    each piece passes: the path is exactly the reference halving's cells
    (tests/reference/theta.py), and every piece passes checkMotion."""
    free = np.ones((20, 5), dtype=bool)
    ss = array_setup(free, (0, 0), (19, 3), posts=np.array(posts), post_radius=0.05)
    ss.setup()  # the motion validator checks every 0.05 cells from here on
    si = ss.getSpaceInformation()
    assert isinstance(si.getStateValidityChecker(), PostsChecker)

    motion_ok = centres_motion(si)
    # The posts break no move between neighbouring cells: the grid sees start to goal.
    assert all(
        motion_ok((i, j), (i + di, j + dj))
        for i in range(20)
        for j in range(5)
        for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1))
        if i + di < 20 and 0 <= j + dj < 5
    )
    expected, failed = repaired(sight_line_cells((0, 0), (19, 3)), motion_ok)
    assert failed[0] == 21 and (len(posts) == 1 or 2 in failed)
    planner = ThetaStar(si, resolution=1.0)
    status, _ = solve(ss, planner)
    assert status == EXACT and planner.repaired_segments == 1
    assert path_cells(planner) == expected
    assert ss.getSolutionPath().check()


def test_a_failing_later_segment_is_split_along_its_own_cells(capfd):
    """Around a corner the path has two segments; a post on the second (off every move
    between neighbouring cells) makes only that one fail: the first is kept, the second
    becomes the halving of its own cells, and OMPL's debug log says so."""
    free = np.zeros((20, 12), dtype=bool)
    free[:, :3] = free[16:, :] = True  # an L: a corridor along the bottom, then up
    start, goal = (0, 1), (18, 10)
    plain = array_setup(free, start, goal)
    first = ThetaStar(plain.getSpaceInformation(), resolution=1.0)
    assert solve(plain, first)[0] == EXACT
    corner_path = path_cells(first)
    assert len(corner_path) == 3
    a, b = np.array(corner_path[1]) + 0.5, np.array(corner_path[2]) + 0.5
    moves = [
        (np.array((i, j)) + 0.5, np.array((i + di, j + dj)) + 0.5)
        for i, j in np.argwhere(free).tolist()
        for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1))
        if 0 <= i + di < 20 and 0 <= j + dj < 12 and free[i + di, j + dj]
    ]

    def clearance(point):
        """Distance from ``point`` to the nearest move between neighbouring centres."""
        gaps = []
        for p, q in moves:
            t = np.clip((point - p) @ (q - p) / ((q - p) @ (q - p)), 0.0, 1.0)
            gaps.append(np.linalg.norm(point - (p + t * (q - p))))
        return min(gaps)

    post = next(
        point for t in np.linspace(0.3, 0.7, 41) if clearance(point := a + t * (b - a)) > 0.07
    )
    ss = array_setup(free, start, goal, posts=post[None], post_radius=0.05)
    ss.setup()
    si = ss.getSpaceInformation()

    motion_ok = centres_motion(si)
    second, failed = repaired(sight_line_cells(corner_path[1], corner_path[2]), motion_ok)
    assert failed and motion_ok(corner_path[0], corner_path[1])
    planner = ThetaStar(si, resolution=1.0)
    ou.setLogLevel(ou.LOG_DEBUG)
    try:
        capfd.readouterr()
        assert solve(ss, planner)[0] == EXACT
        log = capfd.readouterr().out
    finally:
        ou.setLogLevel(ou.LOG_WARN)
    assert planner.repaired_segments == 1
    assert path_cells(planner) == corner_path[:2] + second[1:]
    assert ss.getSolutionPath().check()
    line = "ThetaStar: 1 segment(s) failed checkMotion and were split along their cells"
    assert line in [text.partition(":")[2].strip() for text in log.splitlines()]


def test_by_default_theta_star_is_lazy_with_no_repairs_yet():
    free = np.ones((6, 6), dtype=bool)
    ss = array_setup(free, (0, 0), (5, 3))
    si = ss.getSpaceInformation()
    default = ThetaStar(si, resolution=1.0)
    lazy, eager = ThetaStar(si, 1.0, lazy=True), ThetaStar(si, 1.0, lazy=False)
    assert default.lazy and default.expansion_rule is lazy.expansion_rule
    assert eager.expansion_rule is not lazy.expansion_rule
    assert default.repaired_segments == 0
    solve(ss, default)
    default.repaired_segments = 3
    default.clear()
    assert default.repaired_segments == 0


def test_the_robot_radius_shapes_theta_stars_graph_as_modified_astars():
    free = np.ones((15, 15), dtype=bool)
    free[7, 4:11] = False
    graphs = []
    for planner_class in (ThetaStar, ModifiedAStar):
        ss = array_setup(free, (2, 2), (12, 12))
        planner = planner_class(ss.getSpaceInformation(), resolution=1.0, robot_radius=1.2)
        assert solve(ss, planner)[0] == EXACT
        graphs.append(planner.search_graph())
    # Each graph is made ready where its search went: they agree wherever both are.
    both = graphs[0].ready & graphs[1].ready
    assert both.sum() > 100
    np.testing.assert_array_equal(graphs[0].accepted[both], graphs[1].accepted[both])
    np.testing.assert_array_equal(graphs[0].move_ok[:, both], graphs[1].move_ok[:, both])
    assert graphs[0].accepted[both].sum() < both.sum() - 20  # the radius removed cells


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
        walked = [divmod(int(n), 8) for n in planner_cells(na, nb, 8, offsets)]
        crossed = {(i, j) for i, j in np.ndindex(9, 8) if segment_meets_square(a, b, i, j, True)}
        assert set(walked) == crossed and walked[0] == a and walked[-1] == b
        steps = np.abs(np.diff(np.array(walked), axis=0))
        assert len(steps) == 0 or steps.max() == 1
        along = [(c[0] - a[0]) * (b[0] - a[0]) + (c[1] - a[1]) * (b[1] - a[1]) for c in walked]
        assert along == sorted(along)
    assert 10 < seen < 140
