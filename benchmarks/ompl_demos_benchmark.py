"""OMPL's own demos with our planners swapped in (issue 29's figures), each against
OMPL's planners in the same run:

1. the Point2D maze demo (examples/point2d_maze.py, OMPL's maze images, 4-pixel cells):
   each planner's first solve under SimpleSetup's default 1 s, its status, wall time, the
   demo checker's calls and the path length against RRTConnect's and RRT*'s;
2. OMPL's Python test suite's free square whose checker sleeps 1 ms a state, at 0.05 and
   0.1: status within its 5 s, calls and time;
3. OptimalPlanning.py's flow (a planner driven alone, ``solve(1.0)``) on its disc
   obstacle under path length, our ClearanceObjective and the demo's own clearance
   objective (a Python StateCostIntegralObjective, which OMPL's C++ never asks): the
   status and the cost under that objective, against RRT*'s;
4. ThetaStar's length in the free square (the straight line is sqrt(2)).

Run: python benchmarks/ompl_demos_benchmark.py
One run of each (OMPL's planners draw their own random numbers); the machine is shared.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from gridplan_ompl import (
    ClearanceObjective,
    GridAStar,
    JumpAStar,
    JumpPointSearch,
    ModifiedAStar,
    ThetaStar,
)
from gridplan_ompl.problem import status_text

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.support.data import OMPL_MAZES
from tests.support.ompl_demos import (
    free_square,
    maze_setup,
    optimal_planning_problem,
    point2d_demo,
)

CELL = 4.0  # pixels: the mazes' corridors are 10 pixels wide or more
OURS = (GridAStar, ModifiedAStar, JumpAStar, JumpPointSearch, ThetaStar)


def planners(resolution: float) -> dict[str, object]:
    """Each planner's maker on a space information: ours at ``resolution``, then OMPL's."""
    made = {cls.__name__: (lambda si, cls=cls: cls(si, resolution=resolution)) for cls in OURS}
    return made | {"RRTConnect": og.RRTConnect, "RRTstar": og.RRTstar}


def maze_run(point2d, maze: Path, make) -> tuple[str, float, int, float]:
    """(status, solve time, checker calls, length) of a fresh environment's first solve."""
    calls = [0]
    original = point2d.Plane2DEnvironment.isStateValid

    def counting(self, state):
        calls[0] += 1
        return original(self, state)

    point2d.Plane2DEnvironment.isStateValid = counting
    try:
        environment, _, _ = maze_setup(point2d, maze, make)
        ss = environment.ss_
        ss.setup()
        calls[0] = 0
        began = time.perf_counter()
        status = ss.solve()  # SimpleSetup's default: 1 s
        seconds = time.perf_counter() - began
        length = ss.getSolutionPath().length() if ss.haveExactSolutionPath() else math.nan
        return status_text(status), seconds, calls[0], length
    finally:
        point2d.Plane2DEnvironment.isStateValid = original


def mazes() -> None:
    point2d = point2d_demo()
    for maze in sorted(OMPL_MAZES.glob("*.ppm")):
        runs = {name: maze_run(point2d, maze, make) for name, make in planners(CELL).items()}
        connect, star = runs["RRTConnect"][3], runs["RRTstar"][3]
        print(f"\n### Maze {maze.stem} (SimpleSetup's default 1 s)\n")
        print(
            "| planner | status | time (s) | checker calls | length | / RRTConnect's | / RRT*'s |"
        )
        print("| --- | --- | --- | --- | --- | --- | --- |")
        for name, (status, seconds, calls, length) in runs.items():
            print(
                f"| {name} | {status} | {seconds:.3f} | {calls} | {length:.1f} "
                f"| {length / connect:.3f} | {length / star:.3f} |"
            )


def slow_checker() -> None:
    print("\n### Free square, a checker of 1 ms a state (5 s allowed)\n")
    print("| resolution | planner | status | time (s) | checker calls |")
    print("| --- | --- | --- | --- | --- |")
    for resolution in (0.05, 0.1):
        for name, make in planners(resolution).items():
            if name == "RRTstar":
                continue  # it uses its whole time: nothing to compare
            calls = [0]

            def is_valid(state, calls=calls) -> bool:
                calls[0] += 1
                time.sleep(0.001)
                return True

            ss = free_square(is_valid)
            ss.setPlanner(make(ss.getSpaceInformation()))
            began = time.perf_counter()
            status = ss.solve(5.0)
            seconds = time.perf_counter() - began
            print(
                f"| {resolution:g} | {name} | {status_text(status)} | {seconds:.2f} | {calls[0]} |"
            )


class DemoClearanceObjective(ob.StateCostIntegralObjective):
    """OptimalPlanning.py's ClearanceObjective: 1 / clearance, a state cost integral."""

    def __init__(self, si: ob.SpaceInformation) -> None:
        super().__init__(si, True)
        self.si_ = si

    def stateCost(self, state: ob.State) -> ob.Cost:
        return ob.Cost(1 / (self.si_.getStateValidityChecker().clearance(state) + 1e-9))


def optimal_planning() -> None:
    resolution = 0.02
    objectives = {
        "path length": ob.PathLengthOptimizationObjective,
        "ClearanceObjective": lambda si: ClearanceObjective(
            si, 0.2, 10.0, integration_step=math.sqrt(2) * resolution
        ),
        "the demo's clearance": DemoClearanceObjective,
    }
    print("\n### OptimalPlanning.py's flow, solve(1.0), 0.02 m cells\n")
    print("| objective | planner | status | cost | / RRT*'s |")
    print("| --- | --- | --- | --- | --- |")
    for label, make_objective in objectives.items():
        found = {}
        for name, make in planners(resolution).items():
            if name == "RRTConnect":
                continue  # it optimises nothing
            si, pdef = optimal_planning_problem()
            objective = make_objective(si)
            pdef.setOptimizationObjective(objective)
            planner = make(si)
            planner.setProblemDefinition(pdef)
            planner.setup()
            status = planner.solve(1.0)
            solved = pdef.hasExactSolution()
            cost = pdef.getSolutionPath().cost(objective).value() if solved else math.nan
            found[name] = (status_text(status), cost)
        star = found["RRTstar"][1]
        for name, (status, cost) in found.items():
            print(f"| {label} | {name} | {status} | {cost:.4f} | {cost / star:.3f} |")


def theta_star_length() -> None:
    ss = free_square(lambda state: True)
    ss.setPlanner(ThetaStar(ss.getSpaceInformation(), resolution=0.02))
    ss.solve(5.0)
    path = ss.getSolutionPath()
    print(
        f"\nThetaStar in the free square at 0.02: length {path.length():.12f} "
        f"(sqrt(2) = {math.sqrt(2):.12f}), {path.getStateCount()} states"
    )


def main() -> None:
    ou.setLogLevel(ou.LOG_NONE)
    mazes()
    slow_checker()
    optimal_planning()
    theta_star_length()


if __name__ == "__main__":
    main()
