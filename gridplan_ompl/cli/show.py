"""``gridplan show``: a picture of a world's floor plan with its scenarios."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..robot import Robot, load_robot
from ..world import (
    Scenario,
    World,
    draw_footprint,
    floor_plan_figure,
    footprint_radius,
    load_scenarios,
)
from .options import (
    add_name_option,
    add_world_options,
    describe_world,
    load_world_option,
    save_figure,
    scenario_file,
)

# Scenarios are labelled by name up to this many; beyond, the labels would hide the map.
MAX_LABELLED = 20


def add_parser(commands: argparse._SubParsersAction) -> None:
    show = commands.add_parser(
        "show",
        help="draw a world's floor plan with its scenarios as a PNG",
        description="Draw the world's floor plan (a map the way map_server places it: "
        "origin at the lower left; a MovingAI map the way its file reads, row 0 at the "
        "top) with each scenario's start and goal and the robot's footprint there.",
    )
    show.set_defaults(run=run)
    add_world_options(
        show,
        "scenarios to draw: YAML (name: {start: [x, y], goal: [x, y]}) or a MovingAI "
        ".scen (default: scenarios.yaml beside the world file, or X.map.scen beside X.map; "
        "none if there is neither)",
    )
    show.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="FILE",
        help="PNG to write, replaced if it exists (default: results/<world name>.png)",
    )
    add_name_option(show, "the picture's title and default file")


def run(args: argparse.Namespace) -> int:
    world = load_world_option(args)
    path = scenario_file(args, world)
    scenarios = list(load_scenarios(path).values()) if path is not None else []
    robot = load_robot()
    out = args.out if args.out is not None else Path("results") / f"{world.name}.png"
    save_figure(show_figure(world, robot, scenarios), out)
    print(f"world      {describe_world(world)}")
    print(f"scenarios  {len(scenarios)}" + (f" from {path}" if path is not None else ""))
    print(f"wrote      {out}")
    return 0


def show_figure(world: World, robot: Robot, scenarios: list[Scenario]):  # -> Figure
    """The floor plan with every scenario's start (green) and goal (red)."""
    figure, ax = floor_plan_figure(world, robot, f"{world.name}: {len(scenarios)} scenarios")
    radius = footprint_radius(world, robot)
    for k, scenario in enumerate(scenarios):
        first = k == 0
        (sx, sy), (gx, gy) = scenario
        ax.plot([sx, gx], [sy, gy], color="tab:blue", linewidth=0.6, linestyle="--", alpha=0.7)
        draw_footprint(ax, scenario.start, radius, "green", "start" if first else "_start")
        draw_footprint(ax, scenario.goal, radius, "red", "goal" if first else "_goal")
        if len(scenarios) <= MAX_LABELLED:
            ax.annotate(
                scenario.name, scenario.start, xytext=(4, 4), textcoords="offset points", fontsize=8
            )
    if scenarios:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return figure
