"""JumpPointSearch: optimal Jump Point Search on ModifiedAStar's graph (no corner cutting)."""

from __future__ import annotations

import numba
import numpy as np

from ..grid.moves import forbid_corner_cutting, moves_between
from . import search
from .base import SearchGraph
from .modified_astar import ModifiedAStar

# Moves are indexed as in grid.directions: E, N, W, S, then NE, NW, SW, SE.
# The two straight moves at right angles to straight move d.
_ACROSS = np.array([(1, 3), (2, 0), (3, 1), (0, 2)], dtype=np.int64)
# The diagonal move made of straight moves a and b: _DIAGONAL[a, b] (-1 if they are not
# at right angles); the straight moves a diagonal d is made of: _PARTS[d - 4].
_DIAGONAL = np.array([[-1, 4, -1, 7], [4, -1, 5, -1], [-1, 5, -1, 6], [7, -1, 6, -1]])
_PARTS = np.array([(0, 1), (2, 1), (2, 3), (0, 3)], dtype=np.int64)
# The move along (sign di + 1, sign dj + 1).
_MOVE_ALONG = np.array([[6, 2, 5], [3, -1, 1], [7, 0, 4]], dtype=np.int64)

# What a jump that runs into a blocked move returns instead of a node.
_NO_JUMP = -1

# Cells this close (in moves) to an irregular move are searched without pruning: every
# path the pruning rule compares at a cell runs within two cells of it.
_RULE_REACH = 2


def _jump_straight(node, d, goal, move_ok, irregular, offsets):
    """(jump point, steps) of the straight jump along move d that has just entered
    ``node``, or (_NO_JUMP, steps) where it runs into a blocked move."""
    steps = 1
    across_a, across_b = _ACROSS[d, 0], _ACROSS[d, 1]
    while True:
        if node == goal or irregular[node]:
            return node, steps
        behind = node - offsets[d]
        # A side cell is a forced neighbour when the cell behind us cannot step to it.
        if move_ok[across_a, node] and not move_ok[across_a, behind]:
            return node, steps
        if move_ok[across_b, node] and not move_ok[across_b, behind]:
            return node, steps
        if not move_ok[d, node]:
            return _NO_JUMP, steps
        node += offsets[d]
        steps += 1


# Compiled by a call, not a decorator, so that mutmut mutates it (see compilation.py).
_jump_straight = numba.njit(inline="always")(_jump_straight)


def _offer(node, via, cost, count, out):
    out_node, out_via, out_cost = out
    out_node[count] = node
    out_via[count] = via
    out_cost[count] = cost
    return count + 1


_offer = numba.njit(inline="always")(_offer)


def _offer_jumps(current, e, later, count, goal, move_ok, irregular, offsets, costs, out):
    """Offer the jump points move e from ``current`` leads to; the new offer count.

    A straight move leads to at most one. A diagonal scan offers, from each diagonal
    cell whose straight jumps along the diagonal's parts find jump points, those jump
    points themselves (reached diagonal first, then straight), and goes on: the diagonal
    cell would only lead to them and to the rest of the diagonal (Harabor and Grastien's
    pruning of intermediate jump points). When the offer buffer could not also hold one
    offer for each of the ``later`` moves still to try, the diagonal cell is offered
    instead and the scan ends there.
    """
    if e < 0 or not move_ok[e, current]:
        return count
    node = current + offsets[e]
    if e < 4:
        node, steps = _jump_straight(node, e, goal, move_ok, irregular, offsets)
        if node == _NO_JUMP:
            return count
        return _offer(node, current, steps * costs[e], count, out)
    part_a, part_b = _PARTS[e - 4, 0], _PARTS[e - 4, 1]
    steps = 1
    while True:
        diagonal_cost = steps * costs[e]
        if node == goal or irregular[node]:
            return _offer(node, current, diagonal_cost, count, out)
        end_a, steps_a = _NO_JUMP, 0
        if move_ok[part_a, node]:
            ahead = node + offsets[part_a]
            end_a, steps_a = _jump_straight(ahead, part_a, goal, move_ok, irregular, offsets)
        end_b, steps_b = _NO_JUMP, 0
        if move_ok[part_b, node]:
            ahead = node + offsets[part_b]
            end_b, steps_b = _jump_straight(ahead, part_b, goal, move_ok, irregular, offsets)
        # int(): in a pure-Python run numpy's bool + bool is a logical or.
        found = int(end_a != _NO_JUMP) + int(end_b != _NO_JUMP)
        if found > 0 and count + found + 1 + later > search.MAX_OFFERS:
            return _offer(node, current, diagonal_cost, count, out)
        if end_a != _NO_JUMP:
            count = _offer(end_a, current, diagonal_cost + steps_a * costs[part_a], count, out)
        if end_b != _NO_JUMP:
            count = _offer(end_b, current, diagonal_cost + steps_b * costs[part_b], count, out)
        if not move_ok[e, node]:
            return count
        node += offsets[e]
        steps += 1


_offer_jumps = numba.njit(inline="always")(_offer_jumps)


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
    return _MOVE_ALONG[np.sign(di) + 1, np.sign(dj) + 1]


_arrival = numba.njit(inline="always")(_arrival)


def jump_successors(
    current, goal, ny, g, parent, move_ok, marks, offsets, costs, out_node, out_via, out_cost
):
    """JPS successors of ``current``: the jump points its unpruned moves lead to.

    The moves tried depend on the move d by which ``current`` was entered: after a
    diagonal, d and its two straight parts; after a straight move, d, plus each side
    move (and the diagonal between it and d) whose side cell the cell behind ``current``
    cannot step to. The start and the irregular cells (``marks``) try all eight moves.
    """
    out = (out_node, out_via, out_cost)
    count = 0
    back = parent[current]
    if back == current or marks[current]:
        for e in range(8):
            count = _offer_jumps(
                current, e, 7 - e, count, goal, move_ok, marks, offsets, costs, out
            )
        return count
    d = _arrival(current, back, ny)
    if d >= 4:
        tries = (d, _PARTS[d - 4, 0], _PARTS[d - 4, 1], -1, -1)
    else:
        behind = current - offsets[d]
        forced = np.full(4, -1)
        for k in range(2):
            side = _ACROSS[d, k]
            if move_ok[side, current] and not move_ok[side, behind]:
                forced[2 * k] = side
                forced[2 * k + 1] = _DIAGONAL[d, side]
        tries = (d, forced[0], forced[1], forced[2], forced[3])
    for k in range(5):
        count = _offer_jumps(
            current, tries[k], 4 - k, count, goal, move_ok, marks, offsets, costs, out
        )
    return count


def irregular_cells(accepted: np.ndarray, move_ok: np.ndarray) -> np.ndarray:
    """(nx, ny) bool: cells within ``_RULE_REACH`` moves of a move whose presence differs
    from the plain grid's (every move between accepted cells, no corner cutting), e.g. a
    move between two valid cell centres whose motion is invalid."""
    from scipy import ndimage  # here, not at import: it adds 0.1 s to every process

    plain = forbid_corner_cutting(moves_between(accepted, np.ones_like(move_ok)), accepted)
    odd = (plain != move_ok).any(axis=0)
    reach = np.ones((2 * _RULE_REACH + 1,) * 2, dtype=bool)
    return ndimage.binary_dilation(odd, structure=reach)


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


cells_between = numba.njit(cache=True)(cells_between)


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
    _irregular: tuple[SearchGraph, np.ndarray] | None = None

    def query_marks(self, graph: SearchGraph, start: int, goal: int) -> np.ndarray:
        """The irregular cells of the graph, flattened (the same for every query)."""
        if self._irregular is None or self._irregular[0] is not graph:
            move_ok = graph.move_ok.reshape(8, *graph.spec.shape)
            self._irregular = (graph, irregular_cells(graph.accepted, move_ok).reshape(-1))
        return self._irregular[1]

    def solution_nodes(
        self, graph: SearchGraph, state: search.SearchState, goal: int
    ) -> np.ndarray:
        """The jump points' path as single cell moves."""
        return cells_between(search.trace_path(state.parent, goal), graph.spec.shape[1])
