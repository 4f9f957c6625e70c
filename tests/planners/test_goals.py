"""The problem definition's goal, as the grid planners read it: GoalState thresholds,
GoalStates and GoalRegions."""

from __future__ import annotations

import pytest
from ompl import base as ob

from gridplan_ompl import (
    ModifiedAStar,
)

from .occupancy_maps import RESOLUTION, centre, open_setup, set_ends

EXACT = ob.PlannerStatus.EXACT_SOLUTION


def test_a_goal_states_threshold_ends_the_search_at_the_first_cell_within_it():
    ss = open_setup()
    si = ss.getSpaceInformation()
    set_ends(ss, (2, 2), (28, 2))
    ss.setPlanner(ModifiedAStar(si, resolution=RESOLUTION))
    assert ss.solve(5.0).getStatus() == EXACT
    exact = ss.getSolutionPath().length()
    goal = ob.GoalState(si)
    target = si.allocState()
    target[0], target[1] = centre((28, 2))
    goal.setState(target)
    goal.setThreshold(0.8)
    ss.setGoal(goal)
    ss.clear()
    assert ss.solve(5.0).getStatus() == EXACT
    path = ss.getSolutionPath()
    last = path.getState(path.getStateCount() - 1)
    # Round the wall's end and down to within 0.8 m of the goal: shorter, and ending at a
    # cell centre that satisfies the goal rather than at the goal state.
    assert goal.isSatisfied(last) and si.distance(last, target) > 0.5
    assert path.length() < exact - 0.5


@pytest.mark.parametrize("order", [(0, 1), (1, 0)])
def test_goal_states_end_at_the_cheapest_whatever_their_order(order):
    ss = open_setup()
    si = ss.getSpaceInformation()
    set_ends(ss, (2, 2), (28, 2))
    goals = ob.GoalStates(si)
    near, far = si.allocState(), si.allocState()
    (near[0], near[1]), (far[0], far[1]) = centre((10, 18)), centre((28, 2))
    for k in order:
        goals.addState((near, far)[k])
    ss.setGoal(goals)
    planner = ModifiedAStar(si, resolution=RESOLUTION)
    ss.setPlanner(planner)
    assert ss.solve(5.0).getStatus() == EXACT
    path = ss.getSolutionPath()
    last = path.getState(path.getStateCount() - 1)
    assert (last[0], last[1]) == centre((10, 18))


class RightOfTheWall(ob.GoalRegion):
    """The part of the room beyond x = 2.6 m, with OMPL's distanceGoal."""

    def distanceGoal(self, state: ob.State) -> float:
        return max(0.0, 2.6 - state[0])


def test_a_goal_region_ends_at_the_nearest_cell_that_satisfies_it():
    ss = open_setup()
    si = ss.getSpaceInformation()
    set_ends(ss, (2, 2), (28, 2))
    region = RightOfTheWall(si)
    region.setThreshold(1e-9)
    ss.setGoal(region)
    planner = ModifiedAStar(si, resolution=RESOLUTION)
    ss.setPlanner(planner)
    assert ss.solve(5.0).getStatus() == EXACT
    path = ss.getSolutionPath()
    last = path.getState(path.getStateCount() - 1)
    assert region.isSatisfied(last) and last[0] == pytest.approx(2.65)
    # No heuristic guides a region's search: every cell nearer than the region is expanded.
    assert planner.stats.expanded > 200
