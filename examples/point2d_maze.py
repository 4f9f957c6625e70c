"""OMPL's Point2DPlanning demo on its maze images, with one of our planners swapped in.

The environment is the demo's own (OMPL 2.0.1, ``demos/Point2DPlanning.py``): the state
space is the image, [0, width] x [0, height]; a state is valid where its pixel is light
(red, green and blue all above 127); motions are checked every pixel. As in the demo,
``plan`` runs ten solves of SimpleSetup's default second each, after ``clear()``, and
simplifies the best path. Only the planner is ours: a grid planner, given a cell size in
pixels. It asks the pixel checker only about the cells its search reaches, keeps the
answers across the ten solves, and finds the same path each time.

Run: ``python examples/point2d_maze.py tests/data/ompl-mazes/normal.ppm --planner JumpAStar``
"""

from __future__ import annotations

import argparse
from functools import partial

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from gridplan_ompl import GridAStar, JumpAStar, JumpPointSearch, ModifiedAStar, ThetaStar

PLANNERS = {
    p.__name__: p for p in (GridAStar, ModifiedAStar, JumpAStar, JumpPointSearch, ThetaStar)
}


class Plane2DEnvironment:
    """OMPL's demo environment: a PPM image as a 2D world of light and dark pixels."""

    def __init__(self, ppm_file: str) -> None:
        self.ppm_ = ou.PPM()
        self.ppm_.loadFile(ppm_file)
        space = ob.RealVectorStateSpace()
        space.addDimension(0.0, self.ppm_.getWidth())
        space.addDimension(0.0, self.ppm_.getHeight())
        self.maxWidth_ = self.ppm_.getWidth() - 1
        self.maxHeight_ = self.ppm_.getHeight() - 1
        self.ss_ = og.SimpleSetup(space)
        self.ss_.setStateValidityChecker(partial(Plane2DEnvironment.isStateValid, self))
        space.setup()
        self.ss_.getSpaceInformation().setStateValidityCheckingResolution(
            1.0 / space.getMaximumExtent()
        )

    def plan(self, start: tuple[float, float], goal: tuple[float, float]) -> bool:
        """The demo's plan(): ten solves after clear(), then the best path simplified."""
        a = self.ss_.getStateSpace().allocState()
        b = self.ss_.getStateSpace().allocState()
        (a[0], a[1]), (b[0], b[1]) = start, goal
        self.ss_.setStartAndGoalStates(a, b)
        for _ in range(10):
            if self.ss_.getPlanner():
                self.ss_.getPlanner().clear()
            self.ss_.solve()
        print(f"Found {self.ss_.getProblemDefinition().getSolutionCount()} solutions")
        if self.ss_.haveSolutionPath():
            self.ss_.simplifySolution()
            path = self.ss_.getSolutionPath()
            simplifier = og.PathSimplifier(self.ss_.getSpaceInformation())
            simplifier.simplifyMax(path)
            simplifier.smoothBSpline(path)
            return True
        return False

    def isStateValid(self, state: ob.State) -> bool:
        w = min(int(state[0]), self.maxWidth_)
        h = min(int(state[1]), self.maxHeight_)
        c = self.ppm_.getPixel(h, w)
        return c.red > 127 and c.green > 127 and c.blue > 127

    def markers(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """The centres of the light pixels next to the red and the green marker."""
        found = {}
        for row in range(self.ppm_.getHeight()):
            for column in range(self.ppm_.getWidth()):
                c = self.ppm_.getPixel(row, column)
                if (c.red > 127) != (c.green > 127) and c.blue < 128:
                    found["red" if c.red > 127 else "green"] = (row, column)
        return self._free_beside(*found["red"]), self._free_beside(*found["green"])

    def _free_beside(self, row: int, column: int) -> tuple[float, float]:
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                c = self.ppm_.getPixel(row + dr, column + dc)
                if c.red > 127 and c.green > 127 and c.blue > 127:
                    return (column + dc + 0.5, row + dr + 0.5)
        raise ValueError(f"no light pixel beside the marker at row {row}, column {column}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("image", help="a PPM maze, e.g. tests/data/ompl-mazes/normal.ppm")
    parser.add_argument("--planner", choices=sorted(PLANNERS), default="ModifiedAStar")
    parser.add_argument("--cell", type=float, default=4.0, help="grid cell size in pixels")
    arguments = parser.parse_args()
    ou.setLogLevel(ou.LOG_WARN)
    environment = Plane2DEnvironment(arguments.image)
    si = environment.ss_.getSpaceInformation()
    planner = PLANNERS[arguments.planner](si, resolution=arguments.cell)
    environment.ss_.setPlanner(planner)
    start, goal = environment.markers()
    if environment.plan(start, goal):
        length = environment.ss_.getSolutionPath().length()
        print(f"{arguments.planner}: simplified path of {length:.1f} pixels")
    else:
        print(f"{arguments.planner}: no path between the markers")


if __name__ == "__main__":
    main()
