"""gridplan_ompl: grid planners for OMPL with FCL validity and TOPP-RA trajectories.

The names below load on first use: ``import gridplan_ompl`` (which the ``gridplan``
command does before anything else) costs nothing until one of them is asked for, so
``gridplan --help`` needs neither numpy nor OMPL.
"""

from typing import TYPE_CHECKING

from .errors import GridplanInputError
from .lazy import names_on_first_use

if TYPE_CHECKING:
    from .collision import CollisionModel, FclValidityChecker
    from .planners import (
        ClearanceObjective,
        GridAStar,
        GridPlanner,
        JumpAStar,
        JumpPointSearch,
        ModifiedAStar,
        SearchStats,
        ThetaStar,
    )
    from .problem import make_setup
    from .robot import Robot, load_robot
    from .trajectory import Trajectory, TrajectorySamples, TrajectoryState, time_parameterize
    from .world import MeshWorld, Scenario, World, load_scenarios, load_world

__all__ = [
    "ClearanceObjective",
    "CollisionModel",
    "FclValidityChecker",
    "GridAStar",
    "GridPlanner",
    "GridplanInputError",
    "JumpAStar",
    "JumpPointSearch",
    "MeshWorld",
    "ModifiedAStar",
    "Robot",
    "Scenario",
    "SearchStats",
    "ThetaStar",
    "Trajectory",
    "TrajectorySamples",
    "TrajectoryState",
    "World",
    "load_robot",
    "load_scenarios",
    "load_world",
    "make_setup",
    "time_parameterize",
]

# Where each name lives.
_MODULES = {
    "ClearanceObjective": "planners",
    "CollisionModel": "collision",
    "FclValidityChecker": "collision",
    "GridAStar": "planners",
    "GridPlanner": "planners",
    "JumpAStar": "planners",
    "JumpPointSearch": "planners",
    "ModifiedAStar": "planners",
    "SearchStats": "planners",
    "ThetaStar": "planners",
    "make_setup": "problem",
    "Robot": "robot",
    "load_robot": "robot",
    "Trajectory": "trajectory",
    "TrajectorySamples": "trajectory",
    "TrajectoryState": "trajectory",
    "time_parameterize": "trajectory",
    "MeshWorld": "world",
    "Scenario": "world",
    "World": "world",
    "load_scenarios": "world",
    "load_world": "world",
}


__getattr__ = names_on_first_use(__name__, _MODULES)
