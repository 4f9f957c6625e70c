"""``gridplan simulate``: plan a query, then drive the TurtleBot2 along it in MuJoCo."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from .options import (
    add_bag_options,
    add_map_topic_option,
    add_objective_options,
    add_planner_option,
    add_query_options,
    add_seed_option,
    add_world_options,
    check_bag_option,
    load_world_option,
    objective_option,
    output_folder,
    query_solver,
    write_bag_option,
)

if TYPE_CHECKING:
    import numpy as np

    from ..robot import Robot
    from ..trajectory import Trajectory
    from ..world import World

PLANNER = "JumpAStar"
CONTROLLER = "tracking"
# The grid planners hug the obstacles: at no margin their paths pass within a fraction of
# a millimetre of table legs, and any real deviation then touches. 5 cm holds the tracked
# deviation (under 1 cm on the lab's cases) with room to spare.
SAFETY_MARGIN = 0.05
TIME_LIMIT = 5.0
OUT = Path("simulation")


NAME = "simulate"
HELP = "plan a query and drive the robot along its trajectory in MuJoCo"
DESCRIPTION = (
    "Plan from START to GOAL (or a named case) with PLANNER, time-parameterise "
    "the simplified path with TOPP-RA, and drive the robot of the URDF file along it in "
    "the MuJoCo physics engine, open loop or with Kanayama's tracking controller. Writes "
    "executed.csv (t,x,y,theta,v,omega), simulate.json (deviation from the planned path, "
    "final errors, contacts with the world, simulated and wall time) and simulate.png to "
    "OUT."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``gridplan simulate``."""
    add_query_options(parser)
    add_world_options(
        parser,
        "scenario file for --case (default: scenarios.yaml beside the world file, or "
        "X.map.scen beside X.map)",
    )
    add_map_topic_option(parser)
    parser.add_argument(
        "--robot",
        type=Path,
        default=None,
        metavar="URDF",
        help="robot URDF file (default: the TurtleBot2)",
    )
    add_planner_option(parser, PLANNER)
    add_objective_options(parser, "the planner, if it is one")
    parser.add_argument(
        "--controller",
        default=CONTROLLER,
        metavar="NAME",
        help="open-loop (the planned wheel speeds) or tracking (Kanayama et al. 1990) "
        "(default: %(default)s)",
    )
    parser.add_argument(
        "--safety-margin",
        type=float,
        default=SAFETY_MARGIN,
        metavar="M",
        help="clearance in m the planner keeps from obstacles (default: %(default)s)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=OUT,
        metavar="DIR",
        help="folder to write (default: %(default)s)",
    )
    parser.add_argument(
        "--force", action="store_true", help="replace an existing OUT folder (and --bag)"
    )
    add_bag_options(parser)
    add_seed_option(parser, "OMPL's random numbers (the path simplification, a sampling planner)")


def run(args: argparse.Namespace) -> int:
    from ompl import util as ou

    from ..export.rosbag import BagRun
    from ..problem import seed_ompl
    from ..robot import load_robot
    from ..runs.staging import staged_folder
    from ..simulation import build_model, planned_clearance, simulate_trajectory
    from ..simulation.controllers import controller_named
    from ..simulation.outputs import write_outputs

    ou.setLogLevel(ou.LOG_ERROR)
    seed_ompl(args.seed)
    output_folder(args.out, "executed.csv, simulate.json, simulate.png")
    controller_named(args.controller)  # refused before the planning starts
    check_bag_option(args)
    # Staged first, so an existing OUT is refused before the planning starts.
    with staged_folder(args.out, args.force, "choose another --out or pass --force") as staging:
        world = load_world_option(args)
        robot = load_robot(args.robot)
        scene = build_model(world, robot)
        planned, trajectory, query = _plan(args, world, robot)
        result = simulate_trajectory(trajectory, world, robot, args.controller, scene=scene)
        context = {
            "world": str(world.source) if world.source is not None else world.name,
            "robot": str(robot.source),
            **query,
            "planned_clearance": planned_clearance(trajectory, world, robot),
        }
        written = write_outputs(staging, result, trajectory, world, robot, context)
        recorded = BagRun(world, robot, query["resolution"], planned, trajectory, result.executed)
        write_bag_option(args, recorded)
    deviation = result.deviation
    print(
        f"{args.planner}, {result.controller}: trajectory {trajectory.duration:.2f} s; "
        f"deviation max {deviation.max * 100:.2f} cm, RMS {deviation.rms * 100:.2f} cm "
        f"(planned clearance {context['planned_clearance'] * 100:.2f} cm); final error "
        f"{deviation.final_position * 100:.2f} cm, {deviation.final_heading:+.4f} rad; "
        f"{len(result.contacts)} contacts; {result.executed.simulated_time:.1f} s simulated "
        f"in {result.executed.wall_time:.2f} s ({result.real_time_factor:.0f}x real time)"
    )
    print(f"Written to {args.out}:")
    for path in written:
        print(f"  {args.out / path.name}")
    return 0


def _plan(
    args: argparse.Namespace, world: World, robot: Robot
) -> tuple[np.ndarray, Trajectory, dict]:
    """The planner's path, the smooth TOPP-RA trajectory along it simplified, and what
    was asked (for the report)."""
    from ..checks import non_negative_number
    from ..errors import GridplanInputError
    from ..world import default_resolution

    margin = non_negative_number(args.safety_margin, "--safety-margin (m)")
    resolution = default_resolution(world)
    solver, start, goal = query_solver(args, world, robot, resolution, TIME_LIMIT, margin)
    result = solver.solve(start, goal)
    if not result.solved:
        closed = solver.closed_region(start, goal)
        why = f" ({closed})" if closed is not None else ""
        raise GridplanInputError(f"{args.planner} found no path: {result.status}{why}")
    _, trajectory = solver.trajectory(result.path)
    query = {
        "case": args.case,
        "start": list(start),
        "goal": list(goal),
        "planner": args.planner,
        "weight": args.weight,
        "objective": str(objective_option(args)),
        "resolution": resolution,
        "safety_margin": margin,
        "seed": args.seed,
    }
    return result.path, trajectory, query
