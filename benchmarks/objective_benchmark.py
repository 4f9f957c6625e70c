"""The clearance objective on the lab's cases at 5 cm (issue 24's closing measurements):
the length-optimal and the clearance-optimal grid paths; our grid planners against
OMPL's RRT*, BIT* and AORRTC on the same ClearanceObjective object at 1, 5 and 30 s;
weighted A* at weights 1, 1.5 and 3; and the solve-time ratio of the clearance search
to the length search.

Run: python benchmarks/objective_benchmark.py   (about 6 minutes on 2 shared cores)
Costs are ``path.cost(objective).value()``, the objective's own number, with the
objective integrated along each motion at a diagonal move of the grid (``sqrt(2)`` x 5
cm, as the command line makes it: the grid planners' costs are then exact). Every path
is also costed after splitting each of its segments into pieces of at most
``DENSE_STEP`` ("dense cost"), to show what the coarser step leaves out. Clearance is
the distance from the robot's centre to the nearest obstacle: the FCL checker's
clearance (cylinder to mesh) plus the robot's radius, at every point of that split
path. Times are wall times of ``ss.solve``; the OMPL planners run once each (their time
is their limit), the grid planners' solve times are medians of interleaved warm solves.
"""

from __future__ import annotations

import itertools
import math
import statistics
import time

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from gridplan_ompl import ClearanceObjective, make_setup
from gridplan_ompl.batch_validity import clearances
from gridplan_ompl.planners.registry import grid_planners, make_planner, planner_entry

RESOLUTION = 0.05
CASES = ("case1", "case2", "case3")
LIMITS = (1.0, 5.0, 30.0)
WEIGHTS = (1.0, 1.5, 3.0)
WEIGHTED = ("GridAStar", "ModifiedAStar")
REPEATS = 15
DENSE_STEP = 0.01  # m: the longest piece of a path when it is costed densely
OMPL_PLANNERS = {"RRTstar": og.RRTstar, "kBITstar": og.BITstar, "AORRTC": og.AORRTC}
GRID_LIMIT = 30.0  # s: a grid planner's solve ends long before


def objective_planners() -> list[str]:
    """The registry's grid planners that optimise objectives other than path length."""
    return [name for name in grid_planners() if planner_entry(name).planner_class().weighs_cells]


def waypoints(path: og.PathGeometric) -> np.ndarray:
    """(K, 2) states of ``path``."""
    return np.array(
        [[path.getState(k)[0], path.getState(k)[1]] for k in range(path.getStateCount())]
    )


def split_path(si: ob.SpaceInformation, points: np.ndarray) -> og.PathGeometric:
    """The polyline through ``points`` with each segment cut into equal pieces of at most
    ``DENSE_STEP``."""
    pieces = [points[:1]]
    for a, b in itertools.pairwise(points):
        count = max(1, math.ceil(np.linalg.norm(b - a) / DENSE_STEP))
        pieces.append(a + np.outer(np.arange(1, count + 1) / count, b - a))
    path = og.PathGeometric(si)
    state = si.allocState()
    for x, y in np.concatenate(pieces).tolist():
        state[0], state[1] = x, y
        path.append(state)
    return path


class Measured:
    """A solution path's figures: length, least centre clearance, the objective's cost
    and its dense cost."""

    def __init__(
        self, si: ob.SpaceInformation, path: og.PathGeometric, objective: ClearanceObjective
    ) -> None:
        points = waypoints(path)
        dense = split_path(si, points)
        self.states = len(points)
        self.length = path.length()
        self.cost = path.cost(objective).value()
        self.dense_cost = dense.cost(objective).value()
        centre = clearances(si, waypoints(dense), math.inf) + objective.inscribed
        self.clearance = float(centre.min())


def measured(ss: og.SimpleSetup, objective: ClearanceObjective) -> Measured | None:
    """The setup's exact solution path, measured (None where there is none)."""
    if not ss.haveExactSolutionPath():
        return None
    return Measured(ss.getSpaceInformation(), ss.getSolutionPath(), objective)


def solve(ss: og.SimpleSetup, planner: ob.Planner, seconds: float) -> tuple[str, float]:
    """(status, wall time) of one solve of ``planner`` from a cleared setup."""
    # The problem definition keeps an earlier planner's solutions: clear them first, then
    # set the planner (og.AORRTC's clear() before its setup() segfaults).
    ss.clear()
    ss.setPlanner(planner)
    started = time.perf_counter()
    status = ss.solve(seconds)
    return str(status), time.perf_counter() - started


def print_table(header: tuple[str, ...], rows: list[tuple]) -> None:
    print("| " + " | ".join(header) + " |")
    print("|" + " --- |" * len(header))
    for row in rows:
        print("| " + " | ".join(str(cell) for cell in row) + " |")


def optimal_paths(case: str, ss: og.SimpleSetup, clearance: ClearanceObjective) -> dict:
    """Item 1: ModifiedAStar's length-optimal and clearance-optimal paths (the first
    clearance solve on the grid computes its clearance field: its time is printed)."""
    si = ss.getSpaceInformation()
    rows, found = [], {}
    for label, objective in (
        ("length", ob.PathLengthOptimizationObjective(si)),
        ("clearance", clearance),
    ):
        ss.setOptimizationObjective(objective)
        planner = make_planner("ModifiedAStar", si, RESOLUTION)
        status, seconds = solve(ss, planner, GRID_LIMIT)
        if not ss.haveExactSolutionPath():
            rows.append((case, label, status, "", "", "", "", f"{seconds:.2f}"))
            continue
        found[label] = m = Measured(si, ss.getSolutionPath(), clearance)
        rows.append(
            (case, label, status, f"{m.length:.3f}", f"{m.clearance:.3f}", f"{m.cost:.3f}",
             f"{m.dense_cost:.3f}", f"{seconds:.2f}")
        )  # fmt: skip
    print_table(
        ("case", "objective optimised", "status", "length (m)", "min centre clearance (m)",
         "clearance cost", "dense cost", "first solve (s)"),
        rows,
    )  # fmt: skip
    return found


def against_ompl(case: str, ss: og.SimpleSetup, clearance: ClearanceObjective) -> None:
    """Item 2: our objective planners and OMPL's on the same ClearanceObjective object."""
    si = ss.getSpaceInformation()
    ss.setOptimizationObjective(clearance)
    ours: dict[str, tuple] = {}
    rows: list[tuple] = []
    for name in objective_planners():
        planner = make_planner(name, si, RESOLUTION)
        solve(ss, planner, GRID_LIMIT)  # warm: the graph and the clearance field are shared
        status, seconds = solve(ss, planner, LIMITS[0])
        ours[name] = (status, seconds, measured(ss, clearance))
    runs = [(name, f"{LIMITS[0]:g} (any)", *run) for name, run in ours.items()]
    for label, planner_class in OMPL_PLANNERS.items():
        for limit in LIMITS:
            status, seconds = solve(ss, planner_class(si), limit)
            runs.append((label, f"{limit:g}", status, seconds, measured(ss, clearance)))
    reference = ours["ModifiedAStar"][2]
    for label, limit, status, seconds, m in runs:
        if m is None or reference is None:
            rows.append((case, label, limit, status, f"{seconds:.3f}"))
            continue
        rows.append(
            (case, label, limit, status, f"{seconds:.3f}", m.states, f"{m.length:.3f}",
             f"{m.clearance:.3f}", f"{m.cost:.3f}", f"{m.dense_cost:.3f}",
             f"{m.cost / reference.cost:.4f}", f"{m.dense_cost / reference.dense_cost:.4f}")
        )  # fmt: skip
    print_table(
        ("case", "planner", "limit (s)", "status", "time (s)", "states", "length (m)",
         "min centre clearance (m)", "cost", "dense cost", "cost / ModifiedAStar's",
         "dense cost / ModifiedAStar's"),
        rows,
    )  # fmt: skip


def weighted(case: str, ss: og.SimpleSetup, clearance: ClearanceObjective) -> None:
    """Item 3: expansions and cost at weights 1, 1.5 and 3, each against weight 1."""
    si = ss.getSpaceInformation()
    rows = []
    for label, objective in (
        ("length", ob.PathLengthOptimizationObjective(si)),
        ("clearance", clearance),
    ):
        ss.setOptimizationObjective(objective)
        for name in WEIGHTED:
            first = None
            for weight in WEIGHTS:
                planner = make_planner(name, si, RESOLUTION, weight)
                status, _ = solve(ss, planner, GRID_LIMIT)
                if not ss.haveExactSolutionPath():
                    rows.append((case, label, name, f"{weight:g}", status))
                    continue
                stats = planner.stats
                first = first or stats
                rows.append(
                    (case, label, name, f"{weight:g}", status, stats.expanded,
                     f"{stats.expanded / first.expanded:.3f}", f"{stats.cost:.3f}",
                     f"{stats.cost / first.cost:.4f}")
                )  # fmt: skip
    print_table(
        ("case", "objective", "planner", "weight", "status", "expanded", "expanded / weight 1's",
         "cost", "cost / weight 1's"),
        rows,
    )  # fmt: skip


def search_times(case: str, ss: og.SimpleSetup, clearance: ClearanceObjective) -> None:
    """Item 4: the median warm solve of each objective, the two taken in turn."""
    si = ss.getSpaceInformation()
    objectives = {"length": ob.PathLengthOptimizationObjective(si), "clearance": clearance}
    rows = [(case, name, *solve_times(ss, name, objectives)) for name in objective_planners()]
    print_table(
        ("case", "planner", "length solve (ms)", "clearance solve (ms)", "ratio",
         "length search_time (ms)", "clearance search_time (ms)", "ratio",
         "path.cost(clearance) of its path (ms)", "clearance solve less it (ms)",
         "its ratio"),
        rows,
    )  # fmt: skip


def solve_times(ss: og.SimpleSetup, name: str, objectives: dict) -> tuple[str, ...]:
    """One planner's row of ``search_times``: median wall times of ``ss.solve`` and of
    the planner's ``search_time`` per objective, the two objectives taken in turn; and
    the median, over the clearance solves, of the time ``path.cost(clearance)`` takes on
    the solve's path just after it (the call the solve makes to report its cost)."""
    planner = make_planner(name, ss.getSpaceInformation(), RESOLUTION)
    ss.clear()
    ss.setPlanner(planner)
    wall: dict[str, list[float]] = {label: [] for label in (*objectives, "path.cost")}
    search: dict[str, list[float]] = {label: [] for label in objectives}

    def run(label: str) -> None:
        ss.setOptimizationObjective(objectives[label])
        ss.clear()
        started = time.perf_counter()
        ss.solve(ob.timedPlannerTerminationCondition(GRID_LIMIT))
        wall[label].append(time.perf_counter() - started)
        assert ss.haveExactSolutionPath(), (name, label)
        search[label].append(planner.stats.search_time)
        if label == "clearance":
            started = time.perf_counter()
            ss.getSolutionPath().cost(objectives[label])
            wall["path.cost"].append(time.perf_counter() - started)

    for label in objectives:  # the first solve after a change of objective warms up
        run(label)
    for _ in range(REPEATS):
        for label in objectives:
            run(label)
    # The warm-up solves are left out.
    w = {label: statistics.median(times[-REPEATS:]) for label, times in wall.items()}
    t = {label: statistics.median(times[-REPEATS:]) for label, times in search.items()}
    without = statistics.median(
        np.array(wall["clearance"][-REPEATS:]) - np.array(wall["path.cost"][-REPEATS:])
    )
    return (
        f"{w['length'] * 1e3:.1f}", f"{w['clearance'] * 1e3:.1f}",
        f"{w['clearance'] / w['length']:.2f}", f"{t['length'] * 1e3:.1f}",
        f"{t['clearance'] * 1e3:.1f}", f"{t['clearance'] / t['length']:.2f}",
        f"{w['path.cost'] * 1e3:.1f}", f"{without * 1e3:.1f}", f"{without / w['length']:.2f}",
    )  # fmt: skip


def main() -> None:
    ou.setLogLevel(ou.LOG_ERROR)
    started = time.perf_counter()
    for case in CASES:
        ss = make_setup(scenario=case)
        clearance = ClearanceObjective(
            ss.getSpaceInformation(), integration_step=math.sqrt(2.0) * RESOLUTION
        )
        print(f"\n## {case}: {clearance.description}, robot radius {clearance.inscribed:g} m\n")
        print("### Length-optimal and clearance-optimal paths (ModifiedAStar)\n")
        found = optimal_paths(case, ss, clearance)
        if len(found) < 2:
            print("\nNo path: the other measurements are left out for this case.")
            continue
        print("\n### Our planners against OMPL's on the clearance objective (one run each)\n")
        against_ompl(case, ss, clearance)
        print("\n### Weighted A*\n")
        weighted(case, ss, clearance)
        print(f"\n### Warm solve time, clearance against length (median of {REPEATS})\n")
        search_times(case, ss, clearance)
    print(f"\nTotal {time.perf_counter() - started:.0f} s.")


if __name__ == "__main__":
    main()
