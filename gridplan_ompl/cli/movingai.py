"""``gridplan movingai``: every query of a MovingAI scenario file against its optimal length."""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from ..constants import CHUNK_QUERIES
from ..errors import GridplanInputError
from .options import (
    add_cache_option,
    add_cluster_options,
    add_planner_option,
    add_seed_option,
    cluster_option,
    describe_world,
)

if TYPE_CHECKING:
    from ..runs.queries import ChunkEvent, QueryResult
    from ..world import MovingAIQuery, OccupancyWorld

# Planners whose paths are optimal under the benchmark's rules (8-connected, no corner
# cutting). GridAStar cuts corners, JumpAStar jumps and the others take any angle, so
# their lengths may differ from the published ones: the report says so.
OPTIMAL_PLANNERS = ("ModifiedAStar", "JumpPointSearch")
DEFAULT_PLANNER = "ModifiedAStar"
DEFAULT_TIME_LIMIT = 10.0
# Mismatches listed one per line; the rest are counted.
MAX_LISTED = 20
CSV_COLUMNS = (
    "line", "start_x", "start_y", "goal_x", "goal_y", "optimal_length", "status", "solved",
    "length", "matches", "expanded_nodes", "planning_time",
)  # fmt: skip


NAME = "movingai"
HELP = "run every query of a MovingAI .scen file and compare with its optimal lengths"
DESCRIPTION = (
    "Plan every query of a MovingAI scenario file on its map (unit cells, "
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
    "to 2,360 long. Exits with status 0 only when every query matches."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``gridplan movingai``."""
    parser.add_argument("scenarios", type=Path, metavar="FILE.scen", help="MovingAI scenario file")
    parser.add_argument(
        "--map",
        type=Path,
        default=None,
        metavar="FILE.map",
        help="the map (default: X.map beside X.map.scen, else the map the queries name, "
        "looked up beside the scenario file)",
    )
    add_planner_option(parser, DEFAULT_PLANNER)
    add_cache_option(parser)
    parser.add_argument(
        "--time-limit",
        type=float,
        default=DEFAULT_TIME_LIMIT,
        metavar="S",
        help="seconds each query may take (default: %(default)g)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="FILE.csv",
        help="also write each query's result to FILE.csv (one row per line of the scenario "
        f"file: {', '.join(CSV_COLUMNS)}); the results are kept in .FILE.csv.partial beside "
        "it as they arrive, for --resume",
    )
    parser.add_argument(
        "--resume",
        action="store_true",
        help="continue the unfinished run of the same options for --out (left by Ctrl-C, a "
        "killed process, a failed task or a lost scheduler): keep the queries it solved and "
        "solve only the others",
    )
    add_seed_option(parser, "OMPL's random numbers (a sampling planner's)")
    add_cluster_options(parser, f"the queries, in contiguous chunks of {CHUNK_QUERIES}")


def run(args: argparse.Namespace) -> int:
    """Plan every query of the scenario file and report the verdicts; the exit status, 0
    only if every length matches."""
    from ompl import util as ou

    from ..runs.queries import solve_queries
    from ..world import load_movingai_map, load_movingai_queries
    from ..world.movingai import check_queries_fit, length_format, map_beside

    ou.setLogLevel(ou.LOG_ERROR)
    cluster = cluster_option(args)
    if args.resume and args.out is None:
        raise GridplanInputError(
            "--resume needs --out FILE.csv: an unfinished run is kept beside its output"
        )
    queries = load_movingai_queries(args.scenarios)
    map_file = args.map if args.map is not None else map_beside(args.scenarios, queries)
    world = load_movingai_map(map_file)
    check_queries_fit(queries, world)
    print(f"map         {describe_world(world)}")
    print(f"planner     {args.planner}, {len(queries)} queries from {args.scenarios}")

    def solve(todo: Sequence[MovingAIQuery], on_chunk: ChunkEvent | None) -> list[QueryResult]:
        return solve_queries(
            world, todo, args.planner, args.time_limit, on_chunk, args.seed, cluster
        )

    if args.out is None:
        results = solve(queries, None)
    else:
        results = _solved_and_written(args, world, queries, solve)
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


def _solved_and_written(
    args: argparse.Namespace,
    world: OccupancyWorld,
    queries: list[MovingAIQuery],
    solve: Callable[[Sequence[MovingAIQuery], ChunkEvent | None], list[QueryResult]],
) -> list[QueryResult]:
    """Every query's result, each chunk kept in the run's staging folder as it is solved
    (with --resume, those of an unfinished run are kept and not solved again), then
    written to ``--out`` all or nothing."""
    import csv

    from ..runs.staging import digest, resumable, staged_file, unfinished_run_folder
    from ..world import world_digest

    configuration = {
        "map": f"{world.name}, cells {world_digest(world)}",
        "queries": digest([(q.line, q.start, q.goal) for q in queries]),
        "--planner": args.planner,
        "--time-limit": repr(args.time_limit),
        "--seed": str(args.seed),
    }
    folder = unfinished_run_folder(args.out)
    with resumable(folder, configuration, args.resume, False, "query", "delete it") as run:
        done: dict[int, QueryResult] = dict(run.kept)  # by line
        todo = [query for query in queries if query.line not in done]
        if args.resume:
            print(
                f"resumed     {len(queries) - len(todo)} of {len(queries)} queries kept from "
                f"{folder}, {len(todo)} to solve"
            )

        def arrived(first: int, results: list[QueryResult]) -> None:
            solved = [
                (query.line, result) for query, result in zip(todo[first:], results, strict=False)
            ]
            run.add(*solved)
            done.update(solved)

        if todo:
            solve(todo, arrived)
        results = [done[query.line] for query in queries]
        with staged_file(args.out) as staging, staging.open("w", newline="") as file:
            writer = csv.writer(file)
            writer.writerow(CSV_COLUMNS)
            for query, result in zip(queries, results, strict=True):
                writer.writerow(_row(query, result))
    return results


def _row(query: MovingAIQuery, result: QueryResult) -> list[object]:
    """A query's CSV row: the published length as the file prints it, ours to 1e-8 (below
    every tolerance; ``matches`` is decided before rounding), the time to the microsecond."""
    return [
        query.line, *query.start, *query.goal, query.printed, result.status,
        int(result.solved), f"{result.length:.8f}",
        int(result.solved and query.matches(result.length)),
        "" if result.expanded is None else result.expanded, f"{result.planning_time:.6f}",
    ]  # fmt: skip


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
