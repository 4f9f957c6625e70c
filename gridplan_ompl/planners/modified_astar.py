"""ModifiedAStar: the paper's modified A*: robot footprint, no unsafe diagonal moves."""

from __future__ import annotations

from ompl import base as ob

from ..checks import non_negative_number
from ..grid.moves import NO_CORNER_CUTTING
from . import search
from .base import GridPlanner
from .graph import GraphRule


class ModifiedAStar(GridPlanner):
    """Modified A* (paper Sec. II-B and III-C-2).

    Reading of the paper's two successor criteria and its robot-size parameter:

    - the successor is never the parent: the search keeps a closed list and never
      reopens a closed node (the heuristics used are consistent), so a parent, which is
      closed before its children are generated, is never offered again;
    - the successor contains no obstacle, and "the next two adjacent nodes" of a
      diagonal move are tested with it: a diagonal move needs both orthogonal neighbour
      cells it passes to be free (no corner cutting, the MovingAI rule);
    - robot size: a cell is free only if every cell whose centre lies within
      ``robot_radius`` of its centre is a valid state (cells beyond the grid count as
      blocked). The default 0 fits a validity checker that already models the robot,
      as the FCL checker does; use the robot radius with a point-robot checker.

    Moves also need the straight motion between the cell centres to be valid. Costs are
    r and r*sqrt(2). ``heuristic="paper"`` is Eq. 4 (Euclidean); the default is octile.
    Ties on f go to the least h, then the most recently generated node.
    """

    paper_heuristic = "euclidean"
    # The successors are GridAStar's single steps: only the move rule differs.
    expansion_rule = search.SINGLE_STEPS

    def __init__(
        self,
        si: ob.SpaceInformation,
        resolution: float = 0.05,
        robot_radius: float = 0.0,
        heuristic: str = "octile",
        weight: float = 1.0,
    ) -> None:
        super().__init__(si, resolution=resolution, heuristic=heuristic, weight=weight)
        self.robot_radius = non_negative_number(robot_radius, "robot_radius (m)")

    def graph_rule(self) -> GraphRule:
        """Valid moves between cells whose robot footprint is valid, no corner cutting."""
        return GraphRule(NO_CORNER_CUTTING, self.robot_radius / self.resolution)
