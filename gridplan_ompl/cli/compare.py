"""``gridplan compare``: a planner-comparison study on the lab or any world."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from .options import (
    add_cache_option,
    add_cluster_options,
    add_objective_options,
    add_seed_option,
    add_world_options,
    cluster_option,
    objective_option,
    output_folder,
)

# --quick: runs per planner and case, seconds per run.
QUICK_RUNS, QUICK_TIME_LIMIT = 2, 1.0


def _names(text: str) -> tuple[str, ...]:
    return tuple(name.strip() for name in text.split(",") if name.strip())


NAME = "compare"
HELP = "benchmark the grid planners against OMPL's planners on the lab or any world"
DESCRIPTION = (
    "Run every planner on every case with ompl.tools.Benchmark and write "
    "OMPL logs, a Planner Arena database, table1.md and PNG figures to OUT/NAME."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``gridplan compare``."""
    from ..benchmark import DEFAULT_CASES, DEFAULT_PLANNERS, MAX_DEFAULT_CASES, StudyConfig

    defaults = StudyConfig()
    parser.add_argument(
        "--name",
        help="study name (default: the world's name: its file's stem, or its folder's name "
        "when the stem is map, world or scene; ace_lab for the lab)",
    )
    add_world_options(
        parser,
        "scenario file of the cases: YAML (name: {start: [x, y], goal: [x, y]}) or a "
        "MovingAI .scen (default: scenarios.yaml beside the world file, or X.map.scen "
        "beside X.map; a world without one needs --scenarios or --random-queries)",
    )
    parser.add_argument(
        "--random-queries",
        type=int,
        default=None,
        metavar="N",
        help="cases: N queries drawn at random (seeded by --seed), start and goal on free "
        "cells of the study's grid that the robot can move between; written to the study's "
        "scenarios.yaml",
    )
    add_seed_option(
        parser,
        "the random queries and OMPL's random numbers (sampling planners, path simplification)",
    )
    parser.add_argument(
        "--cases",
        type=_names,
        default=None,
        help=f"comma-separated scenario names (default: {','.join(DEFAULT_CASES)} on the "
        f"lab, every scenario of another world's file if it has at most {MAX_DEFAULT_CASES})",
    )
    parser.add_argument(
        "--planners",
        type=_names,
        default=DEFAULT_PLANNERS,
        help=f"comma-separated planners (default: {','.join(DEFAULT_PLANNERS)})",
    )
    parser.add_argument(
        "--runs",
        type=int,
        default=None,
        help=f"runs per planner and case (default {defaults.runs}, quick {QUICK_RUNS})",
    )
    parser.add_argument(
        "--time-limit",
        type=float,
        default=None,
        help=f"seconds per run (default {defaults.time_limit:g}, quick {QUICK_TIME_LIMIT:g})",
    )
    parser.add_argument(
        "--resolution",
        type=float,
        default=None,
        help="grid cell size of the grid planners in m (default: 0.05 on a mesh, a map's "
        "own cell size)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=defaults.out,
        help="folder that receives the study folder (default: %(default)s)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="a short study (2 runs of 1 s each) for a first look, under a minute",
    )
    parser.add_argument(
        "--force",
        action="store_true",
        help="replace an existing study folder (and, without --resume, start over from an "
        "unfinished study's staging folder)",
    )
    parser.add_argument(
        "--resume",
        action="store_true",
        help="continue the unfinished study of the same options in OUT/.NAME.partial (left by "
        "Ctrl-C, a killed process, a failed task or a lost scheduler): keep the tasks it "
        "finished and run only the missing ones",
    )
    parser.add_argument(
        "--simulate",
        action="store_true",
        help="also drive every solved run's trajectory in MuJoCo (tracking controller) and "
        "report the executed deviation and contacts in table1.md",
    )
    parser.add_argument(
        "--no-progress",
        action="store_true",
        help="do not draw the progress bar (drawn only when stderr is a terminal)",
    )
    add_objective_options(parser, one_planner=False)
    add_cache_option(parser)
    add_cluster_options(parser, "the study, one task per planner and experiment")


def run(args: argparse.Namespace) -> int:
    """Run the study the options describe, print its table and what it wrote; the exit status."""
    from ompl import util as ou

    from ..benchmark import StudyConfig, run_study

    ou.setLogLevel(ou.LOG_ERROR)
    output_folder(args.out, "the study folders")
    cluster = cluster_option(args)
    runs, time_limit = (
        (QUICK_RUNS, QUICK_TIME_LIMIT) if args.quick else (StudyConfig.runs, StudyConfig.time_limit)
    )
    config = StudyConfig(
        name=args.name,
        cases=args.cases,
        planners=args.planners,
        runs=runs if args.runs is None else args.runs,
        time_limit=time_limit if args.time_limit is None else args.time_limit,
        resolution=args.resolution,
        out=args.out,
        force=args.force,
        world=args.world,
        scenarios=args.scenarios,
        allow_unknown=args.allow_unknown,
        simulate=args.simulate,
        random_queries=args.random_queries,
        seed=args.seed,
        resume=args.resume,
        objective=objective_option(args),
        weight=args.weight,
    )
    started = time.perf_counter()
    result = run_study(config, show_progress=not args.no_progress, cluster=cluster)
    table = result.table.read_text()
    start = table.index("| case | planner")
    end = table.find("\n## ", start)
    print(table[start : end if end >= 0 else None].rstrip())
    if args.resume:
        print(f"\nTasks kept from the unfinished study: {result.kept}; run now: {result.ran}")
    print(f"\nStudy written to {result.folder} in {time.perf_counter() - started:.0f} s:")
    for path in (*result.logs, result.database, result.table, result.scenarios, *result.figures):
        print(f"  {path}")
    print(f"Open the database in Planner Arena: gridplan arena {result.database}")
    return 0
