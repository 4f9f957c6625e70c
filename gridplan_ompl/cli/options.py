"""Options several commands share (the world, its scenarios, the planner, a Dask cluster)
and writing a figure all or nothing."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from ..bag_writer import STORAGES, BagRun, write_bag
from ..benchmark.planners import PLANNER_FACTORIES
from ..checks import Point, point
from ..cluster import ALLOWED_FAILURES, Cluster
from ..errors import GridplanInputError
from ..staging import staged_file, staged_folder
from ..world import OccupancyWorld, World, load_scenarios, load_world, own_scenarios
from ..world.ros_bag import require_rosbags

if TYPE_CHECKING:
    from matplotlib.figure import Figure

FIGURE_DPI = 120
WORLD_HELP = (
    "world file: a triangle mesh (.stl, .obj, .ply, ...), a ROS map_server map (.yaml "
    "beside its image), a MovingAI map (.map; x = column, y = row from the top-left "
    "cell, a point robot) or a ROS bag (a rosbag2 folder, .mcap, .db3 or ROS 1 .bag: its "
    "last OccupancyGrid on --map-topic); default: the shipped ACE lab"
)
BAG_FIX = "choose another --bag or pass --force"


def add_world_options(parser: argparse.ArgumentParser, scenarios_help: str) -> None:
    """``--world``, ``--allow-unknown`` and ``--scenarios``."""
    parser.add_argument("--world", type=Path, default=None, metavar="FILE", help=WORLD_HELP)
    parser.add_argument(
        "--allow-unknown",
        action="store_true",
        help="let the robot onto a ROS map's unknown cells and past its edges "
        "(default: unknown cells and everything beyond the image are obstacles)",
    )
    parser.add_argument("--scenarios", type=Path, default=None, metavar="FILE", help=scenarios_help)


def add_map_topic_option(parser: argparse.ArgumentParser) -> None:
    """``--map-topic``: the OccupancyGrid topic of a ROS bag world."""
    parser.add_argument(
        "--map-topic",
        default=None,
        metavar="TOPIC",
        help="the nav_msgs/OccupancyGrid topic of a ROS bag --world, its last message "
        "(default: /map; a topic named .../costmap is read as a costmap: 100 lethal "
        "blocked, 99 inscribed and below free)",
    )


def add_bag_options(parser: argparse.ArgumentParser) -> None:
    """``--bag``, ``--bag-storage`` and ``--cmd-vel-stamped``: the run as a rosbag2 bag."""
    parser.add_argument(
        "--bag",
        type=Path,
        default=None,
        metavar="DIR",
        help="also write a rosbag2 bag (a folder; it must not exist yet unless --force) "
        "with /map, /plan and /cmd_vel (and from a physics run /odom and /tf), for "
        "ros2 bag play, RViz and Foxglove; needs the ros extra",
    )
    parser.add_argument(
        "--bag-storage",
        choices=STORAGES,
        default=STORAGES[0],
        help="the bag's storage format (default: %(default)s)",
    )
    parser.add_argument(
        "--cmd-vel-stamped",
        action="store_true",
        help="write /cmd_vel as geometry_msgs/TwistStamped (default: Twist)",
    )


def check_bag_option(args: argparse.Namespace) -> None:
    """Refuse ``--bag`` before any planning: rosbags missing, the folder there already
    (without ``--force``) or inside ``--out``."""
    if args.bag is None:
        return
    require_rosbags("--bag")
    if args.bag.exists() and not args.force:
        raise GridplanInputError(f"folder {args.bag} already exists; {BAG_FIX}")
    if args.bag.resolve().is_relative_to(args.out.resolve()):
        raise GridplanInputError(
            f"--bag {args.bag} lies inside --out {args.out}; give the bag a folder of its own"
        )


def write_bag_option(args: argparse.Namespace, run: BagRun) -> None:
    """Write the ``--bag`` folder all or nothing (nothing without ``--bag``) and say so."""
    if args.bag is None:
        return
    with staged_folder(args.bag, args.force, BAG_FIX) as staging:
        counts = write_bag(
            staging, args.bag.name, run, storage=args.bag_storage, stamped=args.cmd_vel_stamped
        )
    topics = ", ".join(f"{topic} {count}" for topic, count in counts.items())
    print(f"bag         {args.bag} ({args.bag_storage}): {topics}")


def add_planner_option(parser: argparse.ArgumentParser, default: str) -> None:
    parser.add_argument(
        "--planner",
        default=default,
        metavar="NAME",
        help=f"one of {', '.join(PLANNER_FACTORIES)} (default: %(default)s)",
    )


def add_cluster_options(parser: argparse.ArgumentParser, work: str) -> None:
    """``--workers N`` or ``--scheduler ADDRESS``: run ``work`` on a Dask cluster."""
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help=f"run {work} on N new Dask worker processes on this machine (needs the dask "
        "extra; default: in this process); a task whose worker dies runs again on another, "
        f"{ALLOWED_FAILURES} times at most (Dask's allowed-failures)",
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help=f"run {work} on the existing Dask cluster whose scheduler is at ADDRESS "
        "(tcp://HOST:8786); a task whose worker dies runs again as often as its scheduler's "
        "distributed.scheduler.allowed-failures says (3 by default)",
    )


def cluster_option(args: argparse.Namespace) -> Cluster | None:
    """The cluster ``--workers`` or ``--scheduler`` names; None: run in this process."""
    if args.workers is None and args.scheduler is None:
        return None
    return Cluster(workers=args.workers, scheduler=args.scheduler)


def load_world_option(args: argparse.Namespace) -> World:
    """The world named by ``--world`` (the lab when absent)."""
    return load_world(args.world, allow_unknown=args.allow_unknown, map_topic=args.map_topic)


def scenario_file(args: argparse.Namespace, world: World) -> Path | None:
    """``--scenarios``, else the scenario file beside the world file, else None."""
    return args.scenarios if args.scenarios is not None else own_scenarios(world.source)


def describe_world(world: World) -> str:
    """One line about the world: a map's own description, else a mesh's floor."""
    if isinstance(world, OccupancyWorld):
        return world.describe()
    (x0, y0), (x1, y1) = world.bounds
    return f"mesh {world.name!r}: floor x in [{x0:g}, {x1:g}], y in [{y0:g}, {y1:g}] m"


def parse_point(text: str | None, what: str) -> Point | None:
    """``X,Y`` as a point, or None when the option was not given."""
    if text is None:
        return None
    return point(text.split(","), f"{what} (give X,Y, e.g. 1.5,2)")


def save_figure(figure: Figure, path: Path, dpi: int = FIGURE_DPI) -> None:
    """Write a figure as PNG to ``path``, all or nothing."""
    with staged_file(path) as staging:
        figure.savefig(staging, dpi=dpi, format="png")


def add_query_options(parser: argparse.ArgumentParser) -> None:
    """``--start``, ``--goal`` and ``--case``."""
    parser.add_argument(
        "--start",
        metavar="X,Y",
        help="start position in metres (cells on a MovingAI map); write --start=X,Y when X "
        "is negative",
    )
    parser.add_argument("--goal", metavar="X,Y", help="goal position, as --start")
    parser.add_argument(
        "--case",
        metavar="NAME",
        help="take start and goal from this scenario of the scenario file (a .scen "
        "file's scenarios are named by line number); --start/--goal override its points",
    )


def query_points(args: argparse.Namespace, world: World) -> tuple[Point, Point]:
    """Start and goal from --start/--goal, completed from --case's scenario."""
    start, goal = parse_point(args.start, "--start"), parse_point(args.goal, "--goal")
    if args.case is not None:
        path = scenario_file(args, world)
        if path is None:
            raise GridplanInputError(
                f"--case {args.case}: no scenario file beside {world.source}; "
                "name one with --scenarios"
            )
        scenarios = load_scenarios(path)
        if args.case not in scenarios:
            names = list(scenarios)
            shown = ", ".join(names[:10]) + (
                f", ... ({len(names)} in all)" if len(names) > 10 else ""
            )
            raise GridplanInputError(
                f"--case {args.case!r} is not in {path}; its scenarios: {shown}"
            )
        case = scenarios[args.case]
        start = case.start if start is None else start
        goal = case.goal if goal is None else goal
    if start is None or goal is None:
        raise GridplanInputError("give --start X,Y and --goal X,Y, or --case NAME")
    return start, goal
