"""The planners' documented search order, pinned by exact expanded-node counts.

Each planner documents its open-list order (least f, then least h, then the most
recently generated node) and its move rule. An independent exact A* written from those
docstrings (``tests/reference/astar.py``) predicts how many nodes each planner expands and
generates on small occupancy grids; the grids are ones on which every other tie-break
tried gives another count, and on which the count does not depend on the order the
eight moves are tried in (which no docstring fixes).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from ompl import base as ob

from gridplan_ompl import GridAStar, JumpAStar, ModifiedAStar
from gridplan_ompl.planners import search

from ..reference.astar import (
    DOCUMENTED,
    MOVES,
    TIE_BREAKS,
    MoveRules,
    Result,
    astar,
    half_manhattan,
    octile,
)
from ..support.gridworld import array_setup, parse_drawn_map

PLANNERS = (GridAStar, ModifiedAStar, JumpAStar)

# Found by a random search for grids that tell the tie-breaks apart (# blocked, S start,
# G goal; the top line is the highest y).
GRIDS = {
    "pocketed": """
        ...#...
        ......#
        .....#.
        ...#.S.
        ...#...
        ..#.#..
        .G#...#
        #.###..
    """,
    "scattered": """
        ..#..#..
        ..#.....
        .....#..
        ........
        .....##.
        .......S
        .....#..
        ..##....
        ..G..#..
    """,
    "diagonal gaps": """
        ###.#..###
        .#..#....#
        ##..#...#.
        #..##..#.#
        ....#..#G.
        ....#..#.#
        #.#...#.#.
        S#...#...#
    """,
}


# Every order of the eight moves a refactor might pick would do; these few stand for them.
MOVE_ORDERS = [MOVES, MOVES[::-1], MOVES[4:] + MOVES[:4], MOVES[1::2] + MOVES[::2]]


def reference(
    planner_class: type,
    free: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    tie_break: str = DOCUMENTED,
    order: tuple = MOVES,
    far_first: bool = True,
    heuristic=octile,
) -> Result:
    rules = MoveRules(free, corner_cutting=planner_class is GridAStar, order=order)
    if planner_class is JumpAStar:
        successors = rules.jumps(start, goal, far_first)
    else:
        successors = rules.single_steps
    return astar(start, goal, successors, heuristic, tie_break)


def reference_for_any_order(planner_class, free, start, goal, heuristic=octile) -> set[Result]:
    """The documented search's results under the move orders (and jump-offer orders) tried."""
    return {
        reference(planner_class, free, start, goal, DOCUMENTED, order, far_first, heuristic)
        for order, far_first in itertools.product(MOVE_ORDERS, (True, False))
    }


def planner_result(planner_class, free, start, goal, heuristic="octile") -> tuple[int, int, float]:
    ss = array_setup(free, start, goal)
    planner = planner_class(ss.getSpaceInformation(), resolution=1.0, heuristic=heuristic)
    ss.setPlanner(planner)
    status = ss.solve(10.0).getStatus()
    length = ss.getSolutionPath().length() if status == ob.PlannerStatus.EXACT_SOLUTION else None
    return planner.stats.expanded, planner.stats.generated, length


def assert_same_search(planner_class, free, start, goal, expected: Result, heuristic="octile"):
    expanded, generated, length = planner_result(planner_class, free, start, goal, heuristic)
    assert (expanded, generated) == (expected.expanded, expected.generated)
    if expected.cost is None:
        assert length is None
    else:
        assert length == pytest.approx(
            float(expected.cost.a) + math.sqrt(2) * float(expected.cost.b)
        )


@pytest.mark.parametrize("planner_class", PLANNERS)
@pytest.mark.parametrize("grid", GRIDS)
def test_expanded_and_generated_counts_equal_the_reference_search(planner_class, grid):
    free, start, goal = parse_drawn_map(GRIDS[grid])
    results = reference_for_any_order(planner_class, free, start, goal)
    assert len(results) == 1  # the count is the tie-break's, not the move order's
    assert_same_search(planner_class, free, start, goal, results.pop())


@pytest.mark.parametrize("planner_class", PLANNERS)
def test_the_grids_tell_every_other_tie_break_apart(planner_class):
    grids = [parse_drawn_map(text) for text in GRIDS.values()]
    documented = [reference(planner_class, *grid).expanded for grid in grids]
    for tie_break in TIE_BREAKS:
        if tie_break != DOCUMENTED:
            other = [reference(planner_class, *grid, tie_break).expanded for grid in grids]
            assert other != documented, tie_break


@st.composite
def small_problems(draw):
    nx, ny = draw(st.integers(3, 12)), draw(st.integers(3, 12))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    free = rng.random((nx, ny)) >= draw(st.floats(0.0, 0.4))
    cells = np.argwhere(free)
    assume(len(cells) >= 2)
    start, goal = (
        tuple(int(v) for v in cells[k]) for k in rng.choice(len(cells), 2, replace=False)
    )
    return free, start, goal


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    problem=small_problems(),
    planner=st.sampled_from(
        [
            (GridAStar, "octile"),
            (GridAStar, "paper"),
            (ModifiedAStar, "octile"),
            (JumpAStar, "octile"),
        ]
    ),
)
def test_counts_equal_the_reference_search_on_random_grids(problem, planner):
    planner_class, heuristic = planner
    free, start, goal = problem
    # GridAStar's paper heuristic is half the Manhattan distance (Eq. 2).
    reference_heuristic = half_manhattan if heuristic == "paper" else octile
    results = reference_for_any_order(planner_class, free, start, goal, reference_heuristic)
    assume(len(results) == 1)
    assert_same_search(planner_class, free, start, goal, results.pop(), heuristic)


def four_neighbours(current, graph, query, state, offers):
    """Only the four straight moves: a rule written as the search module says one is."""
    count = 0
    for d in range(4):
        if (graph.moves[current] >> d) & 1:
            offers.node[count] = current + graph.offsets[d]
            offers.via[count] = current
            offers.cost[count] = graph.costs[d]
            count += 1
    return count


def test_a_planner_with_a_rule_of_its_own_searches_by_it():
    """A rule made with ``search.expansion_rule`` is the function it wraps, documented as
    it is, and the search offers exactly what it returns."""

    # Made here, not at import: mutmut credits what runs at import to no test.
    class FourConnectedAStar(ModifiedAStar):
        expansion_rule = search.expansion_rule(four_neighbours)

    rule = FourConnectedAStar.expansion_rule
    assert rule.function is four_neighbours and rule.__doc__ == four_neighbours.__doc__
    for text in GRIDS.values():
        free, start, goal = parse_drawn_map(text)
        rules = MoveRules(free, corner_cutting=False, order=MOVES[:4])
        expected = astar(start, goal, rules.single_steps, octile)
        assert_same_search(FourConnectedAStar, free, start, goal, expected)
        ss = array_setup(free, start, goal)
        planner = FourConnectedAStar(ss.getSpaceInformation(), resolution=1.0)
        ss.setPlanner(planner)
        if ss.solve(10.0).getStatus() == ob.PlannerStatus.EXACT_SOLUTION:
            steps = np.abs(np.diff(planner.last_path, axis=0)).sum(axis=1)
            np.testing.assert_array_equal(steps, 1.0)


def heap_invariants(state: search.SearchState) -> None:
    """The open list is a binary heap in the documented order whose ``position`` index
    names each node's slot (and -1 for every generated node not in it)."""
    arrays = state.arrays
    size = int(state.counters[search.HEAP_SIZE])
    nodes = arrays.heap_node[:size]
    np.testing.assert_array_equal(arrays.position[nodes], np.arange(size))
    generated = arrays.generated_nodes[: state.generated]
    assert arrays.seen[generated].all() and arrays.seen.sum() == len(generated)
    outside = np.setdiff1d(generated, nodes)
    np.testing.assert_array_equal(arrays.position[outside], -1)
    f, h, seq = arrays.heap_key[:size].T
    for child in range(1, size):
        parent = (child - 1) // 2
        # The documented order: least f (within 1e-9), then least h, then most recent.
        if abs(f[child] - f[parent]) > 1e-9:
            assert f[parent] < f[child]
        else:
            assert (h[parent], seq[parent]) < (h[child], seq[child])


def kernel_on(free: np.ndarray, start, goal):
    """GridAStar solved from ``start`` to ``goal`` on ``free``, and ``run(state, start,
    goal, budget)``: one call of the search kernel on that planner's graph, between cells."""
    ss = array_setup(free, start, goal)
    planner = GridAStar(ss.getSpaceInformation(), resolution=1.0)
    ss.setPlanner(planner)
    ss.solve(10.0)
    graph, ny = planner.search_graph(), free.shape[1]

    def run(state: search.SearchState, start, goal, budget: int) -> int:
        query = search.Query(start[0] * ny + start[1], goal[0] * ny + goal[1], search.OCTILE)
        return search.search_kernel(None, graph.arrays, query, state.arrays, budget)

    return planner, run


def test_the_open_list_stays_a_heap_indexed_by_position_after_every_expansion():
    rng = np.random.default_rng(11)
    for _ in range(3):
        free = rng.random((25, 25)) >= 0.2
        cells = np.argwhere(free)
        start, goal = (tuple(int(v) for v in cells[k]) for k in rng.choice(len(cells), 2, False))
        planner, run = kernel_on(free, start, goal)
        state = search.SearchState(free.size)
        outcome, calls = search.RUNNING, 0
        while outcome == search.RUNNING:
            outcome = run(state, start, goal, 1)
            heap_invariants(state)
            calls += 1
        assert calls == state.expanded == planner.stats.expanded > 20


def test_search_arrays_have_the_types_the_compiled_loop_is_cached_for():
    """One compiled (and cached) search loop serves every planner: arrays of other types
    would make numba compile another. They also set the memory per node, 58 bytes, paid
    only for the nodes a search reaches (the arrays start untouched)."""
    state = search.SearchState(10)
    dtypes = [array.dtype for array in state.arrays]
    assert dtypes == [
        np.float64, np.int64, np.bool_, np.bool_, np.int32, np.int32, np.float64, np.int32,
        np.int32, np.int64,
    ]  # fmt: skip
    assert [array.shape for array in state.arrays] == [(10,)] * 6 + [(10, 3)] + [(10,)] * 2 + [(5,)]
    assert sum(array.nbytes for array in state.arrays[:-1]) == 58 * 10
    # Nothing is seen yet: g and parent read as a fresh search's.
    assert np.isinf(state.g).all() and (state.parent == -1).all() and not state.closed.any()
    assert not state.arrays.seen.any() and not state.counters.any()


def test_a_reset_search_leaves_the_arrays_of_a_fresh_one():
    """Arrays reused after ``reset`` end a search exactly as fresh arrays do: the entries
    the last search wrote are restored, everywhere, not only where the new one looks."""
    free = np.random.default_rng(5).random((20, 20)) >= 0.15
    cells = [tuple(cell) for cell in np.argwhere(free).tolist()]
    _, run = kernel_on(free, cells[0], cells[-1])
    reused, fresh = search.SearchState(free.size), search.SearchState(free.size)
    run(reused, cells[0], cells[-1], 10**6)  # a long search first
    reused.reset()
    near = cells[len(cells) // 2], cells[len(cells) // 2 + 3]
    run(reused, *near, 10**6)
    run(fresh, *near, 10**6)
    for name in ("g", "parent", "closed"):
        np.testing.assert_array_equal(getattr(reused, name), getattr(fresh, name), name)
    np.testing.assert_array_equal(reused.arrays.seen, fresh.arrays.seen)
    assert reused.expanded == fresh.expanded and reused.generated == fresh.generated
