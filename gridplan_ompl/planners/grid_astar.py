"""GridAStar: the paper's traditional A* on an 8-connected grid."""

from __future__ import annotations

from ompl import base as ob

from ..grid.moves import ANY_MOVE
from . import search
from .base import GridPlanner
from .graph import GraphRule


class GridAStar(GridPlanner):
    """Traditional A* (paper Sec. II-A, Algorithm 1; Sec. III-C-1).

    Reading of the paper: 8-connected grid, step costs r and r*sqrt(2), a closed list, and
    a parent update whenever a cheaper route to an open node appears. A move (orthogonal
    or diagonal) is allowed when both cell centres are valid states and the straight
    motion between them is valid; nothing else is asked, so a diagonal move may squeeze
    between two diagonally touching obstacles: the classic behaviour the paper
    criticises. The robot's size enters only through the validity checker.

    ``heuristic="paper"`` is Eq. 2, h = (l_h + l_v) / 2 (half the Manhattan distance,
    admissible but weak); the default ``"octile"`` is the tightest admissible heuristic
    on this graph. Ties on f go to the least h, then the most recently generated node.
    """

    paper_heuristic = "half_manhattan"
    expansion_rule = search.SINGLE_STEPS  # every allowed single move

    def __init__(
        self,
        si: ob.SpaceInformation,
        resolution: float = 0.05,
        heuristic: str = "octile",
        weight: float = 1.0,
    ) -> None:
        super().__init__(si, resolution=resolution, heuristic=heuristic, weight=weight)

    def graph_rule(self) -> GraphRule:
        """Every valid move between two valid cells."""
        return GraphRule(moves=ANY_MOVE, footprint_cells=0.0)
