"""JumpAStar: the paper's proposed planner, jumping two cells over a free cell."""

from __future__ import annotations

import numpy as np

from ..grid.directions import DIRECTIONS
from ..grid.moves import neighbour
from . import search
from .base import SearchGraph
from .modified_astar import ModifiedAStar


def two_cell_jumps(
    current, goal, ny, g, parent, move_ok, marks, offsets, costs, out_node, out_via, out_cost
):
    """The paper's jump: in each allowed direction, the key cell two steps away over the
    cell in between (both steps allowed), and the adjacent cell if it is a key cell.
    ``marks`` holds the key cells."""
    count = 0
    for d in range(8):
        if not move_ok[d, current]:
            continue
        near = current + offsets[d]
        far = near + offsets[d]
        if move_ok[d, near] and marks[far]:
            out_node[count] = far
            out_via[count] = current
            out_cost[count] = 2.0 * costs[d]
            count += 1
        if marks[near]:
            out_node[count] = near
            out_via[count] = current
            out_cost[count] = costs[d]
            count += 1
    return count


def frontier_cells(move_ok: np.ndarray) -> np.ndarray:
    """Cells where some move among the cells of their 3 x 3 neighbourhood is not allowed.

    Away from the frontier every move between neighbours is allowed, which is what makes
    skipping cells there safe. Cells next to a blocked cell or the grid border are
    frontier cells.
    """
    interior = np.ones(move_ok.shape[1:], dtype=bool)
    for ai in (-1, 0, 1):
        for aj in (-1, 0, 1):
            for d, (di, dj) in enumerate(DIRECTIONS):
                if abs(ai + di) <= 1 and abs(aj + dj) <= 1:
                    interior &= neighbour(move_ok[d], ai, aj)
    return ~interior


def key_cells(frontier: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> np.ndarray:
    """(nx, ny) bool: the two-cell lattice through ``start``, the frontier and the goal."""
    key = frontier.copy()
    key[start[0] % 2 :: 2, start[1] % 2 :: 2] = True
    key[goal] = True
    return key


class JumpAStar(ModifiedAStar):
    """The proposed planner (paper Sec. III-D) on ModifiedAStar's move rules.

    Reading of the paper: from a node, in each of the eight directions, jump to the
    cell two steps away when the cell in between is free and both steps are allowed
    ("the successor node and the parent node have a common empty node in between"; each
    step is corner-safe and motion-checked), at cost 2r or 2r*sqrt(2); where the jump is
    not possible, search with the neighbouring node instead. Ties on f go to the least
    h ("only the nodes with the least f(n) and with smallest h(n)"), then the most
    recently generated node. ``heuristic="paper"`` is Eq. 4 (Euclidean).

    The literal rule is incomplete: landing only on every other cell, it misses side
    openings and goals of the other parity. Our completeness rule makes the searched
    nodes the *key cells* (``key_cells``): the lattice of cells an even number of steps
    from the start along both axes, every frontier cell (``frontier_cells``: a cell
    around which some move between neighbours is not allowed, e.g. one touching an
    obstacle) and the goal. From a node, a direction offers the cell two steps away if
    both steps are allowed and it is a key cell, and the adjacent cell if it is a key
    cell (``two_cell_jumps``). Open space is thus searched on the two-cell lattice only
    (about a quarter of its cells), while cells along obstacles are searched one by one.

    Completeness (JumpAStar finds a path whenever ModifiedAStar does). Take a
    ModifiedAStar path. Consecutive key cells on it are adjacent, so offered. Between
    them lies a run of non-key cells p_1..p_m, each interior (not frontier), so every
    move inside the 3 x 3 block N(p_k) around it is allowed. Every 2 x 2 block holds one
    lattice cell: pick lattice cells l_k in N(p_k), with l_1 also next to the key cell
    before the run and l_m next to the one after it (those steps stay inside N(p_1) and
    N(p_m)). Consecutive l_k, l_k+1 are equal or differ by twice a direction, and the
    cell between them lies in N(p_k) and in N(p_k+1): it is either a key cell (two
    single steps) or not (one jump). So the key cells connect wherever the path goes.
    Jump paths are optimal among such paths and may be a little longer than
    ModifiedAStar's optimum; near the goal the search steps singly where it must, so
    the goal is reached exactly.
    """

    expansion_rule = search.expansion_rule(two_cell_jumps)
    _frontier: tuple[SearchGraph, np.ndarray] | None = None

    def query_marks(self, graph: SearchGraph, start: int, goal: int) -> np.ndarray:
        """The key cells of this query, flattened."""
        if self._frontier is None or self._frontier[0] is not graph:
            self._frontier = (graph, frontier_cells(graph.move_ok.reshape(8, *graph.spec.shape)))
        ny = graph.spec.shape[1]
        cells = key_cells(self._frontier[1], divmod(start, ny), divmod(goal, ny))
        return cells.reshape(-1)
