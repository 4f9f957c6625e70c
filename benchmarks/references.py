"""The reference search the benchmarks measure ours against: tcod's C A* on a
``tcod.path.CustomGraph`` under the MovingAI rules, ModifiedAStar's: 8-connected, a
diagonal move costs sqrt(2) and needs both cells it passes free (no corner cutting).

tcod's costs are integers: a cardinal step costs ``CARDINAL``, a diagonal one
``DIAGONAL`` (sqrt(2) to 6 digits, so that paths whose lengths differ by more than about
1e-6 per step are ordered as the real lengths are; distances are int32, which holds
paths of some 15,000 steps).
"""

from __future__ import annotations

import numpy as np
import tcod

from gridplan_ompl.grid.directions import DIRECTIONS

CARDINAL, DIAGONAL = 100_000, 141_421


def shifted(mask: np.ndarray, di: int, dj: int) -> np.ndarray:
    """``mask`` of the cell at (i + di, j + dj) for every cell (False beyond the grid)."""
    out = np.zeros_like(mask)
    nx, ny = mask.shape
    out[max(-di, 0) : nx - max(di, 0), max(-dj, 0) : ny - max(dj, 0)] = mask[
        max(di, 0) : nx - max(-di, 0), max(dj, 0) : ny - max(-dj, 0)
    ]
    return out


def tcod_graph(free: np.ndarray) -> tcod.path.CustomGraph:
    """tcod's graph over ``free[i, j]`` (True where a path may go): a diagonal edge exists
    only from cells whose two orthogonal neighbours along it are free, and A* searches it
    with the octile heuristic."""
    graph = tcod.path.CustomGraph(free.shape)
    cost = free.astype(np.int8)  # the cost of entering a cell; 0 is blocked
    for di, dj in DIRECTIONS.tolist():
        if di and dj:
            corner_free = shifted(free, di, 0) & shifted(free, 0, dj)
            graph.add_edge((di, dj), DIAGONAL, cost=cost, condition=corner_free)
        else:
            graph.add_edge((di, dj), CARDINAL, cost=cost)
    graph.set_heuristic(cardinal=CARDINAL, diagonal=DIAGONAL)
    return graph


class TcodSearch:
    """Query after query on one tcod graph, through one ``Pathfinder`` cleared between
    queries (tcod resets its whole-grid distance and travel arrays at each clear)."""

    def __init__(self, graph: tcod.path.CustomGraph) -> None:
        self.finder = tcod.path.Pathfinder(graph)

    def path(self, start: tuple[int, int], goal: tuple[int, int]) -> np.ndarray:
        """(K, 2) cells from ``start`` to ``goal`` (both ends included); the goal alone
        where it is unreachable."""
        self.finder.clear()
        self.finder.add_root(start)
        return self.finder.path_to(goal)


def cell_path_length(cells: np.ndarray) -> float:
    """Length of the polyline through the centres of ``cells`` ((K, 2), unit cells)."""
    return float(np.hypot(*np.diff(np.asarray(cells, dtype=float), axis=0).T).sum())
