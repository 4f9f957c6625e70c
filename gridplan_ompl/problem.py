"""One call from a world, a robot and a query to a ready ``og.SimpleSetup``."""

from __future__ import annotations

from pathlib import Path

from ompl import base as ob
from ompl import geometric as og

from . import checks
from .checks import Point
from .errors import GridplanInputError
from .robot import Robot, load_robot
from .world import Scenario, World, load_scenarios, load_world, scenarios_beside

# checkMotion steps at most this far between validity checks.
MOTION_CHECK_STEP = 0.01


def make_setup(
    start: Point | None = None,
    goal: Point | None = None,
    scenario: str | Scenario | None = None,
    world: World | str | Path | None = None,
    robot: Robot | str | Path | None = None,
    safety_margin: float = 0.0,
) -> og.SimpleSetup:
    """A SimpleSetup on the world's floor: 2D RealVectorStateSpace, the world's validity
    checker for the robot, query set.

    ``world`` is a World or a world file (default: the shipped lab). ``scenario`` names an
    entry of the scenario file (``scenarios.yaml`` beside the world file; default the
    shipped lab's); explicit ``start``/``goal`` override its points.
    Out-of-bounds or non-finite points raise GridplanInputError; a start or goal in
    collision is left to the planner, which reports INVALID_START / INVALID_GOAL.
    """
    world = load_world(world) if world is None or isinstance(world, str | Path) else world
    robot = robot if isinstance(robot, Robot) else load_robot(robot)
    if scenario is not None:
        query = scenario if isinstance(scenario, Scenario) else _named_scenario(world, scenario)
        start = query.start if start is None else start
        goal = query.goal if goal is None else goal
    if start is None or goal is None:
        raise GridplanInputError("make_setup needs a start and a goal (or a scenario name)")

    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    for axis in range(2):
        bounds.setLow(axis, world.bounds[0][axis])
        bounds.setHigh(axis, world.bounds[1][axis])
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    ss.setStateValidityChecker(world.validity_checker(si, robot, safety_margin))
    si.setStateValidityCheckingResolution(MOTION_CHECK_STEP / space.getMaximumExtent())
    # SimpleSetup copies the states; Python owns (and frees) the ones allocated here.
    ss.setStartAndGoalStates(_state(si, world, "start", start), _state(si, world, "goal", goal))
    # Set up now, not at the first solve: until then OMPL's motion validator splits a
    # motion into 0 segments, and si.checkMotion would check its end state only.
    si.setup()
    return ss


def _named_scenario(world: World, name: str) -> Scenario:
    scenarios = load_scenarios(scenarios_beside(world.source))
    if name not in scenarios:
        raise GridplanInputError(
            f"unknown scenario {name!r}; known scenarios: {', '.join(sorted(scenarios))}"
        )
    return scenarios[name]


def on_floor(world: World, what: str, point: object) -> Point:
    """``point`` as (x, y) if it lies on the world's floor; GridplanInputError otherwise."""
    x, y = checks.point(point, what)
    (x_low, y_low), (x_high, y_high) = world.bounds
    if not (x_low <= x <= x_high and y_low <= y <= y_high):
        raise GridplanInputError(
            f"{what} ({x:g}, {y:g}) lies outside the world {world.name!r}, whose floor spans "
            f"x in [{x_low:g}, {x_high:g}], y in [{y_low:g}, {y_high:g}] m"
        )
    return x, y


def _state(si: ob.SpaceInformation, world: World, what: str, point: Point) -> ob.State:
    x, y = on_floor(world, what, point)
    state = si.allocState()
    state[0] = x
    state[1] = y
    return state
