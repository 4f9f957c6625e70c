"""``gridplan movingai``: every query of a MovingAI scenario file against its optimal length."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from .options import (
    add_cluster_options,
    add_planner_option,
    add_seed_option,
    cluster_option,
    describe_world,
)

if TYPE_CHECKING:
    from ..queries import QueryResult
    from ..world import MovingAIQuery

# Planners whose paths are optimal under the benchmark's rules (8-connected, no corner
# cutting). GridAStar cuts corners, JumpAStar jumps and the others take any angle, so
# their lengths may differ from the published ones: the report says so.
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
        "report how many path lengths match the published optimal length, the mismatches, "
        "and the time per query. A length matches when |ours - published| is at most the "
        "tolerance of the file's own precision, stated in the report: half a unit in the "
        "last printed digit, plus the most the generator's sum can be off (files of fixed "
        "decimals, the city maps: double precision with sqrt(2) taken as 1.414213562, "
        "3.7e-10 short per diagonal; %g files, the dao maps: a float32 running sum, off "
        "by at most 2^-24 x L (L + 1) / 2 on a path of length L), plus the most our own "
        "float64 sum can be: at most 1.1e-7 on the city map Boston_0_256, 1e-3 on the dao "
        "map den312d, below 0.172 (three straight moves for two diagonals) on paths up "
        "to 2,360 long. Exits with status 0 only when every query matches.",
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
    add_seed_option(movingai, "OMPL's random numbers (a sampling planner's)")
    add_cluster_options(movingai, "the queries, in one contiguous chunk per worker")


def run(args: argparse.Namespace) -> int:
    import functools

    from ompl import util as ou

    from ..queries import solve_queries, solve_queries_on
    from ..world import load_movingai_map, load_movingai_queries
    from ..world.movingai import check_queries_fit, length_format, map_beside

    ou.setLogLevel(ou.LOG_ERROR)
    cluster = cluster_option(args)
    queries = load_movingai_queries(args.scenarios)
    map_file = args.map if args.map is not None else map_beside(args.scenarios, queries)
    world = load_movingai_map(map_file)
    check_queries_fit(queries, world)
    print(f"map         {describe_world(world)}")
    print(f"planner     {args.planner}, {len(queries)} queries from {args.scenarios}")
    if cluster is None:
        results = solve_queries(world, queries, args.planner, args.time_limit, args.seed)
    else:
        load = functools.partial(load_movingai_map, map_file.resolve())
        results = solve_queries_on(cluster, load, queries, args.planner, args.time_limit, args.seed)
    pairs = list(zip(queries, results, strict=True))
    matches = [result.solved and query.matches(result.length) for query, result in pairs]
    mismatches = [pair for pair, match in zip(pairs, matches, strict=True) if not match]
    lengths = length_format([query.printed for query in queries])
    tolerances = [query.tolerance for query in queries]
    print(f"published   {lengths.describe()}")
    print(
        f"tolerance   {min(tolerances):.2g} to {max(tolerances):.2g}: half a unit in the last "
        "printed digit + the most that sum and ours can be off"
    )
    differences = [
        abs(result.length - query.optimal_length)
        for (query, result), match in zip(pairs, matches, strict=True)
        if match
    ]
    largest = f" (largest |ours - published| {max(differences):.3g})" if differences else ""
    print(
        f"matching    {len(differences)} of {len(queries)} lengths match the published "
        f"optimal length{largest}"
    )
    if args.planner not in OPTIMAL_PLANNERS:
        print(
            f"            ({args.planner} is not optimal under the benchmark's rules; "
            f"{' and '.join(OPTIMAL_PLANNERS)} are)"
        )
    for query, result in mismatches[:MAX_LISTED]:
        print(f"  {_mismatch(query, result)}")
    if len(mismatches) > MAX_LISTED:
        print(f"  ... and {len(mismatches) - MAX_LISTED} more mismatches")
    times = [result.planning_time for result in results]
    print(
        f"time        {sum(times) / len(times) * 1e3:.3f} ms per query (mean; the first "
        f"query, which builds the search graph, took {times[0] * 1e3:.1f} ms)"
    )
    return 1 if mismatches else 0


def _mismatch(query: MovingAIQuery, result: QueryResult) -> str:
    """One line: the query, both lengths to 8 decimals, their difference and the tolerance."""
    where = (
        f"line {query.line}: ({query.start[0]}, {query.start[1]}) -> "
        f"({query.goal[0]}, {query.goal[1]})"
    )
    published = f"published {query.optimal_length:.8f} (printed {query.printed})"
    if not result.solved:
        return f"{where}: no path ({result.status}), {published}"
    return (
        f"{where}: ours {result.length:.8f}, {published}, ours - published "
        f"{result.length - query.optimal_length:+.3g}, tolerance {query.tolerance:.2g}"
    )
