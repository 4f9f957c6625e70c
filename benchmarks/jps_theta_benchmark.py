"""JumpPointSearch and ThetaStar against ModifiedAStar (and JPS against tcod's C A*), on
the lab cases at 5 cm and on every scenario line of the shipped MovingAI maps.

Run: python benchmarks/jps_theta_benchmark.py   (needs the bench extra: pip install '.[bench]')
Every figure is a ratio to ModifiedAStar (or tcod) measured in the same run; times are
best-of-N wall times on a shared machine.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import tcod
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou
from planner_benchmark import set_cells
from references import TcodSearch, tcod_graph
from timing import best_of_interleaved

from gridplan_ompl import (
    JumpPointSearch,
    ModifiedAStar,
    ThetaStar,
    load_robot,
    load_scenarios,
    make_setup,
    time_parameterize,
)
from gridplan_ompl.grid import GridSpec
from gridplan_ompl.planners import search
from gridplan_ompl.trajectory.inputs import path_points

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.support.gridworld import (
    MOVINGAI,
    array_setup,
    movingai_queries,
    read_movingai_map,
    turns,
)

REPEATS = 10
PLANNERS = {
    "ModifiedAStar": ModifiedAStar,
    "JumpPointSearch": JumpPointSearch,
    "ThetaStar (lazy)": ThetaStar,
    "ThetaStar (eager)": lambda si, resolution: ThetaStar(si, resolution=resolution, lazy=False),
}


def run_queries(ss, planner, queries, spec) -> list[tuple[float, int, int]]:
    """(length, turns, expanded) of each query; every path checked."""
    ss.setPlanner(planner)
    rows = []
    for start, goal in queries:
        set_cells(ss, spec, start, goal)
        assert ss.solve(ob.timedPlannerTerminationCondition(30.0)).getStatus() == (
            ob.PlannerStatus.EXACT_SOLUTION
        ), (type(planner).__name__, start, goal)
        path = ss.getSolutionPath()
        assert path.check()
        rows.append((path.length(), turns(path_points(path)), planner.stats.expanded))
    return rows


def solve_run(ss, planner, queries, spec) -> Callable[[], None]:
    """Every query solved through OMPL (``ss.solve`` with a plain termination condition)."""

    def run():
        ss.setPlanner(planner)
        for start, goal in queries:
            set_cells(ss, spec, start, goal)
            ss.solve(ob.timedPlannerTerminationCondition(30.0))

    return run


def kernel_run(si, planner, queries) -> Callable[[], None]:
    """Every query through the search kernel alone, on search arrays reset between
    queries as a solve resets them."""
    graph = planner.search_graph()
    if not graph.complete:  # a checker without batch queries: solves made ready what they read
        graph.make_all_ready(si)
    records = [
        search.Query(graph.node(start), graph.node(goal), planner._heuristic_kind)
        for start, goal in queries
    ]
    state = search.SearchState(graph.spec.cell_count)

    def run():
        for query in records:
            state.reset()
            outcome = search.run_search(
                planner.expansion_rule, graph.arrays, query, state.arrays, 10**9
            )
            assert outcome == search.FOUND

    return run


def tcod_runs(accepted: np.ndarray, queries) -> dict[str, Callable[[], None]]:
    """Every query through tcod's legacy A* (corner cutting allowed) and through tcod's
    Pathfinder as A* on our graph (no corner cutting: a diagonal needs both side cells)."""
    cost = accepted.astype(np.int8)
    reference = TcodSearch(tcod_graph(accepted))

    def legacy():
        for start, goal in queries:
            tcod.path.AStar(cost, diagonal=1.41).get_path(*start, *goal)

    def pathfinder():
        for start, goal in queries:
            reference.path(start, goal)

    return {
        "tcod.path.AStar (corner cutting)": legacy,
        "tcod Pathfinder A* (no corner cutting)": pathfinder,
    }


def compare(title: str, ss, resolution: float, queries, with_tcod: bool = False) -> None:
    """Print the table of ratios to ModifiedAStar (and JumpPointSearch's times against
    tcod's); all timed runs are interleaved."""
    si = ss.getSpaceInformation()
    planners = {name: make(si, resolution=resolution) for name, make in PLANNERS.items()}
    results, runs = {}, {}
    for name, planner in planners.items():
        ss.setPlanner(planner)
        ss.solve(30.0)  # builds and caches the graph
        spec = planner.search_graph().spec
        results[name] = np.array(run_queries(ss, planner, queries, spec))
        runs["solve", name] = solve_run(ss, planner, queries, spec)
        runs["kernel", name] = kernel_run(si, planner, queries)
    if with_tcod:
        accepted = planners["ModifiedAStar"].search_graph().accepted
        for label, run in tcod_runs(accepted, queries).items():
            runs["tcod", label] = run
    times = best_of_interleaved(REPEATS, runs)
    reference = results["ModifiedAStar"]
    print(f"\n### {title}: {len(queries)} queries\n")
    print(
        "| planner | expanded (total) | x ModifiedAStar | solve time x | kernel time x "
        "| length: mean ratio | max ratio | turns (total) | x ModifiedAStar |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, rows in results.items():
        ratios = rows[:, 0] / reference[:, 0]
        print(
            f"| {name} | {int(rows[:, 2].sum())} | {rows[:, 2].sum() / reference[:, 2].sum():.3f} "
            f"| {times['solve', name] / times['solve', 'ModifiedAStar']:.2f} "
            f"| {times['kernel', name] / times['kernel', 'ModifiedAStar']:.2f} "
            f"| {ratios.mean():.4f} | {ratios.max():.4f} | {int(rows[:, 1].sum())} "
            f"| {rows[:, 1].sum() / max(reference[:, 1].sum(), 1):.3f} |"
        )
    n = len(queries)
    print(
        "\nPer query (ms): "
        + ", ".join(
            f"{name} solve {times['solve', name] / n * 1e3:.3f} / kernel "
            f"{times['kernel', name] / n * 1e3:.3f}"
            for name in ("ModifiedAStar", "JumpPointSearch")
        )
    )
    for (kind, label), seconds in times.items():
        if kind == "tcod":
            print(
                f"- {label}: {seconds / n * 1e6:.1f} us per query; JumpPointSearch kernel "
                f"{times['kernel', 'JumpPointSearch'] / seconds:.2f}x, full ss.solve "
                f"{times['solve', 'JumpPointSearch'] / seconds:.2f}x"
            )


def movingai(name: str) -> None:
    free = read_movingai_map(MOVINGAI / f"{name}.map")
    queries = [(start, goal) for start, goal, _, _ in movingai_queries(name)]
    compare(f"MovingAI {name}", array_setup(free, *queries[0]), 1.0, queries, with_tcod=True)


def lab(case: str) -> None:
    ss = make_setup(scenario=case)
    si = ss.getSpaceInformation()
    robot = load_robot()
    print(f"\n### Lab {case} at 5 cm: path and trajectory per planner\n")
    print(
        "| planner | expanded | search_time (ms) | length (m) | turns | smooth duration (s) "
        "| after PathSimplifier: length (m) | duration (s) |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, make in PLANNERS.items():
        planner = make(si, resolution=0.05)
        ss.setPlanner(planner)
        ss.solve(30.0)
        ss.clear()
        times = []
        for _ in range(REPEATS):
            ss.clear()
            assert ss.solve(30.0).getStatus() == ob.PlannerStatus.EXACT_SOLUTION
            times.append(planner.stats.search_time)
        path = og.PathGeometric(ss.getSolutionPath())
        assert path.check()
        duration = time_parameterize(path, robot, mode="smooth", si=si).duration
        simplified = og.PathGeometric(path)
        og.PathSimplifier(si).simplifyMax(simplified)
        simple_duration = time_parameterize(simplified, robot, mode="smooth", si=si).duration
        print(
            f"| {name} | {planner.stats.expanded} | {min(times) * 1e3:.2f} | {path.length():.3f} "
            f"| {turns(path_points(path))} | {duration:.2f} | {simplified.length():.3f} "
            f"| {simple_duration:.2f} |"
        )


def main() -> None:
    ou.setLogLevel(ou.LOG_WARN)
    for name in ("arena", "den312d"):
        movingai(name)
    scenarios = load_scenarios()
    for case in ("case2", "case3"):
        ss = make_setup(scenario=case)
        spec = GridSpec.from_space(ss.getStateSpace(), 0.05)
        query = [(spec.cell_of(*scenarios[case].start), spec.cell_of(*scenarios[case].goal))]
        compare(f"Lab {case} at 5 cm (from the start's cell centre to the goal's)", ss, 0.05, query)
        lab(case)
    print("\nPathSimplifier (simplifyMax) shortcuts at random: its columns vary between runs.")


if __name__ == "__main__":
    main()
