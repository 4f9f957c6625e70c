"""``gridplan export-gazebo``: a trajectory as a Gazebo world and timed velocity commands."""

from __future__ import annotations

import argparse
from pathlib import Path

from .options import (
    WORLD_HELP,
    add_map_topic_option,
    add_name_option,
    load_world_option,
    output_folder,
)

NAME = "export-gazebo"
HELP = "write a Gazebo world with the robot at a trajectory's start, and its commands"
DESCRIPTION = (
    "Write into OUT a Gazebo (SDF) world holding the world the trajectory "
    "was planned in (the lab unless --world: a mesh world as a static mesh model, an "
    "occupancy map's blocked cells as walls --wall-height high) and the robot at the "
    "first pose of TRAJECTORY (a CSV file of Trajectory.to_csv), the world's mesh, a "
    "copy of the robot's URDF, and commands.csv: the trajectory's timed body and wheel "
    "velocity commands."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``gridplan export-gazebo``."""
    parser.add_argument(
        "--trajectory", type=Path, required=True, help="trajectory CSV from Trajectory.to_csv"
    )
    parser.add_argument("--out", type=Path, required=True, help="folder to write")
    parser.add_argument("--world", type=Path, default=None, metavar="FILE", help=WORLD_HELP)
    parser.add_argument(
        "--allow-unknown",
        action="store_true",
        help="a ROS map's unknown cells are free, not walls (as the trajectory was planned)",
    )
    add_map_topic_option(parser)
    parser.add_argument(
        "--wall-height",
        type=float,
        default=None,
        metavar="M",
        help="height in m of the walls an occupancy map's blocked cells become (default: "
        "2, occupancy_mesh's)",
    )
    add_name_option(parser, "the Gazebo world and its obstacles' model")
    parser.add_argument(
        "--robot",
        type=Path,
        default=None,
        help="URDF file the trajectory was planned for (default: the shipped TurtleBot2)",
    )
    parser.add_argument("--force", action="store_true", help="replace an existing OUT folder")


def run(args: argparse.Namespace) -> int:
    """Write the Gazebo world and commands of the trajectory; the exit status."""
    from ..export.gazebo import export_gazebo

    output_folder(args.out, "world.sdf, the world's mesh, the robot's URDF, commands.csv")
    world = load_world_option(args)
    height = {} if args.wall_height is None else {"wall_height": args.wall_height}
    export = export_gazebo(
        args.trajectory, args.out, robot_file=args.robot, force=args.force, world=world, **height
    )
    obstacles = (
        f"the blocked cells extruded to walls {export.walls:g} m high"
        if export.walls is not None
        else "its mesh"
    )
    print(f"Gazebo export of world {export.world_name!r} ({obstacles}) written to {export.folder}:")
    for path in (export.world, export.commands, export.robot, export.mesh):
        print(f"  {path}")
    print(f"Open it in Gazebo Fortress: ign gazebo {export.world}")
    return 0
