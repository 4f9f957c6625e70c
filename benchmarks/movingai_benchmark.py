"""``gridplan movingai`` throughput: ModifiedAStar on the MovingAI maps against tcod's A*.

Run: python benchmarks/movingai_benchmark.py   (needs the bench extra: pip install '.[bench]')

Both answer every query of each scenario file under the benchmark's rules (8-connected,
diagonal sqrt(2), no corner cutting): ModifiedAStar through the same solver as ``gridplan
movingai`` (OMPL SimpleSetup, one query after another), tcod as a CustomGraph whose
diagonal edges exist only where both orthogonal neighbours are free, searched with its
octile heuristic. Queries per second are best-of-N (the three measured in turn) on a
shared machine, as ratios to tcod measured in the same run; "cold" includes building the
search graph, as one ``gridplan movingai`` run does, "warm" reuses it.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import tcod
from ompl import util as ou
from timing import best_of

from gridplan_ompl import load_robot
from gridplan_ompl.grid.directions import DIRECTIONS
from gridplan_ompl.grid.moves import neighbour
from gridplan_ompl.queries import QuerySolver, solve_queries
from gridplan_ompl.world import MovingAIQuery, load_movingai_map, load_movingai_queries

MAPS = Path(__file__).resolve().parent.parent / "tests" / "data" / "movingai"
# tcod's costs are integers: a cardinal step costs 10000, a diagonal one 14142.
CARDINAL, DIAGONAL = 10_000, 14_142
REPEATS = 7


def tcod_graph(free: np.ndarray) -> tcod.path.CustomGraph:
    """The benchmark's graph over ``free[x, y]``: no diagonal past a blocked corner."""
    graph = tcod.path.CustomGraph(free.shape)
    cost = free.astype(np.int32)
    for di, dj in DIRECTIONS.tolist():
        if di != 0 and dj != 0:
            corner_free = neighbour(free, di, 0) & neighbour(free, 0, dj)
            graph.add_edge((di, dj), DIAGONAL, cost=cost, condition=corner_free)
        else:
            graph.add_edge((di, dj), CARDINAL, cost=cost)
    graph.set_heuristic(cardinal=CARDINAL, diagonal=DIAGONAL)
    return graph


def tcod_lengths(graph: tcod.path.CustomGraph, queries: list[MovingAIQuery]) -> list[float]:
    lengths = []
    for query in queries:
        finder = tcod.path.Pathfinder(graph)
        finder.add_root(query.start)
        steps = np.abs(np.diff(finder.path_to(query.goal), axis=0)).sum(axis=1)
        lengths.append(float((steps == 1).sum() + math.sqrt(2) * (steps == 2).sum()))
    return lengths


def measure(name: str) -> None:
    world = load_movingai_map(MAPS / f"{name}.map")
    queries = load_movingai_queries(MAPS / f"{name}.map.scen")
    first = queries[0]
    solver = QuerySolver(world, load_robot(), "ModifiedAStar", 1.0, 30.0, first.start, first.goal)
    graph = tcod_graph(~world.grid.blocked)

    ours = [solver.solve(q.start, q.goal).length for q in queries]  # warms numba and the graph
    theirs = tcod_lengths(graph, queries)
    ours_wrong = sum(not q.matches(length) for q, length in zip(queries, ours, strict=True))
    theirs_wrong = sum(not q.matches(length) for q, length in zip(queries, theirs, strict=True))

    # Interleaved, so that a busy spell of the machine slows all three alike.
    runs = {
        "cold": lambda: solve_queries(world, queries, "ModifiedAStar", 30.0),
        "warm": lambda: [solver.solve(q.start, q.goal) for q in queries],
        "tcod": lambda: tcod_lengths(graph, queries),
    }
    times = {kind: [] for kind in runs}
    for _ in range(REPEATS):
        for kind, run in runs.items():
            times[kind].append(best_of(1, run))
    cold, warm, reference = (min(times[kind]) for kind in ("cold", "warm", "tcod"))
    n = len(queries)
    print(f"\n{name}: {n} queries, {world.grid.shape[0]} x {world.grid.shape[1]} cells")
    print(
        f"  mismatches with the published optimal lengths: ours {ours_wrong}, tcod {theirs_wrong}"
    )
    print(f"  tcod CustomGraph A*:          {n / reference:9.0f} queries/s")
    print(
        f"  ModifiedAStar, warm:          {n / warm:9.0f} queries/s "
        f"({reference / warm:.3f}x tcod's throughput)"
    )
    print(
        f"  ModifiedAStar, cold (as one gridplan movingai run): {n / cold:9.0f} queries/s "
        f"({reference / cold:.3f}x tcod's throughput)"
    )


def main() -> None:
    ou.setLogLevel(ou.LOG_ERROR)
    print(f"Best of {REPEATS} passes over every query of each scenario file.")
    for name in ("arena", "den312d"):
        measure(name)


if __name__ == "__main__":
    main()
