"""The paper's Table I for the three grid planners, warm query speed against tcod's A*,
how promptly a solve ends (unreachable goal, tiny time limit), the validity cache, and
the cold start of a fresh process.

Run: python benchmarks/planner_benchmark.py   (needs the bench extra: pip install '.[bench]')
Speed figures are best-of-N on a shared machine, as ratios to a reference measured in the
same run. Grids are built, not loaded from the disk cache (the script sets
GRIDPLAN_NO_CACHE=1), except in the cold start's line that says so.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import tcod
from ompl import base as ob
from ompl import util as ou
from timing import best_of

from gridplan_ompl import GridAStar, JumpAStar, ModifiedAStar, load_robot, make_setup
from gridplan_ompl.planners import search

PAPER = {  # Table I: (# of nodes, path to goal, cost)
    "case2": {
        "GridAStar": (496, 49, 576),
        "ModifiedAStar": (504, 50, 590),
        "JumpAStar": (206, 24, 566),
    },
    "case3": {
        "GridAStar": (114, 39, 420),
        "ModifiedAStar": (121, 40, 426),
        "JumpAStar": (79, 20, 411),
    },
}
PLANNERS = (GridAStar, ModifiedAStar, JumpAStar)


def table_one(resolution: float, heuristic: str) -> list[str]:
    rows = []
    for case in ("case2", "case3"):
        ss = make_setup(scenario=case)
        si = ss.getSpaceInformation()
        expanded = {}
        for planner_class in PLANNERS:
            planner = planner_class(si, resolution=resolution, heuristic=heuristic)
            ss.setPlanner(planner)
            status = ss.solve(30.0)
            stats = planner.stats
            name = planner_class.__name__
            expanded[name] = stats.expanded
            paper = PAPER[case][name]
            length = ss.getSolutionPath().length() if ss.haveExactSolutionPath() else math.nan
            rows.append(
                f"| {case} | {resolution:g} | {heuristic} | {name} | {status} | {stats.expanded} "
                f"| {stats.path_steps} | {stats.grid_cost} | {length:.3f} | "
                f"{paper[0]} / {paper[1]} / {paper[2]} |"
            )
        ratio = expanded["JumpAStar"] / expanded["ModifiedAStar"]
        paper = PAPER[case]
        paper_vs_modified = paper["JumpAStar"][0] / paper["ModifiedAStar"][0]
        paper_vs_astar = paper["JumpAStar"][0] / paper["GridAStar"][0]
        rows.append(
            f"| {case} | {resolution:g} | {heuristic} | JumpAStar / ModifiedAStar expanded | "
            f"| {ratio:.2f} | | | | {paper_vs_modified:.2f} (paper's proposed / A*: "
            f"{paper_vs_astar:.2f}) |"
        )
    return rows


def warm_queries() -> None:
    """Our planner's solve and bare search kernel vs tcod on the same accepted grid."""
    ss = make_setup(scenario="case2")
    si = ss.getSpaceInformation()
    planner = ModifiedAStar(si, resolution=0.05)
    ss.setPlanner(planner)
    ss.solve(30.0)
    graph = planner.search_graph()
    spec = graph.spec
    cost = graph.accepted.astype(np.int8)
    rng = np.random.default_rng(5)
    cells = np.argwhere(graph.accepted)
    queries = [
        tuple(map(tuple, cells[rng.choice(len(cells), 2, replace=False)])) for _ in range(20)
    ]
    records = [
        search.Query(graph.node(start), graph.node(goal), search.OCTILE) for start, goal in queries
    ]

    def ours_solve():
        for start, goal in queries:
            set_cells(ss, spec, start, goal)
            ss.solve(ob.timedPlannerTerminationCondition(30.0))

    def ours_solve_seconds():
        # ss.solve(seconds >= 1) makes OMPL poll the time limit from a thread of its own.
        for start, goal in queries:
            set_cells(ss, spec, start, goal)
            ss.solve(30.0)

    state = search.SearchState(spec.cell_count)

    def ours_kernel():
        # As a solve does: the search arrays reused, only the last search's entries reset.
        for query in records:
            state.reset()
            search.run_search(planner.expansion_rule, graph.arrays, query, state.arrays, 10**9)

    def reference():
        for start, goal in queries:
            tcod.path.AStar(cost, diagonal=1.41).get_path(*start, *goal)

    ours_solve()  # warm: numba loaded, validity cached
    t_solve, t_seconds, t_kernel, t_tcod = (
        best_of(5, ours_solve),
        best_of(5, ours_solve_seconds),
        best_of(5, ours_kernel),
        best_of(5, reference),
    )
    n = len(queries)
    print(f"\nWarm queries across the lab at 5 cm ({n} random pairs of free cells), best of 5:")
    print(f"  tcod.path.AStar(diagonal=1.41): {t_tcod / n * 1e3:.2f} ms per query")
    print(
        f"  search kernel alone:            {t_kernel / n * 1e3:.2f} ms per query "
        f"({t_kernel / t_tcod:.2f}x tcod)"
    )
    print(
        f"  ss.solve(ptc), ModifiedAStar:   {t_solve / n * 1e3:.2f} ms per query "
        f"({t_solve / t_tcod:.2f}x tcod)"
    )
    print(
        f"  ss.solve(30.0), ModifiedAStar:  {t_seconds / n * 1e3:.2f} ms per query "
        f"({t_seconds / t_tcod:.2f}x tcod; OMPL's time-limit thread included)"
    )


def set_cells(ss, spec, start, goal) -> None:
    si = ss.getSpaceInformation()
    a, b = si.allocState(), si.allocState()
    a[0], a[1] = spec.centre(*start)
    b[0], b[1] = spec.centre(*goal)
    ss.clear()
    ss.setStartAndGoalStates(a, b)


CLOSET = (13.72, 8.27)  # free, but behind the closet's closed door


def prompt_endings() -> None:
    """Wall time of solves that must end early, as ratios to a reference from this run."""
    start = (1.6, 7.3)
    ss = make_setup(start=start, goal=CLOSET)
    si = ss.getSpaceInformation()
    planners = [planner_class(si, resolution=0.05) for planner_class in PLANNERS]
    for planner in planners:
        ss.setPlanner(planner)
        ss.solve(30.0)  # builds the validity grid

    # tcod's A* exhausting the same accepted cells (the same for the three planners here).
    cost = planners[0].search_graph().accepted.astype(np.int8)
    low = np.array(si.getStateSpace().getBounds().low)
    start_cell, goal_cell = (((np.array(p) - low) // 0.05).astype(int) for p in (start, CLOSET))
    t_tcod = best_of(
        3, lambda: tcod.path.AStar(cost, diagonal=1.41).get_path(*start_cell, *goal_cell)
    )
    print(f"\nUnreachable goal (the closet), warm, best of 3; tcod's A*: {t_tcod * 1e3:.1f} ms")
    for planner in planners:
        ss.setPlanner(planner)

        def solve():
            ss.clear()
            ss.solve(ob.timedPlannerTerminationCondition(30.0))

        t_ours = best_of(3, solve)
        print(
            f"  {planner.getName():14s} {t_ours * 1e3:6.1f} ms ({t_ours / t_tcod:.2f}x tcod), "
            f"{planner.stats.expanded} expanded"
        )

    ss = make_setup(scenario="case2")
    si = ss.getSpaceInformation()
    ss.setStateValidityChecker(OneByOne(si, ss.getStateValidityChecker()))
    ss.setPlanner(ModifiedAStar(si, resolution=0.01))  # 1450 x 910
    limit = 0.01

    def tiny_limit():
        ss.clear()
        ss.solve(limit)

    t_limit = best_of(3, tiny_limit)
    print(
        f"\nTime limit {limit * 1e3:.0f} ms on a 1 cm grid of a checker without batch queries "
        f"(validity grid unfinished, decided as the search goes): solve returns after "
        f"{t_limit * 1e3:.1f} ms, {t_limit / limit:.1f}x the limit (best of 3)"
    )

    ss = make_setup(scenario="case3")
    si = ss.getSpaceInformation()
    ss.setPlanner(JumpAStar(si))
    first = best_of(1, ss.setup)  # the kernels are loaded already: the grid's build
    ss.solve(10.0)
    ss.clear()
    ss.setPlanner(JumpAStar(si))
    again = best_of(1, ss.setup)
    print(
        f"Validity grid of case3 at 5 cm: {first * 1e3:.0f} ms to build in setup(), "
        f"{again * 1e3:.3f} ms for a new planner's setup() after clear() (shared; "
        f"{first / max(again, 1e-9):.0f}x less)"
    )


class OneByOne(ob.StateValidityChecker):
    """Another checker's answers through isValid alone: without batch queries, a planner
    decides its grid as the search reaches it, within the solve's time limit."""

    def __init__(self, si: ob.SpaceInformation, answers: ob.StateValidityChecker) -> None:
        super().__init__(si)
        self.answers = answers

    def isValid(self, state: ob.State) -> bool:
        return self.answers.isValid(state)


COLD = """
import time
started = time.perf_counter()
from gridplan_ompl import JumpAStar, make_setup
ss = make_setup(scenario="case2")
ss.setPlanner(JumpAStar(ss.getSpaceInformation(), resolution=0.05))
print(ss.solve(10.0), round(time.perf_counter() - started, 3))
"""


def cold_start() -> None:
    """Fresh processes solving case2: with the disk cache off (the grid built), and with
    a cache that the first of them filled (the grid loaded)."""
    with tempfile.TemporaryDirectory() as cache:
        environments = {
            "grid built (GRIDPLAN_NO_CACHE=1)": os.environ,
            "grid from the disk cache": {
                **{k: v for k, v in os.environ.items() if k != "GRIDPLAN_NO_CACHE"},
                "GRIDPLAN_CACHE_DIR": cache,
            },
        }
        subprocess.run(  # fills the cache
            [sys.executable, "-c", COLD],
            env=environments["grid from the disk cache"],
            check=True,
            capture_output=True,
        )
        print(
            "\nCold: fresh process imports, builds the lab setup and solves case2 with JumpAStar:"
        )
        for label, environment in environments.items():
            times = []
            for _ in range(3):
                started = time.perf_counter()
                run = subprocess.run(
                    [sys.executable, "-c", COLD],
                    capture_output=True,
                    text=True,
                    check=True,
                    env=environment,
                )
                times.append(time.perf_counter() - started)
                last = run.stdout.strip().splitlines()[-1]
            print(
                f"  {label}: best wall time {min(times):.2f} s (of "
                f"{', '.join(f'{t:.2f}' for t in times)}); in-process part of the last run: {last}"
            )


def main() -> None:
    os.environ["GRIDPLAN_NO_CACHE"] = "1"
    ou.setLogLevel(ou.LOG_WARN)
    diameter = 2 * load_robot().radius
    print(
        "| case | cell (m) | heuristic | planner | status | expanded | path steps | grid cost "
        "| length (m) | paper: nodes / steps / cost |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for resolution in (0.05, diameter):
        for heuristic in ("octile", "paper"):
            print("\n".join(table_one(resolution, heuristic)))
    warm_queries()
    prompt_endings()
    cold_start()


if __name__ == "__main__":
    main()
