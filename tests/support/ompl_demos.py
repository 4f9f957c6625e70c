"""OMPL's own demos and tests as their scripts set them up, for the tests and the benchmark
that run them with our planners swapped in: the Point2D maze demo
(examples/point2d_maze.py, on OMPL's maze images), the free square of OMPL's Python test
suite and OptimalPlanning.py's disc problem."""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

from ompl import base as ob
from ompl import geometric as og

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def point2d_demo() -> ModuleType:
    """examples/point2d_maze.py, OMPL's Point2DPlanning.py with our planner, as a module."""
    spec = importlib.util.spec_from_file_location("point2d_maze", EXAMPLES / "point2d_maze.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def maze_setup(point2d: ModuleType, image: Path, make_planner: Callable) -> tuple:
    """The demo's environment on ``image`` with its marked start and goal, planning with
    ``make_planner(si)``: (environment, start, goal)."""
    environment = point2d.Plane2DEnvironment(str(image))
    ss = environment.ss_
    start, goal = environment.markers()
    a, b = ss.getStateSpace().allocState(), ss.getStateSpace().allocState()
    (a[0], a[1]), (b[0], b[1]) = start, goal
    ss.setStartAndGoalStates(a, b)
    ss.setPlanner(make_planner(ss.getSpaceInformation()))
    return environment, start, goal


def free_square(is_valid: Callable) -> og.SimpleSetup:
    """OMPL's tests/pytests/geo_env.py: [-1, 1]^2, start (-0.5, -0.5), goal (0.5, 0.5)."""
    space = ob.RealVectorStateSpace(2)
    space.setBounds(-1.0, 1.0)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(is_valid)
    si.setup()
    start, goal = si.allocState(), si.allocState()
    start[0], start[1], goal[0], goal[1] = -0.5, -0.5, 0.5, 0.5
    ss = og.SimpleSetup(si)
    ss.setStartAndGoalStates(start, goal)
    return ss


class CircleChecker(ob.StateValidityChecker):
    """OptimalPlanning.py's checker: the unit square less a disc of radius 0.25 in the
    middle."""

    def isValid(self, state: ob.State) -> bool:
        return self.clearance(state) > 0.0

    def clearance(self, state: ob.State) -> float:
        return math.hypot(state[0] - 0.5, state[1] - 0.5) - 0.25


def optimal_planning_problem() -> tuple[ob.SpaceInformation, ob.ProblemDefinition]:
    """OptimalPlanning.py's problem: CircleChecker's square, (0, 0) to (1, 1), no
    objective set yet."""
    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 1.0)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(CircleChecker(si))
    si.setup()
    start, goal = space.allocState(), space.allocState()
    start[0], start[1], goal[0], goal[1] = 0.0, 0.0, 1.0, 1.0
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(start, goal)
    return si, pdef
