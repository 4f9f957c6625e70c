"""The grid planners as OMPL planners, sharing one search loop: the paper's three, optimal
Jump Point Search and any-angle Theta*."""

from .base import GridPlanner, SearchGraph, SearchStats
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
