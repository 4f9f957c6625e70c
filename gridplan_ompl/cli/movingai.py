"""``gridplan movingai``: every query of a MovingAI scenario file against its optimal length."""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

from ..queries import solve_queries, solve_queries_on
from ..world import load_movingai_map, load_movingai_queries
from ..world.movingai import check_queries_fit, map_beside
from .options import add_cluster_options, add_planner_option, cluster_option, describe_world

# Planners whose paths are optimal under the benchmark's rules (8-connected, no corner
# cutting): a mismatch from them is a failure. GridAStar cuts corners and JumpAStar
# jumps, so their lengths may differ from the published ones.
OPTIMAL_PLANNERS = ("ModifiedAStar", "JumpPointSearch")
DEFAULT_PLANNER = "ModifiedAStar"
DEFAULT_TIME_LIMIT = 10.0
# Mismatches listed one per line; the rest are counted.
MAX_LISTED = 20


def add_parser(commands: argparse._SubParsersAction) -> None:
    movingai = commands.add_parser(
        "movingai",
        help="run every query of a MovingAI .scen file and compare with its optimal lengths",
        description="Plan every query of a MovingAI scenario file on its map (unit cells, "
        "x = column, y = row from the top-left cell, a point robot, no corner cutting) and "
        "report how many path lengths match the published optimal length to the precision "
        "the file prints, the mismatches, and the time per query. Exits with status 1 if an "
        f"optimal planner ({', '.join(OPTIMAL_PLANNERS)}) mismatches any query.",
    )
    movingai.set_defaults(run=run)
    movingai.add_argument(
        "scenarios", type=Path, metavar="FILE.scen", help="MovingAI scenario file"
    )
    movingai.add_argument(
        "--map",
        type=Path,
        default=None,
        metavar="FILE.map",
        help="the map (default: X.map beside X.map.scen, else the map the queries name, "
        "looked up beside the scenario file)",
    )
    add_planner_option(movingai, DEFAULT_PLANNER)
    movingai.add_argument(
        "--time-limit",
        type=float,
        default=DEFAULT_TIME_LIMIT,
        metavar="S",
        help="seconds each query may take (default: %(default)g)",
    )
    add_cluster_options(movingai, "the queries, in one contiguous chunk per worker")


def run(args: argparse.Namespace) -> int:
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_ERROR)
    cluster = cluster_option(args)
    queries = load_movingai_queries(args.scenarios)
    map_file = args.map if args.map is not None else map_beside(args.scenarios, queries)
    world = load_movingai_map(map_file)
    check_queries_fit(queries, world)
    print(f"map         {describe_world(world)}")
    print(f"planner     {args.planner}, {len(queries)} queries from {args.scenarios}")
    if cluster is None:
        results = solve_queries(world, queries, args.planner, args.time_limit)
    else:
        load = functools.partial(load_movingai_map, map_file.resolve())
        results = solve_queries_on(cluster, load, queries, args.planner, args.time_limit)
    mismatches = [
        (query, result)
        for query, result in zip(queries, results, strict=True)
        if not (result.solved and query.matches(result.length))
    ]
    matching = len(queries) - len(mismatches)
    print(
        f"matching    {matching} of {len(queries)} lengths match the optimal length "
        "(to the precision the file prints)"
    )
    for query, result in mismatches[:MAX_LISTED]:
        found = f"length {result.length:.6g}" if result.solved else result.status
        print(
            f"  line {query.line}: ({query.start[0]}, {query.start[1]}) -> ({query.goal[0]}, "
            f"{query.goal[1]}): {found}, optimal {query.optimal_length:g}"
        )
    if len(mismatches) > MAX_LISTED:
        print(f"  ... and {len(mismatches) - MAX_LISTED} more mismatches")
    times = [result.planning_time for result in results]
    print(
        f"time        {sum(times) / len(times) * 1e3:.3f} ms per query (mean; the first "
        f"query, which builds the search graph, took {times[0] * 1e3:.1f} ms)"
    )
    return 1 if mismatches and args.planner in OPTIMAL_PLANNERS else 0
