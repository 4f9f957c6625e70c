"""``gridplan plan``: one query on any world, with its path, trajectory and picture."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from .options import (
    FIGURE_DPI,
    OUT_FIX,
    add_query_run_options,
    add_run_output_options,
    begin_query_run,
    describe_world,
    load_world_option,
    query_solver,
    write_bag_option,
)

if TYPE_CHECKING:
    import numpy as np
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..checks import Point
    from ..planners import GridPlanner
    from ..runs.queries import QueryResult, QuerySolver

DEFAULT_PLANNER = "JumpAStar"
DEFAULT_TIME_LIMIT = 10.0
DEFAULT_OUT = Path("results/plan")
OUTPUTS = ("path.csv", "trajectory.csv", "plan.png")
EXPANDED_COLOUR = (1.0, 0.55, 0.0, 0.45)  # translucent orange


NAME = "plan"
HELP = "plan one query on any world and write its path, trajectory and picture"
DESCRIPTION = (
    "Plan from --start to --goal (or the scenario --case) on the world and "
    "write OUT/path.csv (the planner's path, header x,y, to 0.1 mm), OUT/trajectory.csv "
    "(the smooth TOPP-RA trajectory along the simplified path, a sample every 10 ms, the "
    "seed in its header) and OUT/plan.png (floor plan, robot footprint at start and "
    "goal, path, expanded cells). Nothing is written unless the planner finds a path."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``gridplan plan``."""
    add_query_run_options(parser, DEFAULT_PLANNER)
    parser.add_argument(
        "--resolution",
        type=float,
        default=None,
        help="grid cell size of the grid planners in m (default: a map's own cell "
        "size, 0.05 on a mesh)",
    )
    parser.add_argument(
        "--time-limit",
        type=float,
        default=DEFAULT_TIME_LIMIT,
        metavar="S",
        help="seconds the planner may take (default: %(default)g)",
    )
    add_run_output_options(parser, DEFAULT_OUT, ", ".join(OUTPUTS))


def run(args: argparse.Namespace) -> int:
    """Plan the query, print what was found and write its files; the exit status, 0 when a
    path was found, 1 when not."""
    from ..export.rosbag import BagRun
    from ..planners import GridPlanner
    from ..robot import load_robot
    from ..runs.staging import staged_folder
    from ..trajectory.inputs import path_points
    from ..trajectory.samples import write_columns
    from ..world import default_resolution

    begin_query_run(args, ", ".join(OUTPUTS))
    world = load_world_option(args)
    robot = load_robot()
    resolution = args.resolution if args.resolution is not None else default_resolution(world)
    solver, start, goal = query_solver(args, world, robot, resolution, args.time_limit)
    grid = f" on a {resolution:g} m grid" if isinstance(solver.planner, GridPlanner) else ""
    weight = f", weight {args.weight:g}" if args.weight != 1.0 else ""
    print(f"world       {describe_world(world)}")
    print(f"query       ({start[0]:g}, {start[1]:g}) -> ({goal[0]:g}, {goal[1]:g})")
    print(f"planner     {args.planner}{grid}{weight}, time limit {solver.time_limit:g} s")
    print(f"objective   {getattr(solver.objective, 'description', 'path length')}")
    result = solver.solve(start, goal)
    print(f"status      {result.status}")
    expanded = "-" if result.expanded is None else f"{result.expanded} nodes"
    print(f"expanded    {expanded}")
    print(f"planning    {result.planning_time:.3f} s")
    if not result.solved:
        closed = solver.closed_region(start, goal)
        if closed is not None:
            print(f"why         {closed}")
        print("no path found: nothing written")
        return 1
    print(f"length      {result.length:.3f} m ({len(result.path)} waypoints)")
    print(f"cost        {result.cost:.3f}")
    simplified, trajectory = solver.trajectory(result.path)
    print(f"trajectory  {trajectory.duration:.2f} s (smooth TOPP-RA along the simplified path)")
    with staged_folder(args.out, args.force, OUT_FIX) as staging:
        with (staging / "path.csv").open("w") as out:
            write_columns(out, ("x", "y"), {"x": result.path[:, 0], "y": result.path[:, 1]})
        trajectory.to_csv(staging / "trajectory.csv", notes={"seed": args.seed})
        figure = plan_figure(solver, result, path_points(simplified), start, goal)
        figure.savefig(staging / "plan.png", dpi=FIGURE_DPI)
        write_bag_option(args, BagRun(world, robot, resolution, result.path, trajectory))
    print(f"wrote       {', '.join(str(args.out / name) for name in OUTPUTS)}")
    return 0


def plan_figure(
    solver: QuerySolver, result: QueryResult, simplified: np.ndarray, start: Point, goal: Point
) -> Figure:
    """The floor plan with the expanded cells, the objective's cost field (unless it is
    path length), the path and the robot at start and goal."""
    import numpy as np

    from ..planners import GridPlanner
    from ..planners.objectives import cost_field
    from ..world import draw_cost_field, draw_footprint, floor_plan_figure, footprint_radius

    world, robot, planner = solver.world, solver.robot, solver.planner

    title = f"{planner.getName()} on {world.name}: length {result.length:.3f}"
    field = cost_field(solver.si, solver.objective, solver.resolution)
    if field is not None:
        title += f", cost {result.cost:.3f}"
    if result.expanded is not None:
        title += f", {result.expanded} expanded nodes"
    figure, ax = floor_plan_figure(
        world, robot, title, include=np.vstack([result.path, simplified, [start, goal]])
    )
    if isinstance(planner, GridPlanner):
        _draw_expanded(ax, planner)
    if field is not None:
        draw_cost_field(ax, *field, "cost factor (objective per metre)")
    path = result.path
    ax.plot(path[:, 0], path[:, 1], color="tab:blue", linewidth=1.6, label="path")
    ax.plot(
        simplified[:, 0], simplified[:, 1], color="tab:blue", linewidth=0.9, linestyle=":",
        label="simplified",
    )  # fmt: skip
    radius = footprint_radius(world, robot)
    draw_footprint(ax, start, radius, "green", "start")
    draw_footprint(ax, goal, radius, "red", "goal")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return figure


def _draw_expanded(ax: Axes, planner: GridPlanner) -> None:
    """The cells the last search expanded, as a translucent raster over the floor plan."""
    import numpy as np

    graph = planner.search_graph()
    centres = planner.expanded_cells()
    if graph is None or len(centres) == 0:
        return
    spec = graph.spec
    i, j = np.floor((centres - spec.low) / spec.resolution).astype(int).T
    image = np.zeros((spec.shape[1], spec.shape[0], 4))
    image[j, i] = EXPANDED_COLOUR
    (x0, y0), (x1, y1) = spec.low, spec.low + np.array(spec.shape) * spec.resolution
    ax.imshow(image, origin="lower", extent=(x0, x1, y0, y1), interpolation="nearest", zorder=1)
    ax.plot([], [], "s", color=EXPANDED_COLOUR, label=f"expanded cells ({len(centres)})")
