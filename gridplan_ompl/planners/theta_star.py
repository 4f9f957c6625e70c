"""ThetaStar: any-angle Theta* and Lazy Theta* on ModifiedAStar's graph."""

from __future__ import annotations

import math

import numba
import numpy as np
from ompl import base as ob
from ompl import util as ou

from ..batch_validity import motions_valid
from ..grid.directions import MOVE_ALONG
from . import search
from .graph import NotReady, SearchGraph
from .modified_astar import ModifiedAStar

# What line_of_sight returns for a segment over a node that is not ready: -(m + 1) for
# node m, below these two.
_BLOCKED, _SEEN = 0, 1


@numba.njit(inline="always")
def _next_crossing(ki, kj, ni, nj):
    """Which cell border the line from a cell centre to another ``ni`` cells away along i
    and ``nj`` along j crosses next, having crossed ``ki`` and ``kj``: 0 one along i,
    1 one along j, 2 both at once (the line goes through a cell corner). Border k along
    i is crossed at (k + 1/2) / ni of the way; compared in integers, so exactly."""
    if ki == ni:
        return 1
    if kj == nj:
        return 0
    along_i, along_j = (2 * ki + 1) * nj, (2 * kj + 1) * ni
    if along_i < along_j:
        return 0
    if along_j < along_i:
        return 1
    return 2


@numba.njit(inline="always")
def _crossing_moves(a, b, ny):
    """(steps along i, along j, move along i, move along j, diagonal move) of the line
    from cell a to cell b."""
    di, dj = b // ny - a // ny, b % ny - a % ny
    si, sj = np.sign(di) + 1, np.sign(dj) + 1
    return abs(di), abs(dj), MOVE_ALONG[si, 1], MOVE_ALONG[1, sj], MOVE_ALONG[si, sj]


@numba.njit(inline="always")
def line_of_sight(a, b, graph):
    """Whether the segment between the centres of cells a and b stays on a chain of
    allowed moves (_SEEN or _BLOCKED), or -(m + 1) where it must read node m, which is
    not ready: walking the cells the segment passes through in order, each step to the
    next cell (across an edge, or diagonally where the segment goes through a corner)
    must be an allowed move."""
    moves, ready, offsets = graph.moves, graph.ready, graph.offsets
    ni, nj, move_i, move_j, move_ij = _crossing_moves(a, b, graph.ny)
    ki = kj = 0
    node = a
    while ki < ni or kj < nj:
        if not ready[node]:
            return -(node + 1)
        crossing = _next_crossing(ki, kj, ni, nj)
        move = move_i if crossing == 0 else move_j if crossing == 1 else move_ij
        if not (moves[node] >> move) & 1:
            return _BLOCKED
        node += offsets[move]
        ki += crossing != 1
        kj += crossing != 0
    return _SEEN


@numba.njit(cache=True)
def sight_line_cells(a, b, ny, offsets):
    """The cells ``line_of_sight`` walks from a to b, both included."""
    ni, nj, move_i, move_j, move_ij = _crossing_moves(a, b, ny)
    cells = np.empty(ni + nj + 1, dtype=np.int64)
    cells[0] = a
    count = 1
    ki = kj = 0
    while ki < ni or kj < nj:
        crossing = _next_crossing(ki, kj, ni, nj)
        move = move_i if crossing == 0 else move_j if crossing == 1 else move_ij
        cells[count] = cells[count - 1] + offsets[move]
        count += 1
        ki += crossing != 1
        kj += crossing != 0
    return cells[:count]


@numba.njit(inline="always")
def _distance(a, b, ny):
    di, dj = b // ny - a // ny, b % ny - a % ny
    return math.sqrt(di * di + dj * dj)


@numba.njit(cache=True)
def set_vertex(node, graph, state):
    """Lazy Theta*'s check of an expanded node: if it cannot see its parent, its parent
    becomes the expanded neighbour it is reached from most cheaply by one move. Returns
    0, or -(m + 1) where the check must read node m, which is not ready (nothing is
    changed then)."""
    g, parent, expanded = state.g, state.parent, state.closed
    moves, offsets, costs = graph.moves, graph.offsets, graph.costs
    back = parent[node]
    if back == node:
        return 0
    sight = line_of_sight(back, node, graph)
    if sight < 0:
        return sight
    if sight == _SEEN:
        return 0
    best, best_cost = -1, np.inf
    for d in range(8):
        if (moves[node] >> d) & 1:
            neighbour = node + offsets[d]
            if expanded[neighbour] and g[neighbour] + costs[d] < best_cost:
                best, best_cost = neighbour, g[neighbour] + costs[d]
    # Some expanded neighbour offered this node, so there is one.
    parent[node] = best
    g[node] = best_cost
    return 0


def lazy_theta_successors(current, graph, query, state, offers):
    """Lazy Theta* (Nash, Koenig and Tovey 2010): check that ``current`` sees its parent
    (else re-parent it, ``set_vertex``), then offer each neighbour not yet expanded
    through ``current``'s parent, assuming the line of sight."""
    checked = set_vertex(current, graph, state)
    if checked < 0:
        return checked
    via = state.parent[current]
    count = 0
    for d in range(8):
        if (graph.moves[current] >> d) & 1:
            neighbour = current + graph.offsets[d]
            if not state.closed[neighbour]:
                offers.node[count] = neighbour
                offers.via[count] = via
                offers.cost[count] = _distance(via, neighbour, graph.ny)
                count += 1
    return count


def theta_successors(current, graph, query, state, offers):
    """Theta* (Nash, Daniel, Koenig and Felner 2007): offer each neighbour not yet
    expanded through ``current``'s parent where it sees the neighbour, else through
    ``current``."""
    back = state.parent[current]
    count = 0
    for d in range(8):
        if (graph.moves[current] >> d) & 1:
            neighbour = current + graph.offsets[d]
            if state.closed[neighbour]:
                continue
            sight = _BLOCKED
            if back != current:
                sight = line_of_sight(back, neighbour, graph)
                if sight < 0:
                    return sight
            offers.node[count] = neighbour
            if sight == _SEEN:
                offers.via[count] = back
                offers.cost[count] = _distance(back, neighbour, graph.ny)
            else:
                offers.via[count] = current
                offers.cost[count] = graph.costs[d]
            count += 1
    return count


_LAZY_RULE = search.expansion_rule(lazy_theta_successors)
_RULE = search.expansion_rule(theta_successors)


class ThetaStar(ModifiedAStar):
    """Any-angle Theta* on ModifiedAStar's move rules: a node's parent may be any node it
    sees, not only a neighbour, so paths run straight across open space.

    ``lazy=True`` (default) is Lazy Theta* (Nash, Koenig and Tovey, AAAI 2010): a
    neighbour is offered through the current node's parent assuming it sees it, and the
    line of sight is checked once, when the neighbour is expanded (``set_vertex``);
    ``lazy=False`` is Theta* (Nash et al., AAAI 2007), which checks it for every offer.
    Both rules are in this file.

    Line of sight on the validity grid, conservatively: the segment between two cell
    centres must pass only through accepted cells, walking them in order by allowed
    moves (``line_of_sight``): a step across a cell edge must be an allowed orthogonal
    move, and where the segment goes exactly through a cell corner it touches all four
    cells there, so the step must be an allowed diagonal move (which, without corner
    cutting, needs both side cells accepted). So every cell the robot's centre line
    crosses is accepted, and a chain of the graph's own moves (each a motion validated
    when the graph was built) joins the segment's ends through exactly those cells.
    For a checker that accepts every point of an accepted cell (an occupancy grid) that
    makes the segment a valid motion; in general it does not: a checker may reject a
    state away from the cell centres (the FCL checker, near an obstacle within a cell of
    the line). So each segment of the final path is checked as ``si.checkMotion`` checks
    it (``batch_validity.motions_valid``); one that fails is replaced by pieces along
    that chain of cells, split in halves until each piece passes (single moves of the
    chain always do), and ``repaired_segments`` counts such segments. Every returned
    path therefore passes ``PathGeometric.check()``.

    Length: short of a repair, Theta* never returns a path longer than ModifiedAStar's
    optimum (each node is offered at no more than through its neighbour, and the
    heuristics are consistent on the grid graph: the A* argument); Lazy Theta* can,
    rarely and by little (re-parenting raises a node's g after it was chosen on the
    lower value: at most 1.5 % longer on 4,333 random grids). The default heuristic is
    Euclidean, which never overestimates an any-angle path (octile does).
    ``stats.path_steps`` counts segments, ``stats.grid_cost`` 10 per cell of each
    segment's length.
    """

    # Segments at any angle cross cells by any length: path length only.
    weighs_cells = False

    def __init__(
        self,
        si: ob.SpaceInformation,
        resolution: float = 0.05,
        lazy: bool = True,
        robot_radius: float = 0.0,
        heuristic: str = "euclidean",
    ) -> None:
        super().__init__(si, resolution=resolution, robot_radius=robot_radius, heuristic=heuristic)
        self.lazy = lazy
        self.expansion_rule = _LAZY_RULE if lazy else _RULE
        self.repaired_segments = 0

    def clear(self) -> None:
        """GridPlanner.clear, and ``repaired_segments`` back to 0."""
        super().clear()
        self.repaired_segments = 0

    def solution_nodes(
        self, graph: SearchGraph, state: search.SearchState, goal: int
    ) -> np.ndarray:
        """The parents' chain from the goal, its segments checked as ``checkMotion`` does
        (``batch_validity.motions_valid``: the same answers, batched where the checker
        offers it).

        The search stops when it takes the goal from the open list, before the rule
        runs on it: Lazy Theta* checks the goal's parent here."""
        if self.lazy:
            checked = set_vertex(goal, graph.arrays, state.arrays)
            if checked < 0:
                raise NotReady(-checked - 1)
        nodes = search.trace_path(state.arrays.parent, goal)
        si = self.getSpaceInformation()
        centres = graph.spec.node_centres(nodes)
        valid = motions_valid(si, centres[:-1], centres[1:])
        self.repaired_segments = int((~valid).sum())
        pieces = [nodes[:1]]
        ny = graph.spec.shape[1]
        for k in range(len(nodes) - 1):
            if valid[k]:
                pieces.append(nodes[k + 1 : k + 2])
            else:
                cells = sight_line_cells(nodes[k], nodes[k + 1], ny, graph.arrays.offsets)
                pieces.append(_valid_pieces(si, graph, cells))
        if self.repaired_segments:
            ou.OMPL_DEBUG(
                f"{self.getName()}: {self.repaired_segments} segment(s) failed checkMotion "
                "and were split along their cells"
            )
        return np.concatenate(pieces)


def _valid_pieces(si: ob.SpaceInformation, graph: SearchGraph, cells: np.ndarray) -> np.ndarray:
    """The cells after the first of ``cells`` (a chain of allowed moves) that a path keeps
    so that each piece between two kept cells passes ``checkMotion``: a piece that fails
    is split in halves."""
    centres = graph.spec.node_centres(cells)
    keep = []
    pieces = [(0, len(cells) - 1)]
    while pieces:
        first, last = pieces.pop()
        if last - first > 1 and not motions_valid(si, centres[first], centres[last])[0]:
            middle = (first + last) // 2
            pieces += [(middle, last), (first, middle)]
            continue
        keep.append(last)
    return cells[keep]
