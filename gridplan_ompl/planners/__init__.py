"""The grid planners as OMPL planners, sharing one search loop: the paper's three, optimal
Jump Point Search and any-angle Theta*; the objectives they optimise; and the registry of
every planner by name (``registry.py``).

The names below load on first use, so that reading the registry (the command line's
``--help``) loads neither numpy nor OMPL.
"""

from typing import TYPE_CHECKING

from ..lazy import names_on_first_use

if TYPE_CHECKING:
    from .base import GridPlanner, SearchStats
    from .graph import SearchGraph
    from .grid_astar import GridAStar
    from .jump_astar import JumpAStar
    from .jump_point_search import JumpPointSearch
    from .modified_astar import ModifiedAStar
    from .objectives import ClearanceObjective
    from .theta_star import ThetaStar

__all__ = [
    "ClearanceObjective",
    "GridAStar",
    "GridPlanner",
    "JumpAStar",
    "JumpPointSearch",
    "ModifiedAStar",
    "SearchGraph",
    "SearchStats",
    "ThetaStar",
]

# Where each name lives.
_MODULES = {
    "ClearanceObjective": "objectives",
    "GridAStar": "grid_astar",
    "GridPlanner": "base",
    "JumpAStar": "jump_astar",
    "JumpPointSearch": "jump_point_search",
    "ModifiedAStar": "modified_astar",
    "SearchGraph": "graph",
    "SearchStats": "base",
    "ThetaStar": "theta_star",
}


__getattr__ = names_on_first_use(__name__, _MODULES)
