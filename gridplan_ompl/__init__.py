"""gridplan_ompl: grid planners for OMPL with FCL validity and TOPP-RA trajectories."""

from typing import Any

from .collision import CollisionModel, FclValidityChecker
from .errors import GridplanInputError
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

# toppra imports matplotlib.pyplot: load the trajectory stage on first use, so planning
# scripts do not pay for it at import.
_TRAJECTORY_NAMES = {"Trajectory", "TrajectorySamples", "TrajectoryState", "time_parameterize"}


def __getattr__(name: str) -> Any:
    if name in _TRAJECTORY_NAMES:
        from . import trajectory

        return getattr(trajectory, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
