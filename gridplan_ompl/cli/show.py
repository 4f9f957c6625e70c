"""``gridplan show``: a picture of a world's floor plan with its scenarios."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import GridplanInputError
from .options import (
    FIGURE_FORMATS,
    add_map_topic_option,
    add_name_option,
    add_world_options,
    describe_world,
    figure_path,
    load_world_option,
    save_figure,
    scenario_file,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..robot import Robot
    from ..world import Scenario, World

# Scenarios drawn unless --queries chooses: beyond this many the picture is a tangle.
MAX_DRAWN = 20


NAME = "show"
HELP = "draw a world's floor plan with its scenarios as a PNG"
DESCRIPTION = (
    "Draw the world's floor plan (a map the way map_server places it: "
    "origin at the lower left; a MovingAI map the way its file reads, row 0 at the "
    "top) with each scenario's start and goal and the robot's footprint there."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``gridplan show``."""
    add_world_options(
        parser,
        "scenarios to draw: YAML (name: {start: [x, y], goal: [x, y]}) or a MovingAI "
        ".scen (default: scenarios.yaml beside the world file, or X.map.scen beside X.map; "
        "none if there is neither)",
    )
    add_map_topic_option(parser)
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="FILE",
        help=f"picture to write, replaced if it exists: a file whose suffix names its format "
        f"({', '.join(FIGURE_FORMATS)}), or a folder, which gets <world name>.png "
        "(default: results/<world name>.png)",
    )
    add_name_option(parser, "the picture's title and default file")
    parser.add_argument(
        "--queries",
        default=None,
        metavar="A:B",
        help="draw the scenarios at positions A up to B - 1 of the scenario file, counted "
        "from 0 (A:B, A: or :B as a Python slice, or one position N; default: all of them "
        f"if there are at most {MAX_DRAWN}, else the first {MAX_DRAWN})",
    )


def run(args: argparse.Namespace) -> int:
    """Draw the world's floor plan with its scenarios and write the picture; the exit status."""
    from ..robot import load_robot
    from ..world import load_scenarios

    world = load_world_option(args)
    out = figure_path(args.out, world.name, Path("results"))
    path = scenario_file(args, world)
    scenarios = list(load_scenarios(path).values()) if path is not None else []
    if path is None and args.queries is not None:
        raise GridplanInputError(
            f"--queries chooses scenarios, but {world.source or world.name} has no scenario "
            "file beside it; name one with --scenarios"
        )
    chosen = _chosen(args.queries, len(scenarios))
    drawn = scenarios[chosen]
    robot = load_robot()
    save_figure(show_figure(world, robot, drawn), out)
    print(f"world      {describe_world(world)}")
    if path is None:
        print("scenarios  none (no scenario file)")
    else:
        which = f": --queries {chosen.start}:{chosen.stop}" if len(drawn) < len(scenarios) else ""
        names = f" (scenarios {drawn[0].name} to {drawn[-1].name})" if len(drawn) > 1 else ""
        print(f"scenarios  {len(drawn)} of {len(scenarios)} from {path} drawn{which}{names}")
    print(f"wrote      {out}")
    return 0


def _chosen(text: str | None, count: int) -> slice:
    """The positions ``--queries`` chooses among ``count`` scenarios, as a slice with its
    start and stop filled in."""
    if text is None:
        return slice(0, min(count, MAX_DRAWN))
    first, colon, last = text.partition(":")
    try:
        start = int(first) if first.strip() else 0
        stop = (int(last) if last.strip() else count) if colon else start + 1
    except ValueError:
        start = stop = -1
    if start < 0 or stop < 0:
        raise GridplanInputError(
            f"--queries {text!r} must be positions A:B, A:, :B or N, whole numbers from 0"
        )
    stop = min(stop, count)
    if start >= stop:
        raise GridplanInputError(
            f"--queries {text} chooses no scenario; the file has {count} (positions 0 to "
            f"{count - 1})"
        )
    return slice(start, stop)


def show_figure(world: World, robot: Robot, scenarios: list[Scenario]) -> Figure:
    """The floor plan with every scenario's start (green) and goal (red), joined by a line
    of its own colour and labelled with its name at the start."""
    import matplotlib
    import numpy as np

    from ..world import draw_footprint, floor_plan_figure, footprint_radius

    points = np.array([p for scenario in scenarios for p in scenario]).reshape(-1, 2)
    figure, ax = floor_plan_figure(
        world, robot, f"{world.name}: {len(scenarios)} scenarios", include=points
    )
    radius = footprint_radius(world, robot)
    colours = matplotlib.colormaps["tab20"]
    for k, scenario in enumerate(scenarios):
        first = k == 0
        (sx, sy), (gx, gy) = scenario
        ax.plot(
            [sx, gx], [sy, gy], color=colours(k % 20), linewidth=1.0, linestyle="--",
            label="start to goal (not a path)" if first else "_line",
        )  # fmt: skip
        draw_footprint(ax, scenario.start, radius, "green", "start" if first else "_start")
        draw_footprint(ax, scenario.goal, radius, "red", "goal" if first else "_goal")
        ax.annotate(
            scenario.name, scenario.start, xytext=(4, 4), textcoords="offset points", fontsize=8,
            color=colours(k % 20),
        )  # fmt: skip
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return figure
