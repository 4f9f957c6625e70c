"""JumpAStar's own cells, each against a reference computed in the test: the frontier near a
move that is not allowed, and the key cells it searches (the start lattice, the frontier and
the goal)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from gridplan_ompl import (
    ModifiedAStar,
)
from gridplan_ompl.grid.directions import DIRECTIONS
from gridplan_ompl.planners import search
from gridplan_ompl.planners.jump_astar import _is_key, frontier_cells

from ..support.gridworld import array_setup, solve
from .graphs import graph_of, random_free, whole_graph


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
