"""JumpPointSearch: optimal Jump Point Search on ModifiedAStar's graph (no corner cutting)."""

from __future__ import annotations

import numba
import numpy as np

from ..grid.directions import DIRECTIONS, MOVE_ALONG
from ..grid.moves import NO_CORNER_CUTTING, cells_allow
from . import search
from .graph import GraphRule, MarksRule, SearchGraph
from .modified_astar import ModifiedAStar

# Moves are indexed as in grid.directions: E, N, W, S, then NE, NW, SW, SE.
# The two straight moves at right angles to straight move d.
_ACROSS = np.array([(1, 3), (2, 0), (3, 1), (0, 2)], dtype=np.int64)
# The diagonal move made of straight moves a and b: _DIAGONAL[a, b] (-1 if they are not
# at right angles); the straight moves a diagonal d is made of: _PARTS[d - 4].
_DIAGONAL = np.array([[-1, 4, -1, 7], [4, -1, 5, -1], [-1, 5, -1, 6], [7, -1, 6, -1]])
_PARTS = np.array([(0, 1), (2, 1), (2, 3), (0, 3)], dtype=np.int64)

# What a jump that runs into a blocked move returns instead of a node; what one that
# reaches a node that is not ready returns (with that node in place of its steps).
_NO_JUMP = -1
_NOT_READY = -2

# Cells this close (in moves) to an irregular move are searched without pruning: every
# path the pruning rule compares at a cell runs within two cells of it.
_RULE_REACH = 2


@numba.njit(inline="always")
def _allows(moves, d, node):
    return (moves[node] >> d) & 1


@numba.njit(inline="always")
def _jump_straight(node, d, query, graph):
    """(jump point, steps) of the straight jump along move d that has just entered
    ``node``, (_NO_JUMP, steps) where it runs into a blocked move, or (_NOT_READY, m)
    where it must read node m, which is not ready."""
    moves, irregular, ready, offsets = graph.moves, graph.marks, graph.ready, graph.offsets
    steps = 1
    across_a, across_b = _ACROSS[d, 0], _ACROSS[d, 1]
    while True:
        if not ready[node]:
            return _NOT_READY, node
        if irregular[node] or search.is_goal(node, query):
            return node, steps
        behind = node - offsets[d]
        # A side cell is a forced neighbour when the cell behind us cannot step to it.
        if _allows(moves, across_a, node) and not _allows(moves, across_a, behind):
            return node, steps
        if _allows(moves, across_b, node) and not _allows(moves, across_b, behind):
            return node, steps
        if not _allows(moves, d, node):
            return _NO_JUMP, steps
        node += offsets[d]
        steps += 1


@numba.njit(inline="always")
def _offer(node, via, cost, count, offers):
    offers.node[count] = node
    offers.via[count] = via
    offers.cost[count] = cost
    return count + 1


@numba.njit(inline="always")
def _offer_jumps(current, e, later, count, query, graph, offers):
    """Offer the jump points move e from ``current`` leads to; the new offer count, or
    -(m + 1) where the jump must read node m, which is not ready.

    A straight move leads to at most one. A diagonal scan offers, from each diagonal
    cell whose straight jumps along the diagonal's parts find jump points, those jump
    points themselves (reached diagonal first, then straight), and goes on: the diagonal
    cell would only lead to them and to the rest of the diagonal (Harabor and Grastien's
    pruning of intermediate jump points). When the offer buffer could not also hold one
    offer for each of the ``later`` moves still to try, the diagonal cell is offered
    instead and the scan ends there.
    """
    moves, irregular, ready, offsets, costs = (
        graph.moves, graph.marks, graph.ready, graph.offsets, graph.costs
    )  # fmt: skip
    if e < 0 or not _allows(moves, e, current):
        return count
    node = current + offsets[e]
    if e < 4:
        node, steps = _jump_straight(node, e, query, graph)
        if node == _NOT_READY:
            return -(steps + 1)
        if node == _NO_JUMP:
            return count
        return _offer(node, current, steps * costs[e], count, offers)
    part_a, part_b = _PARTS[e - 4, 0], _PARTS[e - 4, 1]
    steps = 1
    while True:
        if not ready[node]:
            return -(node + 1)
        diagonal_cost = steps * costs[e]
        if irregular[node] or search.is_goal(node, query):
            return _offer(node, current, diagonal_cost, count, offers)
        end_a, steps_a = _NO_JUMP, 0
        if _allows(moves, part_a, node):
            end_a, steps_a = _jump_straight(node + offsets[part_a], part_a, query, graph)
            if end_a == _NOT_READY:
                return -(steps_a + 1)
        end_b, steps_b = _NO_JUMP, 0
        if _allows(moves, part_b, node):
            end_b, steps_b = _jump_straight(node + offsets[part_b], part_b, query, graph)
            if end_b == _NOT_READY:
                return -(steps_b + 1)
        # int(): in a pure-Python run numpy's bool + bool is a logical or.
        found = int(end_a != _NO_JUMP) + int(end_b != _NO_JUMP)
        if found > 0 and count + found + 1 + later > search.MAX_OFFERS:
            return _offer(node, current, diagonal_cost, count, offers)
        if end_a != _NO_JUMP:
            count = _offer(end_a, current, diagonal_cost + steps_a * costs[part_a], count, offers)
        if end_b != _NO_JUMP:
            count = _offer(end_b, current, diagonal_cost + steps_b * costs[part_b], count, offers)
        if not _allows(moves, e, node):
            return count
        node += offsets[e]
        steps += 1


@numba.njit(inline="always")
def _arrival(current, back, ny):
    """The move by which ``current`` was entered on the way from jump point ``back``:
    the diagonal if they lie on one, else the straight move along the longer axis (the
    way is diagonal first, then straight)."""
    di = current // ny - back // ny
    dj = current % ny - back % ny
    if abs(di) > abs(dj):
        dj = 0
    elif abs(dj) > abs(di):
        di = 0
    return MOVE_ALONG[np.sign(di) + 1, np.sign(dj) + 1]


def jump_successors(current, graph, query, state, offers):
    """JPS successors of ``current``: the jump points its unpruned moves lead to.

    The moves tried depend on the move d by which ``current`` was entered: after a
    diagonal, d and its two straight parts; after a straight move, d, plus each side
    move (and the diagonal between it and d) whose side cell the cell behind ``current``
    cannot step to. The start and the irregular cells (``graph.marks``) try all eight
    moves.
    """
    moves, irregular, ready, offsets, ny = (
        graph.moves, graph.marks, graph.ready, graph.offsets, graph.ny
    )  # fmt: skip
    count = 0
    back = state.parent[current]
    if back == current or irregular[current]:
        for e in range(8):
            count = _offer_jumps(current, e, 7 - e, count, query, graph, offers)
            if count < 0:
                return count
        return count
    d = _arrival(current, back, ny)
    if d >= 4:
        tries = (d, _PARTS[d - 4, 0], _PARTS[d - 4, 1], -1, -1)
    else:
        behind = current - offsets[d]
        if not ready[behind]:
            return -(behind + 1)
        forced = np.full(4, -1)
        for k in range(2):
            side = _ACROSS[d, k]
            if _allows(moves, side, current) and not _allows(moves, side, behind):
                forced[2 * k] = side
                forced[2 * k + 1] = _DIAGONAL[d, side]
        tries = (d, forced[0], forced[1], forced[2], forced[3])
    for k in range(5):
        count = _offer_jumps(current, tries[k], 4 - k, count, query, graph, offers)
        if count < 0:
            return count
    return count


@numba.njit(cache=True)
def irregular_cells(graph, accepted, nx, rectangle):
    """Mark in ``graph.marks`` the cells of ``rectangle`` within ``_RULE_REACH`` moves of
    a move whose presence differs from the plain grid's (every move between accepted
    cells, no corner cutting), e.g. a move between two valid cell centres whose motion
    is invalid."""
    moves, ny = graph.moves, graph.ny
    i0, i1, j0, j1 = rectangle
    a0, a1 = max(0, i0 - _RULE_REACH), min(nx, i1 + _RULE_REACH)
    b0, b1 = max(0, j0 - _RULE_REACH), min(ny, j1 + _RULE_REACH)
    odd = np.zeros((a1 - a0, b1 - b0), dtype=np.bool_)
    for a in range(a0, a1):
        for b in range(b0, b1):
            n = a * ny + b
            if not accepted[n]:
                continue
            for d in range(8):
                plain = cells_allow(accepted, nx, ny, a, b, d, DIRECTIONS, NO_CORNER_CUTTING)
                if plain != ((moves[n] >> d) & 1 == 1):
                    odd[a - a0, b - b0] = True
    # Within _RULE_REACH along j, then along i: the square around each cell.
    along_j = np.zeros_like(odd)
    for a in range(a1 - a0):
        for b in range(b1 - b0):
            if odd[a, b]:
                along_j[a, max(0, b - _RULE_REACH) : b + _RULE_REACH + 1] = True
    for i in range(i0, i1):
        for j in range(j0, j1):
            near = False
            for a in range(max(a0, i - _RULE_REACH), min(a1, i + _RULE_REACH + 1)):
                near |= along_j[a - a0, j - b0]
            graph.marks[i * ny + j] = near


_IRREGULAR = MarksRule(irregular_cells, reach=_RULE_REACH)


@numba.njit(cache=True)
def cells_between(jump_points, ny):
    """The nodes of the single moves between consecutive jump points, diagonal moves
    first, then straight ones; both ends included."""
    total = 1
    for k in range(len(jump_points) - 1):
        a, b = jump_points[k], jump_points[k + 1]
        total += max(abs(b // ny - a // ny), abs(b % ny - a % ny))
    cells = np.empty(total, dtype=np.int64)
    cells[0] = jump_points[0]
    count = 1
    for k in range(len(jump_points) - 1):
        a, b = jump_points[k], jump_points[k + 1]
        di, dj = b // ny - a // ny, b % ny - a % ny
        for step in range(1, max(abs(di), abs(dj)) + 1):
            # Move ``step`` has gone min(step, |di|) cells along i, min(step, |dj|) along j.
            i = np.sign(di) * min(step, abs(di))
            j = np.sign(dj) * min(step, abs(dj))
            cells[count] = a + i * ny + j
            count += 1
    return cells


class JumpPointSearch(ModifiedAStar):
    """Jump Point Search (Harabor and Grastien, AAAI 2011) on ModifiedAStar's move rules.

    The graph is ModifiedAStar's: 8-connected, no corner cutting, costs r and r*sqrt(2),
    same ``robot_radius`` and heuristics. JPS runs A* over *jump points* only. From a
    node reached along a straight move it continues straight; reached along a diagonal,
    it continues diagonally and along the diagonal's two straight parts. A straight jump
    stops at a cell with a *forced neighbour*; without corner cutting that is a side
    cell (left or right) the cell behind cannot step to: the obstacle beside the cell
    behind makes the path through this cell the only shortest one to the side cell and
    to the diagonal beyond it, which are then tried too. Diagonal moves have no forced
    neighbours here (both side cells of a diagonal move are free, so every other cell
    next to it is reached at no greater cost around it). A diagonal jump looks along its
    two parts from each of its cells; where such a straight jump finds a jump point, it
    offers that point directly (the way there is diagonal first, then straight) and goes
    on, rather than stopping at the diagonal cell: Harabor and Grastien's pruning of
    intermediate jump points ("Improving Jump Point Search", ICAPS 2014). Jumps stop at
    the goal. These are the no-corner-cutting rules of that paper and of PathFinding.js's
    ``JPFMoveDiagonallyIfNoObstacles``.

    Why it is optimal on our graph: the rules prune a neighbour only where a path of no
    greater cost reaches it around the current cell, diagonal-first paths preferred
    among equals, so a diagonal-first shortest path survives whose turning points are
    all jump points (Harabor and Grastien 2011, Theorem 1). That argument needs the
    moves near the cell to be exactly the plain grid's (every move between accepted
    cells, no corner cutting). Our move rule also asks the motion between the centres to
    be valid, so a checker can drop a move between two accepted cells; cells within two
    moves of such an *irregular* move (``irregular_cells``) are searched like A* does,
    with all their moves and as jump points, so the argument holds everywhere. On
    occupancy grids and on the lab at 5 cm no move is irregular.

    The returned path is the jump points expanded into their single cell moves (each a
    move of the graph, so its motion was validated when the graph was built): the same
    kind of path ModifiedAStar returns, and ``stats.path_steps`` counts those moves.
    ``stats.expanded`` counts expanded jump points.
    """

    expansion_rule = search.expansion_rule(jump_successors)
    # Pruning needs every move to cost its length: path length only.
    weighs_cells = False

    def graph_rule(self) -> GraphRule:
        """ModifiedAStar's moves, with the irregular cells marked."""
        return GraphRule(NO_CORNER_CUTTING, self.robot_radius / self.resolution, _IRREGULAR)

    def solution_nodes(
        self, graph: SearchGraph, state: search.SearchState, goal: int
    ) -> np.ndarray:
        """The jump points' path as single cell moves."""
        jump_points = search.trace_path(state.arrays.parent, goal)
        return cells_between(jump_points, graph.spec.shape[1])
