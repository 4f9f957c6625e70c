"""Helpers for the objective and goal tests: SimpleSetups on occupancy maps of 10 cm cells
with the exact disk checker, and the centres of their cells."""

from __future__ import annotations

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from gridplan_ompl.collision import OccupancyDiskModel, OccupancyGrid, OccupancyValidityChecker

RESOLUTION = 0.1


def map_setup(blocked: np.ndarray, radius: float = 0.14) -> og.SimpleSetup:
    """SimpleSetup on an occupancy map of 10 cm cells with the exact disk checker."""
    grid = OccupancyGrid(blocked, (0.0, 0.0), RESOLUTION)
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    for axis, cells in enumerate(blocked.shape):
        bounds.setLow(axis, 0.0)
        bounds.setHigh(axis, cells * RESOLUTION)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    ss.setStateValidityChecker(OccupancyValidityChecker(si, OccupancyDiskModel(grid, radius)))
    si.setStateValidityCheckingResolution(0.02 / space.getMaximumExtent())
    si.setup()
    return ss


def centre(cell) -> tuple[float, float]:
    return ((cell[0] + 0.5) * RESOLUTION, (cell[1] + 0.5) * RESOLUTION)


def set_ends(ss: og.SimpleSetup, start, goal) -> None:
    si = ss.getSpaceInformation()
    a, b = si.allocState(), si.allocState()
    (a[0], a[1]), (b[0], b[1]) = centre(start), centre(goal)
    ss.setStartAndGoalStates(a, b)


def open_setup() -> og.SimpleSetup:
    blocked = np.zeros((30, 20), dtype=bool)
    blocked[15, 0:16] = True
    return map_setup(blocked, radius=0.05)
