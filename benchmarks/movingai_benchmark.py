"""``gridplan movingai`` throughput: ModifiedAStar on the MovingAI maps against tcod's A*.

Run: python benchmarks/movingai_benchmark.py   (needs the bench extra: pip install '.[bench]')

Both answer every query of each scenario file under the benchmark's rules (8-connected,
diagonal sqrt(2), no corner cutting): ModifiedAStar through the same solver as ``gridplan
movingai`` (OMPL SimpleSetup, one query after another), tcod as a CustomGraph whose
diagonal edges exist only where both orthogonal neighbours are free, searched with its
octile heuristic (``references.py``). Queries per second are best-of-N (the three
measured in turn) on a shared machine, as ratios to tcod measured in the same run; "cold"
includes building the validity grid and the search graph, as one ``gridplan movingai`` run
does with ``--no-cache`` (the script sets GRIDPLAN_NO_CACHE=1, so that no run loads the
grid from the disk cache), "warm" reuses them.
"""

from __future__ import annotations

import os
from pathlib import Path

from ompl import util as ou
from references import TcodSearch, cell_path_length, tcod_graph
from timing import best_of

from gridplan_ompl import load_robot
from gridplan_ompl.runs.queries import QuerySolver, solve_queries
from gridplan_ompl.world import MovingAIQuery, load_movingai_map, load_movingai_queries

MAPS = Path(__file__).resolve().parent.parent / "tests" / "data" / "movingai"
REPEATS = 7


def tcod_lengths(search: TcodSearch, queries: list[MovingAIQuery]) -> list[float]:
    return [cell_path_length(search.path(q.start, q.goal)) for q in queries]


def measure(name: str) -> None:
    world = load_movingai_map(MAPS / f"{name}.map")
    queries = load_movingai_queries(MAPS / f"{name}.map.scen")
    solver = QuerySolver(world, load_robot(), "ModifiedAStar", 1.0, 30.0)
    reference = TcodSearch(tcod_graph(~world.grid.blocked))

    ours = [solver.solve(q.start, q.goal).length for q in queries]  # warms numba and the graph
    theirs = tcod_lengths(reference, queries)
    ours_wrong = sum(not q.matches(length) for q, length in zip(queries, ours, strict=True))
    theirs_wrong = sum(not q.matches(length) for q, length in zip(queries, theirs, strict=True))

    # Interleaved, so that a busy spell of the machine slows all three alike.
    runs = {
        "cold": lambda: solve_queries(world, queries, "ModifiedAStar", 30.0),
        "warm": lambda: [solver.solve(q.start, q.goal) for q in queries],
        "tcod": lambda: tcod_lengths(reference, queries),
    }
    times = {kind: [] for kind in runs}
    for _ in range(REPEATS):
        for kind, run in runs.items():
            times[kind].append(best_of(1, run))
    cold, warm, tcod_time = (min(times[kind]) for kind in ("cold", "warm", "tcod"))
    n = len(queries)
    print(f"\n{name}: {n} queries, {world.grid.shape[0]} x {world.grid.shape[1]} cells")
    print(
        f"  mismatches with the published optimal lengths: ours {ours_wrong}, tcod {theirs_wrong}"
    )
    print(f"  tcod CustomGraph A*:          {n / tcod_time:9.0f} queries/s")
    print(
        f"  ModifiedAStar, warm:          {n / warm:9.0f} queries/s "
        f"({tcod_time / warm:.3f}x tcod's throughput)"
    )
    print(
        f"  ModifiedAStar, cold (as one gridplan movingai run): {n / cold:9.0f} queries/s "
        f"({tcod_time / cold:.3f}x tcod's throughput)"
    )


def main() -> None:
    os.environ["GRIDPLAN_NO_CACHE"] = "1"
    ou.setLogLevel(ou.LOG_ERROR)
    print(f"Best of {REPEATS} passes over every query of each scenario file.")
    for name in ("arena", "den312d"):
        measure(name)


if __name__ == "__main__":
    main()
