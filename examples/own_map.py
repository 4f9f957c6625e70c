"""Your own map from Python: a ROS map_server map (YAML + PGM) to a plan and a trajectory.

The map is Nav2's depot map, vendored in tests/data/ros-maps/depot/; give another map's
YAML file as the first argument. ModifiedAStar plans on the map's own 5 cm cells with the
exact disk checker for the TurtleBot2, kept 5 cm clear of obstacles (a safety margin);
OMPL's simplifier shortens the path and TOPP-RA times it under the robot's limits. Writes
trajectory.csv into the working folder.

Run: ``python examples/own_map.py [MAP.yaml]``
"""

from __future__ import annotations

import sys
from pathlib import Path

from ompl import geometric as og

from gridplan_ompl import ModifiedAStar, load_robot, load_world, make_setup, time_parameterize

DEPOT = Path(__file__).resolve().parent.parent / "tests/data/ros-maps/depot/depot.yaml"


# --8<-- [start:main]
def main(map_file: str | Path = DEPOT, out: str | Path = "trajectory.csv") -> float:
    """Plan the depot's aisle query on ``map_file``, write the trajectory to ``out`` and
    return its duration in seconds."""
    world = load_world(map_file)  # unknown cells and the area beyond the image block the robot
    robot = load_robot()  # the shipped TurtleBot2
    ss = make_setup(
        start=(2.0, 8.0), goal=(22.2, 4.4), world=world, robot=robot, safety_margin=0.05
    )
    si = ss.getSpaceInformation()
    # The checker already holds the robot's disk: the planner's cells need no footprint.
    planner = ModifiedAStar(si, resolution=0.05)
    ss.setPlanner(planner)
    status = ss.solve(5.0)
    print(f"{world.name}: {status}, {planner.stats.expanded} nodes expanded")
    if not ss.haveExactSolutionPath():
        raise SystemExit(1)
    path = ss.getSolutionPath()
    print(f"path: {path.getStateCount()} states, {path.length():.2f} m")
    og.PathSimplifier(si).simplifyMax(path)
    trajectory = time_parameterize(path, robot, mode="smooth", si=si)
    trajectory.to_csv(out)
    peaks = ", ".join(f"{name} {ratio:.2f}" for name, ratio in trajectory.check().items())
    print(f"trajectory: {trajectory.duration:.2f} s, written to {out}; peak / limit: {peaks}")
    return trajectory.duration


# --8<-- [end:main]


if __name__ == "__main__":
    main(*sys.argv[1:2])
