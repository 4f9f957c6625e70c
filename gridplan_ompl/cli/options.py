"""Options several commands share (the world, its scenarios, the planner, a Dask cluster,
the seed, where output goes, the ROS bag to write) and writing a figure all or nothing.

Building the parser imports nothing heavy (numpy, OMPL, matplotlib): ``--help`` answers
at once. What the options need to be acted on is imported where they are.
"""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path
from typing import TYPE_CHECKING

from ..checks import DEFAULT_SEED, Point, point
from ..constants import ALLOWED_FAILURES, BAG_STORAGES, NO_CACHE_VARIABLE
from ..errors import GridplanInputError
from ..planners.registry import ObjectiveChoice, planner_names, weighted_planners

if TYPE_CHECKING:
    from collections.abc import Iterator

    from matplotlib.figure import Figure

    from ..export.rosbag import BagRun
    from ..grid.progress import Progress
    from ..robot import Robot
    from ..runs.cluster import Cluster
    from ..runs.queries import QuerySolver
    from ..world import World

FIGURE_DPI = 120
# The picture formats a figure is written in, named by --out's suffix.
FIGURE_FORMATS = ("png", "svg", "pdf")
WORLD_HELP = (
    "world file: a triangle mesh (.stl, .obj, .ply, ...), a ROS map_server map (.yaml "
    "beside its image), a MovingAI map (.map; x = column, y = row from the top-left "
    "cell, a point robot) or a ROS bag (a rosbag2 folder, .mcap, .db3 or ROS 1 .bag: its "
    "last OccupancyGrid on --map-topic); default: the shipped ACE lab"
)
BAG_FIX = "choose another --bag or pass --force"
# A grid build shows a progress bar once it has taken this long (s), on a terminal.
BUILD_BAR_DELAY = 2.0
OUT_FIX = "choose another --out or pass --force"


def add_name_option(parser: argparse.ArgumentParser, named: str) -> None:
    """``--name``: the world's name in what the command writes."""
    parser.add_argument(
        "--name",
        default=None,
        help=f"the world's name for {named} (default: the world file's stem, or its "
        "folder's name when the stem is map, world or scene)",
    )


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
        choices=BAG_STORAGES,
        default=BAG_STORAGES[0],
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
    from ..world.ros_bag import require_rosbags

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
    from ..export.rosbag import write_bag
    from ..runs.staging import staged_folder

    with staged_folder(args.bag, args.force, BAG_FIX) as staging:
        counts = write_bag(
            staging, args.bag.name, run, storage=args.bag_storage, stamped=args.cmd_vel_stamped
        )
    topics = ", ".join(f"{topic} {count}" for topic, count in counts.items())
    print(f"bag         {args.bag} ({args.bag_storage}): {topics}")


def add_seed_option(parser: argparse.ArgumentParser, draws: str) -> None:
    """``--seed S``: the seed of ``draws``."""
    parser.add_argument(
        "--seed",
        type=int,
        default=DEFAULT_SEED,
        metavar="S",
        help=f"seed (1 to 2^32 - 1) of {draws}; the same command with the same seed writes "
        "the same results (default: %(default)s)",
    )


def add_planner_option(parser: argparse.ArgumentParser, default: str) -> None:
    """``--planner NAME``: one of the registered planners (``planners/registry.py``)."""
    parser.add_argument(
        "--planner",
        default=default,
        metavar="NAME",
        help=f"one of {', '.join(planner_names())} (default: %(default)s)",
    )


def add_objective_options(parser: argparse.ArgumentParser, one_planner: bool) -> None:
    """``--objective`` and ``--weight``: what the planners optimise, how greedily (of one
    ``--planner``, or of a study's planners)."""
    parser.add_argument(
        "--objective",
        default="length",
        metavar="NAME",
        help="what the planners optimise: length (path length) or clearance[:RADIUS,SCALE], "
        "a cost that rises near obstacles as Nav2's inflation layer's (RADIUS its inflation "
        f"radius in m, default {ObjectiveChoice().inflation_radius:g}; SCALE its cost scaling "
        f"factor in 1/m, default {ObjectiveChoice().cost_scaling_factor:g}; e.g. "
        "clearance:0.6,3.0), which OMPL's planners optimise too (default: %(default)s)",
    )
    weighted = ", ".join(weighted_planners())
    whose = (
        f"of the planner, if it takes one ({weighted}; another refuses any weight but 1)"
        if one_planner
        else f"of the planners that take one ({weighted}; the others search as always)"
    )
    parser.add_argument(
        "--weight",
        type=float,
        default=1.0,
        metavar="W",
        help=f"heuristic weight (>= 1) {whose}: a path costs at most W times the optimum, "
        "found with fewer expanded nodes (default: %(default)g, optimal)",
    )


def objective_option(args: argparse.Namespace) -> ObjectiveChoice:
    """The objective ``--objective`` names (GridplanInputError for another)."""
    return ObjectiveChoice.parse(args.objective)


def add_cache_option(parser: argparse.ArgumentParser) -> None:
    """``--no-cache``: build every validity grid anew, neither reading nor writing the
    disk cache."""
    parser.add_argument(
        "--no-cache",
        action="store_true",
        help="build every validity grid anew: neither read nor write the disk cache of "
        f"grids (the same as {NO_CACHE_VARIABLE}=1; default: grids are kept in the user's "
        "cache folder and read back by every later run on the same world and grid)",
    )


def apply_cache_option(args: argparse.Namespace) -> None:
    """Turn the grid cache off in this process and the Dask workers it starts, if
    ``--no-cache`` was given."""
    import os

    if getattr(args, "no_cache", False):
        os.environ[NO_CACHE_VARIABLE] = "1"


@contextlib.contextmanager
def build_bar(total: int) -> Iterator[Progress]:
    """A progress bar on stderr for a grid build of ``total`` cells, drawn only when
    stderr is a terminal and the build has lasted BUILD_BAR_DELAY seconds."""
    from tqdm import tqdm

    with tqdm(
        total=total, unit="cell", unit_scale=True, desc="building the grid", leave=False,
        delay=BUILD_BAR_DELAY, disable=None,
    ) as bar:  # fmt: skip

        def progress(done: int, _: int) -> None:
            bar.update(done - bar.n)

        yield progress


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
    from ..runs.cluster import Cluster

    return Cluster(workers=args.workers, scheduler=args.scheduler)


def load_world_option(args: argparse.Namespace) -> World:
    """The world named by ``--world`` (the lab when absent; a ROS bag's map on
    ``--map-topic``), named ``--name`` if given."""
    from ..world import load_world

    world = load_world(args.world, allow_unknown=args.allow_unknown, map_topic=args.map_topic)
    name = getattr(args, "name", None)
    if name is not None:
        if not name.strip() or "/" in name:
            raise GridplanInputError(f"--name {name!r} must be a plain name (no /)")
        world.name = name
    return world


def scenario_file(args: argparse.Namespace, world: World) -> Path | None:
    """``--scenarios``, else the scenario file beside the world file, else None."""
    from ..world import own_scenarios

    return args.scenarios if args.scenarios is not None else own_scenarios(world.source)


def describe_world(world: World) -> str:
    """One line about the world: a map's own description, else a mesh's floor."""
    from ..world import OccupancyWorld, floor_text

    if isinstance(world, OccupancyWorld):
        return world.describe()
    return f"mesh {world.name!r}: floor {floor_text(world)}"


def parse_point(text: str | None, what: str) -> Point | None:
    """``X,Y`` as a point, or None when the option was not given."""
    if text is None:
        return None
    return point(text.split(","), f"{what} (give X,Y, e.g. 1.5,2)")


def figure_path(out: Path | None, name: str, default_folder: Path) -> Path:
    """The file a figure goes to: ``--out`` if it names a file of one of FIGURE_FORMATS,
    ``<out>/<name>.png`` if it names a folder (one that exists, or a path without a
    suffix), ``<default_folder>/<name>.png`` without ``--out``. Any other suffix is
    refused by name."""
    if out is None:
        return default_folder / f"{name}.png"
    if out.is_dir() or not out.suffix:
        return out / f"{name}.png"
    if out.suffix.lower().lstrip(".") not in FIGURE_FORMATS:
        raise GridplanInputError(
            f"--out {out}: a figure is written as {', '.join(f'.{f}' for f in FIGURE_FORMATS)}"
            f", not {out.suffix}; give a file with one of these, or a folder"
        )
    return out


def output_folder(out: Path, writes: str) -> Path:
    """``--out`` of a command that writes a folder (``writes`` says what it holds): a
    path that names a picture file is refused, since the folder would be named so."""
    if out.suffix.lower().lstrip(".") in FIGURE_FORMATS:
        raise GridplanInputError(
            f"--out {out} names a {out.suffix} file, but this command writes a folder "
            f"({writes}); give a folder, e.g. --out {out.with_suffix('')}"
        )
    return out


def save_figure(figure: Figure, path: Path, dpi: int = FIGURE_DPI) -> None:
    """Write a figure to ``path``, all or nothing, in the format its suffix names (one of
    FIGURE_FORMATS)."""
    from ..runs.staging import staged_file

    with staged_file(path) as staging:
        figure.savefig(staging, dpi=dpi, format=path.suffix.lower().lstrip("."))


def add_query_run_options(parser: argparse.ArgumentParser, planner: str) -> None:
    """What a command planning one query takes: the query, the world (its scenario file
    and map topic), ``--planner`` (default ``planner``), ``--objective`` and ``--weight``."""
    add_query_options(parser)
    add_world_options(
        parser,
        "scenario file for --case: YAML (name: {start: [x, y], goal: [x, y]}) or a "
        "MovingAI .scen (default: scenarios.yaml beside the world file, or X.map.scen "
        "beside X.map)",
    )
    add_map_topic_option(parser)
    add_planner_option(parser, planner)
    add_objective_options(parser, one_planner=True)
    add_cache_option(parser)


def add_run_output_options(parser: argparse.ArgumentParser, out: Path, writes: str) -> None:
    """``--out DIR`` (default ``out``; the folder holds ``writes``), ``--force``, the
    ``--bag`` options and ``--seed``: what a command planning one query writes."""
    parser.add_argument(
        "--out",
        type=Path,
        default=out,
        metavar="DIR",
        help=f"folder to write {writes} into; it must not exist yet unless --force "
        "(default: %(default)s)",
    )
    parser.add_argument(
        "--force", action="store_true", help="replace an existing --out folder (and --bag)"
    )
    add_bag_options(parser)
    add_seed_option(parser, "OMPL's random numbers (the path simplification, a sampling planner)")


def begin_query_run(args: argparse.Namespace, writes: str) -> None:
    """Before a command planning one query starts: OMPL's log cut to errors, its random
    numbers seeded with ``--seed``, and ``--out`` (to hold ``writes``) and ``--bag``
    refused now if they are to be, not after the planning."""
    from ompl import util as ou

    from ..problem import seed_ompl

    ou.setLogLevel(ou.LOG_ERROR)
    seed_ompl(args.seed)
    output_folder(args.out, writes)
    if args.out.exists() and not args.force:
        raise GridplanInputError(f"folder {args.out} already exists; {OUT_FIX}")
    check_bag_option(args)


def add_query_options(parser: argparse.ArgumentParser) -> None:
    """``--start``, ``--goal`` and ``--case``."""
    parser.add_argument(
        "--start",
        metavar="X,Y",
        help="start position in metres (cells on a MovingAI map), e.g. --start 1.5,2 or "
        "--start -1.5,-2",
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
    from ..world import load_scenarios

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


def query_solver(
    args: argparse.Namespace,
    world: World,
    robot: Robot,
    resolution: float,
    time_limit: float,
    safety_margin: float = 0.0,
) -> tuple[QuerySolver, Point, Point]:
    """The query of ``--start``/``--goal``/``--case`` and a solver for it: ``--planner``
    with ``--weight``, optimising ``--objective``."""
    from ..runs.queries import QuerySolver

    start, goal = query_points(args, world)
    solver = QuerySolver(
        world,
        robot,
        args.planner,
        resolution,
        time_limit,
        safety_margin=safety_margin,
        objective=objective_option(args),
        weight=args.weight,
    )
    return solver, start, goal


# Options whose value is a point, which may start with a minus sign.
POINT_OPTIONS = ("--start", "--goal")


def joined_points(argv: list[str]) -> list[str]:
    """``argv`` with ``--start -1.5,2`` written ``--start=-1.5,2``: argparse would read a
    value that starts with a minus sign and is not a plain number as an option."""
    joined: list[str] = []
    k = 0
    while k < len(argv):
        word, value = argv[k], argv[k + 1] if k + 1 < len(argv) else ""
        if word in POINT_OPTIONS and value[:1] == "-" and value[1:2] in (*"0123456789", "."):
            joined.append(f"{word}={value}")
            k += 2
        else:
            joined.append(word)
            k += 1
    return joined
