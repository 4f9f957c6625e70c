"""``gridplan simulate``: plan a query, then drive the TurtleBot2 along it in MuJoCo."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from .options import (
    OUT_FIX,
    add_query_run_options,
    add_run_output_options,
    begin_query_run,
    load_world_option,
    objective_option,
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
OUTPUTS = "executed.csv, simulate.json and simulate.png"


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
    add_query_run_options(parser, PLANNER)
    parser.add_argument(
        "--robot",
        type=Path,
        default=None,
        metavar="URDF",
        help="robot URDF file (default: the TurtleBot2)",
    )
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
    add_run_output_options(parser, OUT, OUTPUTS)


def run(args: argparse.Namespace) -> int:
    """Plan the query, drive the robot along its trajectory in MuJoCo and write the run;
    the exit status."""
    from ..export.rosbag import BagRun
    from ..robot import load_robot
    from ..runs.staging import staged_folder
    from ..simulation import build_model, planned_clearance, simulate_trajectory
    from ..simulation.controllers import controller_named
    from ..simulation.outputs import write_outputs

    begin_query_run(args, OUTPUTS)
    controller_named(args.controller)  # refused before the planning starts
    with staged_folder(args.out, args.force, OUT_FIX) as staging:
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
