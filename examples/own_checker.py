"""A plain OMPL script with a validity checker of your own, and one of our planners.

Nothing here is ours but the planner: the space, the checker (a Python function, as
OMPL's own demos write them) and SimpleSetup are OMPL's. The planner asks the checker
only about the cells its search reaches, and a second planner on the same setup reuses
its answers.

Run: ``python examples/own_checker.py``
"""

from __future__ import annotations

import math

from ompl import base as ob
from ompl import geometric as og

from gridplan_ompl import JumpAStar, ThetaStar

# Two round pillars in a 10 m x 6 m room.
PILLARS = [(4.0, 2.5, 1.2), (7.0, 4.0, 1.0)]


# --8<-- [start:main]
def main() -> None:
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, 0.0)
    bounds.setHigh(0, 10.0)
    bounds.setLow(1, 0.0)
    bounds.setHigh(1, 6.0)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    calls = 0

    def is_valid(state: ob.State) -> bool:
        nonlocal calls
        calls += 1
        return all(math.hypot(state[0] - x, state[1] - y) > r for x, y, r in PILLARS)

    ss.setStateValidityChecker(is_valid)
    si = ss.getSpaceInformation()
    start, goal = si.allocState(), si.allocState()
    start[0], start[1], goal[0], goal[1] = 0.5, 0.5, 9.5, 5.5
    ss.setStartAndGoalStates(start, goal)

    for planner in (JumpAStar(si, resolution=0.1), ThetaStar(si, resolution=0.1)):
        ss.clear()
        ss.setPlanner(planner)
        before = calls
        status = ss.solve(1.0)
        path = ss.getSolutionPath()
        print(
            f"{planner.getName()}: {status}, {path.length():.3f} m in {path.getStateCount()} "
            f"states; {planner.stats.expanded} nodes expanded, {calls - before} checker calls"
        )


# --8<-- [end:main]

if __name__ == "__main__":
    main()
