"""JumpAStar: the paper's proposed planner, jumping two cells over a free cell."""

from __future__ import annotations

import numba

from ..grid.directions import DIRECTIONS
from ..grid.moves import NO_CORNER_CUTTING
from . import search
from .graph import GraphRule, MarksRule
from .modified_astar import ModifiedAStar


@numba.njit(inline="always")
def _is_key(node, query, ny, frontier):
    """Is ``node`` a key cell: on the two-cell lattice through the start, on the frontier
    or a goal?"""
    start = query.start
    on_lattice = (node // ny - start // ny) % 2 == 0 and (node % ny - start % ny) % 2 == 0
    return on_lattice or frontier[node] != 0 or search.is_goal(node, query)


def two_cell_jumps(current, graph, query, state, offers):
    """The paper's jump: in each allowed direction, the key cell two steps away over the
    cell in between (both steps allowed), and the adjacent cell if it is a key cell.
    ``graph.marks`` holds the frontier cells."""
    moves, frontier, ready, offsets, costs, ny = graph
    count = 0
    for d in range(8):
        if not (moves[current] >> d) & 1:
            continue
        near = current + offsets[d]
        if not ready[near]:
            return -(near + 1)
        if (moves[near] >> d) & 1:
            far = near + offsets[d]
            if not ready[far]:
                return -(far + 1)
            if _is_key(far, query, ny, frontier):
                offers.node[count] = far
                offers.via[count] = current
                offers.cost[count] = search.move_cost(
                    current, near, costs[d], query
                ) + search.move_cost(near, far, costs[d], query)
                count += 1
        if _is_key(near, query, ny, frontier):
            offers.node[count] = near
            offers.via[count] = current
            offers.cost[count] = search.move_cost(current, near, costs[d], query)
            count += 1
    return count


@numba.njit(cache=True)
def frontier_cells(graph, accepted, nx, rectangle):
    """Mark in ``graph.marks`` the cells of ``rectangle`` where some move among the cells
    of their 3 x 3 neighbourhood is not allowed (a cell beyond the grid allows none).

    Away from the frontier every move between neighbours is allowed, which is what makes
    skipping cells there safe. Cells next to a blocked cell or the grid border are
    frontier cells.
    """
    moves, ny = graph.moves, graph.ny
    i0, i1, j0, j1 = rectangle
    for i in range(i0, i1):
        for j in range(j0, j1):
            frontier = False
            for ai in range(-1, 2):
                for aj in range(-1, 2):
                    a, b = i + ai, j + aj
                    inside = 0 <= a < nx and 0 <= b < ny
                    for d in range(8):
                        within = abs(ai + DIRECTIONS[d, 0]) <= 1 and abs(aj + DIRECTIONS[d, 1]) <= 1
                        if within and (not inside or not (moves[a * ny + b] >> d) & 1):
                            frontier = True
            graph.marks[i * ny + j] = frontier


_FRONTIER = MarksRule(frontier_cells, reach=1)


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
    nodes the *key cells* (``_is_key``): the lattice of cells an even number of steps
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

    def graph_rule(self) -> GraphRule:
        """ModifiedAStar's moves, with the frontier cells marked."""
        return GraphRule(NO_CORNER_CUTTING, self.robot_radius / self.resolution, _FRONTIER)
