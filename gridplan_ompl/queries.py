"""Solving start-goal queries one after another on one world with a named planner.

``gridplan plan`` solves one query and ``gridplan movingai`` a whole scenario file this
way: one SimpleSetup and one planner for the world (a grid planner builds its search
graph on the first query and keeps it), each query solved under its own time limit.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from .benchmark.planners import PLANNER_FACTORIES
from .checks import Point, positive_number
from .errors import GridplanInputError
from .planners import GridPlanner
from .problem import make_setup, on_floor
from .robot import Robot
from .trajectory.inputs import path_points
from .world import World


@dataclass(frozen=True)
class QueryResult:
    """What one solve found. ``path`` is the planner's path, ``(0, 2)`` when unsolved;
    ``expanded`` counts a grid planner's expanded nodes (None for other planners)."""

    status: str
    solved: bool
    length: float
    expanded: int | None
    planning_time: float
    path: np.ndarray


def make_planner(name: str, si: ob.SpaceInformation, resolution: float) -> ob.Planner:
    """The planner ``name`` of ``PLANNER_FACTORIES`` (grid planners at ``resolution``)."""
    if name not in PLANNER_FACTORIES:
        raise GridplanInputError(
            f"unknown planner {name!r}; choose one of {', '.join(PLANNER_FACTORIES)}"
        )
    return PLANNER_FACTORIES[name](si, resolution)


class QuerySolver:
    """One world, one robot (its radius inflated by ``safety_margin``), one planner:
    ``solve(start, goal)`` query after query."""

    def __init__(
        self,
        world: World,
        robot: Robot,
        planner: str,
        resolution: float,
        time_limit: float,
        start: Point,
        goal: Point,
        safety_margin: float = 0.0,
    ) -> None:
        self.world = world
        self.robot = robot
        self.time_limit = positive_number(time_limit, "time limit (s)")
        self.setup = make_setup(
            start=start, goal=goal, world=world, robot=robot, safety_margin=safety_margin
        )
        self.si = self.setup.getSpaceInformation()
        self.planner = make_planner(planner, self.si, resolution)
        self.setup.setPlanner(self.planner)
        # Before any query's time limit starts: a grid planner's setup compiles (or loads)
        # its kernels, which on a fresh install takes seconds.
        self.setup.setup()

    def check_valid(self, what: str, point: Point) -> None:
        """GridplanInputError unless the robot may stand at ``point``."""
        x, y = on_floor(self.world, what, point)
        state = self.si.allocState()
        state[0], state[1] = x, y
        if not self.si.isValid(state):
            raise GridplanInputError(
                f"{what} ({x:g}, {y:g}) is in collision: the robot there "
                f"overlaps an obstacle of {self.world.name!r}"
            )

    def solve(self, start: Point, goal: Point) -> QueryResult:
        """Plan from ``start`` to ``goal`` (both checked valid) within the time limit."""
        for what, point in (("start", start), ("goal", goal)):
            self.check_valid(what, point)
        a, b = self.si.allocState(), self.si.allocState()
        a[0], a[1] = start
        b[0], b[1] = goal
        self.setup.clear()
        self.setup.setStartAndGoalStates(a, b)
        began = time.perf_counter()
        status = self.setup.solve(ob.timedPlannerTerminationCondition(self.time_limit))
        elapsed = time.perf_counter() - began
        solved = self.setup.haveExactSolutionPath()
        path = self.setup.getSolutionPath() if solved else None
        return QueryResult(
            status=str(status),
            solved=solved,
            length=path.length() if path is not None else math.nan,
            expanded=self.planner.stats.expanded if isinstance(self.planner, GridPlanner) else None,
            planning_time=elapsed,
            path=path_points(path) if path is not None else np.zeros((0, 2)),
        )

    def simplified(self, points: np.ndarray) -> og.PathGeometric:
        """The path through ``points``, shortened by OMPL's PathSimplifier."""
        path = og.PathGeometric(self.si)
        state = self.si.allocState()
        for x, y in points.tolist():
            state[0], state[1] = x, y
            path.append(state)
        og.PathSimplifier(self.si).simplifyMax(path)
        return path
