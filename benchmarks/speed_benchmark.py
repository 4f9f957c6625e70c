"""Issue 13's figures: first solve, second planner instance and warm solve at 5 cm and 1 cm,
warm queries against tcod's A*, peak memory and the cold start of a fresh process.

Run: python benchmarks/speed_benchmark.py [--quick] [--baseline DIR]
(needs the bench extra for tcod). ``--baseline DIR`` measures a second checkout of the
package (e.g. ``git worktree add DIR <commit>``) beside this one, interleaved, in the same
run: each figure is then "before -> after".

Every figure comes from a fresh process, with the disk cache of grids off
(GRIDPLAN_NO_CACHE=1). A first-solve process has already loaded the compiled search
through a coarse solve of another case, so its first solve is the validity grid (built
by setup(), which SimpleSetup's solve calls), the motion checks and the search. Speed
figures are the best of several repeats on a shared machine; tcod's A* and a process
importing only numpy, fcl and ompl are measured in the same run beside them, as is
OMPL's own overhead per solve (a trivial Python planner that spins as long as a grid
solve takes).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

PLANNERS = ("GridAStar", "ModifiedAStar", "JumpAStar")

PRELUDE = """
import json, resource, sys, time
from ompl import util as ou
ou.setLogLevel(ou.LOG_WARN)
"""

FIRST_SOLVE = (
    PRELUDE
    + """
import gridplan_ompl
from gridplan_ompl import make_setup

name, resolution = sys.argv[1], float(sys.argv[2])
planner_class = getattr(gridplan_ompl, name)

def timed_solve(ss):
    # (wall, CPU) seconds: the CPU time is what a loaded machine does not inflate.
    wall, cpu = time.perf_counter(), time.process_time()
    ss.solve(30.0)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    assert ss.haveExactSolutionPath()
    return wall, cpu

def main():
    coarse = make_setup(scenario="case3")
    coarse.setPlanner(planner_class(coarse.getSpaceInformation(), resolution=0.2))
    coarse.solve(30.0)
    ss = make_setup(scenario="case2")
    si = ss.getSpaceInformation()
    ss.setPlanner(planner_class(si, resolution=resolution))
    first = timed_solve(ss)
    second, warm = [], []
    for _ in range(5):
        ss.clear()
        ss.setPlanner(planner_class(si, resolution=resolution))
        second.append(timed_solve(ss))
        ss.clear()
        warm.append(timed_solve(ss))
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    figures = {"first": first[0], "first_cpu": first[1], "peak_mb": peak}
    for label, times in (("second", second), ("warm", warm)):
        figures[label] = min(wall for wall, _ in times)
        figures[label + "_cpu"] = min(cpu for _, cpu in times)
    print(json.dumps(figures))

main()
"""
)

ALL_PLANNERS_MEMORY = (
    PRELUDE
    + """
from gridplan_ompl import GridAStar, JumpAStar, ModifiedAStar, make_setup

def main():
    ss = make_setup(scenario="case2")
    si = ss.getSpaceInformation()
    resolution = float(sys.argv[1])
    planners = [cls(si, resolution=resolution) for cls in (GridAStar, ModifiedAStar, JumpAStar)]
    for planner in planners:
        ss.clear()
        ss.setPlanner(planner)
        ss.solve(30.0)
        assert ss.haveExactSolutionPath()
    print(json.dumps({"peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))

main()
"""
)

WARM_AGAINST_TCOD = (
    PRELUDE
    + """
import numpy as np
import tcod
from ompl import base as ob

import gridplan_ompl
from gridplan_ompl import make_setup
from gridplan_ompl.planners import search

QUERIES = 10

class TrivialPlanner(ob.Planner):
    # OMPL's own cost per solve: a Python planner that works (spins) for a given time,
    # as long as a grid solve, then adds a two-state path. ss.solve(seconds >= 1) runs a
    # time-limit thread that sleeps in 1 ms steps and is joined after the solve.
    def __init__(self, si, seconds):
        super().__init__(si, "Trivial")
        self.seconds = seconds

    def solve(self, ptc):
        from ompl import geometric as og
        ptc()
        end = time.perf_counter() + self.seconds
        while time.perf_counter() < end:
            pass
        pdef = self.getProblemDefinition()
        path = og.PathGeometric(self.getSpaceInformation())
        path.append(self.getPlannerInputStates().nextStart())
        path.append(pdef.getGoal().getState())
        pdef.addSolutionPath(path, False, 0.0, "Trivial")
        return ob.PlannerStatus(ob.PlannerStatus.EXACT_SOLUTION)

    def clear(self):
        super().clear()

def best_of(repeats, run, clock=time.perf_counter):
    times = []
    for _ in range(repeats):
        started = clock()
        run()
        times.append(clock() - started)
    return min(times) / QUERIES


def records_kernel(planner, graph, state, start_node, goal_node):
    # The kernel reading records (Graph, Query, SearchArrays), since the grid redesign.
    query = search.Query(start_node, goal_node, search.OCTILE)

    def kernel():
        for _ in range(QUERIES):
            state.reset()
            search.run_search(planner.expansion_rule, graph.arrays, query, state.arrays, 10**9)

    return kernel


def arrays_kernel(planner, graph, state, start_node, goal_node):
    # A baseline checkout from before the records: the kernel takes the arrays one by one.
    from gridplan_ompl.grid.directions import MOVE_COSTS, node_offsets

    ny = graph.spec.shape[1]
    offsets = node_offsets(ny)

    def kernel():
        nonlocal state
        for _ in range(QUERIES):
            if hasattr(state, "reset"):
                state.reset()
            else:
                state = search.SearchState(graph.spec.cell_count)
            marks = planner.query_marks(graph, start_node, goal_node)
            search.search_kernel(
                planner.expansion_rule, graph.move_ok, marks, offsets, MOVE_COSTS,
                start_node, goal_node, ny, search.OCTILE, 10**9, state.arrays,
            )

    return kernel


def solves(ss, condition):
    def run():
        for _ in range(QUERIES):
            ss.clear()
            ss.solve(condition())
    return run

def main():
    name, repeats = sys.argv[1], int(sys.argv[2])
    ss = make_setup(scenario="case2")
    si = ss.getSpaceInformation()
    planner = getattr(gridplan_ompl, name)(si, resolution=0.05)
    ss.setPlanner(planner)
    ss.solve(30.0)
    graph = planner.search_graph()
    # The search's own end cells (a path now joins the exact start and goal).
    cells = getattr(planner, "last_cells", None)
    cells = planner.last_path if cells is None else cells
    start = graph.spec.cell_of(*cells[0])
    goal = graph.spec.cell_of(*cells[-1])
    start_node, goal_node = graph.node(start), graph.node(goal)
    cost = graph.accepted.astype(np.int8)
    state = search.SearchState(graph.spec.cell_count)
    make_kernel = records_kernel if hasattr(search, "Query") else arrays_kernel
    kernel = make_kernel(planner, graph, state, start_node, goal_node)

    def reference():
        for _ in range(QUERIES):
            tcod.path.AStar(cost, diagonal=1.41).get_path(*start, *goal)

    seconds = solves(ss, lambda: 30.0)
    ptc = solves(ss, lambda: ob.timedPlannerTerminationCondition(30.0))
    kernel()
    seconds()
    figures = {}
    for _ in range(repeats):  # interleaved, so that load on the machine hits all alike
        runs = {"tcod": reference, "kernel": kernel, "seconds": seconds, "ptc": ptc}
        for label, run in runs.items():
            figures[label] = min(figures.get(label, 1e9), best_of(1, run))
            cpu = best_of(1, run, time.process_time)
            figures[label + "_cpu"] = min(figures.get(label + "_cpu", 1e9), cpu)
    ss.setPlanner(TrivialPlanner(si, figures["ptc"]))
    figures["trivial_seconds"] = best_of(repeats, solves(ss, lambda: 30.0))
    figures["trivial_ptc"] = best_of(
        repeats, solves(ss, lambda: ob.timedPlannerTerminationCondition(30.0))
    )
    print(json.dumps(figures))

main()
"""
)

COLD_START = """
import time
started = time.perf_counter()
from ompl import util as ou
ou.setLogLevel(ou.LOG_WARN)
from gridplan_ompl import JumpAStar, make_setup
ss = make_setup(scenario="case2")
ss.setPlanner(JumpAStar(ss.getSpaceInformation(), resolution=0.05))
ss.solve(30.0)
assert ss.haveExactSolutionPath()
print(time.perf_counter() - started)
"""

IMPORTS_ONLY = """
import time
started = time.perf_counter()
import numpy, fcl, ompl.base, ompl.geometric
print(time.perf_counter() - started)
"""


class Versions:
    """Runs a child script against this checkout and, if given, a baseline checkout."""

    def __init__(self, baseline: Path | None) -> None:
        self.labels = ["before", "after"] if baseline else ["now"]
        self.paths = [str(baseline), None] if baseline else [None]

    def run(self, script: str, *args: str, env: dict | None = None) -> list[tuple[str, float]]:
        """(stdout's last line, wall time of the process) per version, in label order."""
        return [child(script, *args, path=path, env=env) for path in self.paths]

    def best(self, repeats: int, script: str, *args: str) -> list[dict]:
        """Per version, the least value of every JSON key over ``repeats`` interleaved runs."""
        runs = [[] for _ in self.paths]
        for _ in range(repeats):
            for k, (line, _wall) in enumerate(self.run(script, *args)):
                runs[k].append(json.loads(line))
        return [{key: min(run[key] for run in version) for key in version[0]} for version in runs]


def child(script: str, *args: str, path: str | None, env: dict | None) -> tuple[str, float]:
    import time

    environment = dict(env or os.environ)
    environment["GRIDPLAN_NO_CACHE"] = "1"
    if path:
        environment["PYTHONPATH"] = path
    started = time.perf_counter()
    run = subprocess.run(
        [sys.executable, "-c", script, *args],
        capture_output=True,
        text=True,
        env=environment,
        cwd=tempfile.gettempdir(),  # not a checkout: its package would shadow PYTHONPATH's
        check=False,
    )
    wall = time.perf_counter() - started
    if run.returncode != 0:
        raise SystemExit(f"child process failed:\n{run.stderr}")
    return run.stdout.strip().splitlines()[-1], wall


def joined(values: list[float], form: str) -> str:
    return " -> ".join(format(v, form) for v in values)


def first_solves(versions: Versions, repeats: int) -> None:
    results = {}
    for resolution in (0.05, 0.01):
        for name in PLANNERS:
            results[resolution, name] = versions.best(repeats, FIRST_SOLVE, name, str(resolution))
    for clock, suffix in (("wall", ""), ("CPU", "_cpu")):
        print(
            f"\nCase 2, fresh process, compiled search loaded; {clock} ms, best of {repeats} "
            f"processes, second and warm best of 5 each ({' -> '.join(versions.labels)}):"
        )
        print("| grid | planner | first solve | second instance, first solve | warm solve "
              "| second / warm | peak RSS (MB) |")  # fmt: skip
        print("| --- | --- | --- | --- | --- | --- | --- |")
        for (resolution, name), best in results.items():
            first, second, warm = (
                [b[key + suffix] for b in best] for key in ("first", "second", "warm")
            )
            print(
                f"| {resolution * 100:g} cm | {name} "
                f"| {joined([v * 1e3 for v in first], '.0f')} "
                f"| {joined([v * 1e3 for v in second], '.1f')} "
                f"| {joined([v * 1e3 for v in warm], '.2f')} "
                f"| {joined([a / b for a, b in zip(second, warm, strict=True)], '.1f')}x "
                f"| {joined([b['peak_mb'] for b in best], '.0f')} |"
            )


def memory(versions: Versions, repeats: int) -> None:
    coarse = versions.best(repeats, ALL_PLANNERS_MEMORY, "0.05")
    fine = versions.best(repeats, ALL_PLANNERS_MEMORY, "0.01")
    print("\nPeak RSS of a process solving case 2 with all three planners on one setup (MB):")
    print(f"  5 cm: {joined([c['peak_mb'] for c in coarse], '.0f')}")
    print(f"  1 cm: {joined([f['peak_mb'] for f in fine], '.0f')}")
    growth = [f["peak_mb"] - c["peak_mb"] for c, f in zip(coarse, fine, strict=True)]
    print(f"  1 cm - 5 cm: {joined(growth, '.0f')}")


def warm_against_tcod(versions: Versions, repeats: int) -> None:
    best = {
        name: [json.loads(line) for line, _ in versions.run(WARM_AGAINST_TCOD, name, str(repeats))]
        for name in PLANNERS
    }
    for clock, suffix in (("wall", ""), ("CPU", "_cpu")):
        print(
            f"\nWarm case 2 at 5 cm, {clock} ms per query, best of {repeats} x 10 "
            f"({' -> '.join(versions.labels)}):"
        )
        print("| planner | tcod A* | kernel alone | kernel / tcod | ss.solve(30.0) | / tcod "
              "| ss.solve(ptc) | / tcod |")  # fmt: skip
        print("| --- | --- | --- | --- | --- | --- | --- | --- |")
        for name, figures in best.items():
            tcod, kernel, seconds, ptc = (
                [f[key + suffix] for f in figures] for key in ("tcod", "kernel", "seconds", "ptc")
            )

            def ratio(ours, tcod=tcod):
                return joined([a / b for a, b in zip(ours, tcod, strict=True)], ".2f")

            print(
                f"| {name} | {joined([t * 1e3 for t in tcod], '.2f')} "
                f"| {joined([k * 1e3 for k in kernel], '.2f')} | {ratio(kernel)}x "
                f"| {joined([v * 1e3 for v in seconds], '.2f')} | {ratio(seconds)}x "
                f"| {joined([v * 1e3 for v in ptc], '.2f')} | {ratio(ptc)}x |"
            )
    print(
        "  OMPL's own cost: a Python planner that spins as long as ss.solve(ptc) takes with"
        " the grid planner (wall ms per solve, ss.solve(30.0) / ss.solve(ptc)):"
    )
    for name, figures in best.items():
        seconds = [f["trivial_seconds"] * 1e3 for f in figures]
        ptc = [f["trivial_ptc"] * 1e3 for f in figures]
        print(f"    {name}: {joined(seconds, '.2f')} / {joined(ptc, '.2f')}")


def cold_start(versions: Versions, repeats: int) -> None:
    imports = min(child(IMPORTS_ONLY, path=None, env=None)[1] for _ in range(repeats))
    walls = [[wall for _, wall in versions.run(COLD_START)] for _ in range(repeats)]
    warm = [min(version) for version in zip(*walls, strict=True)]
    with tempfile.TemporaryDirectory() as empty:
        cold = [
            wall
            for _, wall in versions.run(COLD_START, env={**os.environ, "NUMBA_CACHE_DIR": empty})
        ]
    print(f"\nFresh process, wall time of the whole process, best of {repeats}:")
    print(f"  import numpy, fcl, ompl only:                       {imports:.2f} s")
    print(
        f"  import gridplan_ompl .. case 2 solved, warm numba cache, grid built: "
        f"{joined(warm, '.2f')} s "
        f"({joined([w / imports for w in warm], '.1f')}x)"
    )
    print(f"  the same with an empty numba cache (compiles): {joined(cold, '.2f')} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--baseline", type=Path, help="a checkout to measure beside this one")
    options = parser.parse_args()
    versions = Versions(options.baseline)
    repeats = 1 if options.quick else 3
    # Wall times on a loaded machine run long; the CPU-time tables are the steadier ones.
    print(f"load average before: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    first_solves(versions, repeats)
    memory(versions, repeats)
    warm_against_tcod(versions, 3 if options.quick else 9)
    cold_start(versions, repeats)
    print(f"load average after: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
