"""Objectives and goals the grid planners plan for, in a plain OMPL SimpleSetup on a ROS map
(Nav2's depot map, vendored in tests/data/ros-maps/depot/).

1. ClearanceObjective (Nav2's inflation cost): the path keeps away from obstacles, at
   some length; a weighted sum with path length through MultiOptimizationObjective.
2. A weighted search (``weight``: at most that many times the optimal cost).
3. A goal with a threshold, GoalStates (the cheapest of several goals) and a GoalRegion
   written in Python.

Run: ``python examples/objectives_and_goals.py``
"""

from __future__ import annotations

import math
from pathlib import Path

from ompl import base as ob

from gridplan_ompl import ClearanceObjective, ModifiedAStar, make_setup

DEPOT = Path(__file__).resolve().parent.parent / "tests/data/ros-maps/depot/depot.yaml"


# --8<-- [start:region]
class NearPoint(ob.GoalRegion):
    """Any state within ``radius`` of a point: OMPL asks ``distanceGoal``."""

    def __init__(self, si: ob.SpaceInformation, x: float, y: float, radius: float) -> None:
        super().__init__(si)
        self.x, self.y = x, y
        self.setThreshold(radius)

    def distanceGoal(self, state: ob.State) -> float:
        return math.hypot(state[0] - self.x, state[1] - self.y)


# --8<-- [end:region]


def solve(ss, planner) -> str:
    """Solve once and say what the path cost, under the setup's objective."""
    ss.clear()
    ss.setPlanner(planner)
    status = ss.solve(30.0)
    if not ss.haveExactSolutionPath():
        return f"{status}"
    path = ss.getSolutionPath()
    return (
        f"{status}, length {path.length():.3f} m, cost {planner.stats.cost:.3f}, "
        f"{planner.stats.expanded} nodes expanded"
    )


def main() -> None:
    # --8<-- [start:objective]
    ss = make_setup(start=(2.0, 8.0), goal=(22.2, 4.4), world=DEPOT)  # the TurtleBot2's disk
    si, pdef = ss.getSpaceInformation(), ss.getProblemDefinition()
    print("path length:      ", solve(ss, ModifiedAStar(si)))

    # Nav2's defaults (0.55 m, 10/m, multiplier 2), integrated along each motion at the
    # grid's diagonal move: the grid planner optimises it exactly.
    clearance = ClearanceObjective(si, integration_step=math.sqrt(2) * 0.05)
    pdef.setOptimizationObjective(clearance)
    print("clearance:        ", solve(ss, ModifiedAStar(si)))

    both = ob.MultiOptimizationObjective(si)  # a weighted sum of the two
    both.addObjective(ob.PathLengthOptimizationObjective(si), 1.0)
    both.addObjective(clearance, 0.5)
    pdef.setOptimizationObjective(both)
    print("length + clearance:", solve(ss, ModifiedAStar(si)))
    # --8<-- [end:objective]

    # --8<-- [start:weight]
    pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    print("weight 2:         ", solve(ss, ModifiedAStar(si, weight=2.0)))
    # --8<-- [end:weight]

    # --8<-- [start:goals]
    goal = ob.GoalState(si)
    goal.setState(pdef.getGoal().getState())
    goal.setThreshold(0.5)  # any cell whose centre is nearer than 0.5 m
    pdef.setGoal(goal)
    print("threshold 0.5 m:  ", solve(ss, ModifiedAStar(si)))

    goals = ob.GoalStates(si)  # the search ends at the cheapest
    for x, y in ((28.0, 13.0), (12.0, 6.0)):
        state = si.allocState()
        state[0], state[1] = x, y
        goals.addState(state)
    pdef.setGoal(goals)
    print("two goal states:  ", solve(ss, ModifiedAStar(si)))

    pdef.setGoal(NearPoint(si, 12.0, 6.0, 1.0))
    print("goal region:      ", solve(ss, ModifiedAStar(si)))
    # --8<-- [end:goals]


if __name__ == "__main__":
    main()
