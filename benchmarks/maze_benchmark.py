"""OMPL's Point2D maze demo with our planners swapped in: each planner's first solve on
each maze image under SimpleSetup's default time limit (1 s), against RRTConnect in the
same run, with the demo's own pixel checker (examples/point2d_maze.py).

Run: python benchmarks/maze_benchmark.py [REPEATS]
Per planner and maze: the status, the solve's wall time (best of REPEATS fresh setups,
compilation warmed first), the checker calls of the first solve, and the time as a ratio
to RRTConnect's on the same maze.
"""

from __future__ import annotations

import importlib.util
import sys
import time
from pathlib import Path

from ompl import geometric as og
from ompl import util as ou

from gridplan_ompl import GridAStar, JumpAStar, JumpPointSearch, ModifiedAStar, ThetaStar
from gridplan_ompl.problem import status_text

ROOT = Path(__file__).resolve().parent.parent
MAZES = ROOT / "tests" / "data" / "ompl-mazes"
CELL = 4.0  # pixels: the mazes' corridors are 10 pixels wide or more
DEFAULT_TIME_LIMIT = 1.0  # SimpleSetup.solve()'s


def demo():
    spec = importlib.util.spec_from_file_location("point2d_maze", ROOT / "examples/point2d_maze.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def solve_once(point2d, maze: Path, make_planner) -> tuple[str, float, int]:
    """(status, wall time of the solve, checker calls) of a fresh environment's first solve."""
    calls = [0]
    original = point2d.Plane2DEnvironment.isStateValid

    def counting(self, state):
        calls[0] += 1
        return original(self, state)

    point2d.Plane2DEnvironment.isStateValid = counting
    try:
        environment = point2d.Plane2DEnvironment(str(maze))
        ss = environment.ss_
        start, goal = environment.markers()
        a, b = ss.getStateSpace().allocState(), ss.getStateSpace().allocState()
        (a[0], a[1]), (b[0], b[1]) = start, goal
        ss.setStartAndGoalStates(a, b)
        ss.setPlanner(make_planner(ss.getSpaceInformation()))
        ss.setup()
        calls[0] = 0
        began = time.perf_counter()
        status = ss.solve(DEFAULT_TIME_LIMIT)
        return status_text(status), time.perf_counter() - began, calls[0]
    finally:
        point2d.Plane2DEnvironment.isStateValid = original


def main(repeats: int) -> None:
    ou.setLogLevel(ou.LOG_NONE)
    point2d = demo()
    planners = {
        cls.__name__: (lambda si, cls=cls: cls(si, resolution=CELL))
        for cls in (GridAStar, ModifiedAStar, JumpAStar, JumpPointSearch, ThetaStar)
    }
    planners["RRTConnect"] = og.RRTConnect
    for maze in sorted(MAZES.glob("*.ppm")):
        results = {}
        for name, make in planners.items():
            runs = [solve_once(point2d, maze, make) for _ in range(repeats)]
            status = runs[0][0] if len({r[0] for r in runs}) == 1 else "/".join(r[0] for r in runs)
            results[name] = (status, min(r[1] for r in runs), runs[0][2])
        reference = results["RRTConnect"][1]
        print(f"\n{maze.stem}")
        print(f"{'planner':16} {'status':22} {'time s':>7} {'x RRTConnect':>12} {'calls':>8}")
        for name, (status, seconds, calls) in results.items():
            print(f"{name:16} {status:22} {seconds:7.3f} {seconds / reference:12.2f} {calls:8d}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
