"""One call from a world, a robot and a query to a ready ``og.SimpleSetup``; the seed of
OMPL's random draws; a planner status in words."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from . import checks
from .checks import Point
from .errors import GridplanInputError
from .robot import Robot, load_robot
from .world import (
    Scenario,
    World,
    first_off_floor,
    floor_text,
    load_scenarios,
    load_world,
    scenarios_beside,
)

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
    checker for the robot, and the query, if one is given.

    ``world`` is a World or a world file (default: the shipped lab). ``scenario`` names an
    entry of the scenario file (``scenarios.yaml`` beside the world file; default the
    shipped lab's); explicit ``start``/``goal`` override its points. Without a start, a
    goal or a scenario no query is set (``ss.setStartAndGoalStates`` sets one); one of
    start and goal alone is refused.
    Out-of-bounds or non-finite points raise GridplanInputError; a start or goal in
    collision is left to the planner, which reports INVALID_START / INVALID_GOAL.
    """
    world = load_world(world) if world is None or isinstance(world, str | Path) else world
    robot = robot if isinstance(robot, Robot) else load_robot(robot)
    if scenario is not None:
        query = scenario if isinstance(scenario, Scenario) else _named_scenario(world, scenario)
        start = query.start if start is None else start
        goal = query.goal if goal is None else goal
    if (start is None) != (goal is None):
        raise GridplanInputError(
            "make_setup needs a start and a goal (or a scenario name), or neither"
        )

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
    if start is not None and goal is not None:
        # SimpleSetup copies the states; Python owns (and frees) the ones allocated here.
        a, b = _state(si, world, "start", start), _state(si, world, "goal", goal)
        ss.setStartAndGoalStates(a, b)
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
    if first_off_floor(world, np.array([x]), np.array([y])) is not None:
        raise GridplanInputError(
            f"{what} ({x:g}, {y:g}) lies outside the world {world.name!r}, whose floor spans "
            f"{floor_text(world)}"
        )
    return x, y


def _state(si: ob.SpaceInformation, world: World, what: str, point: Point) -> ob.State:
    x, y = on_floor(world, what, point)
    state = si.allocState()
    state[0] = x
    state[1] = y
    return state


def seed_ompl(seed: int) -> int:
    """Seed OMPL's random numbers with ``seed`` (see ``checks.seed``) and return it: every
    generator OMPL makes from now on (a sampling planner's, a PathSimplifier's) draws
    what this seed gives, in the order they are made, so the same calls in the same
    order draw the same numbers. Generators made before keep their own.

    OMPL logs an error when the seed is set after it first drew ("will not lead to
    deterministic sampling"): measured with OMPL 2.0.1, setting it then restarts the
    sequence all the same, so the message is silenced.
    """
    checks.seed(seed)
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        ou.RNG.setSeed(seed)
    finally:
        ou.setLogLevel(level)
    return seed


# OMPL's PlannerStatus::asString says "Unknown status" for ABORT and INFEASIBLE (and for
# UNKNOWN itself): these say what they mean.
_STATUS_WORDS = {
    ob.PlannerStatus.ABORT: "Aborted",
    ob.PlannerStatus.INFEASIBLE: "Infeasible: no path exists",
}


def status_text(status: ob.PlannerStatus | int) -> str:
    """A planner status in words (``Exact solution``, ``Timeout``, ``Infeasible: no path
    exists``, ...), from a PlannerStatus or its number (as a benchmark log stores it)."""
    if isinstance(status, ob.PlannerStatus):
        status = status.getStatus().value
    kind = ob.PlannerStatus.PlannerStatusType(status)
    return _STATUS_WORDS.get(kind, ob.PlannerStatus(kind).asString())
