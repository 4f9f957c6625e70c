"""Our per-run properties in an ompl.tools.Benchmark's results: what is recorded, and how.

OMPL hands the post-run event a copy of the run's properties, so writes to it are lost:
the extra properties are collected here and written into the benchmark's recorded
experiment once it has run, before its log is saved.
"""

from __future__ import annotations

import contextlib
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from ompl import base as ob
from ompl import tools as ot
from ompl import util as ou

from ..planners import GridPlanner
from ..robot import Robot
from ..trajectory import Trajectory, time_parameterize
from ..trajectory.inputs import path_points

# Extra per-run properties in OMPL's "name TYPE" form.
EXPANDED = "expanded nodes INTEGER"
GENERATED = "generated nodes INTEGER"
GRID_COST = "grid cost INTEGER"
PATH_STEPS = "path steps INTEGER"
VALIDITY_TIME = "validity time REAL"
SEARCH_TIME = "search time REAL"
GRAPH_STATES = "graph states INTEGER"
OBJECTIVE_COST = "objective cost REAL"
TRAJECTORY_DURATION = "trajectory duration REAL"
EXECUTED_DEVIATION = "executed deviation REAL"
EXECUTED_CONTACTS = "executed contacts INTEGER"

PlannerEvent = Callable[[ob.Planner], None]
# A trajectory driven in simulation: (largest deviation from its path in m, contacts).
ExecutedRun = Callable[[Trajectory], tuple[float, int]]


@dataclass
class RunRecorder:
    """Collects each run's extra properties, and each planner's first solution.

    Without a robot no trajectory is computed (and no ``trajectory duration`` recorded);
    with ``executed``, each trajectory is also driven in simulation and its ``executed
    deviation`` and ``executed contacts`` recorded.
    """

    robot: Robot | None = None
    executed: ExecutedRun | None = None
    runs: dict[str, list[dict[str, str]]] = field(default_factory=dict)
    paths: dict[str, np.ndarray] = field(default_factory=dict)  # simplified solutions
    grid_paths: dict[str, np.ndarray] = field(default_factory=dict)  # before simplification
    expanded_cells: dict[str, np.ndarray] = field(default_factory=dict)

    def post_run(self, planner: ob.Planner, _: ot.RunProperties) -> None:
        """Benchmark post-run event. Never raises: that would abort the whole benchmark."""
        name = planner.getName()
        properties: dict[str, str] = {}
        try:
            if isinstance(planner, GridPlanner):
                stats = planner.stats
                properties |= {
                    EXPANDED: str(stats.expanded),
                    GENERATED: str(stats.generated),
                    GRID_COST: str(stats.grid_cost),
                    PATH_STEPS: str(stats.path_steps),
                    VALIDITY_TIME: repr(stats.validity_time),
                    SEARCH_TIME: repr(stats.search_time),
                    GRAPH_STATES: str(stats.expanded),
                }
                if name not in self.expanded_cells and stats.expanded:
                    self.expanded_cells[name] = planner.expanded_cells()
                if name not in self.grid_paths and planner.last_path is not None:
                    self.grid_paths[name] = planner.last_path
            pdef = planner.getProblemDefinition()
            if pdef.hasExactSolution():
                path = pdef.getSolutionPath()
                if pdef.hasOptimizationObjective():
                    cost = path.cost(pdef.getOptimizationObjective()).value()
                    properties[OBJECTIVE_COST] = repr(cost)
                if name not in self.paths:
                    self.paths[name] = path_points(path)
                if self.robot is not None:
                    trajectory = time_parameterize(
                        path, self.robot, mode="smooth", si=planner.getSpaceInformation()
                    )
                    properties[TRAJECTORY_DURATION] = repr(trajectory.duration)
                    if self.executed is not None:
                        deviation, contacts = self.executed(trajectory)
                        properties[EXECUTED_DEVIATION] = repr(deviation)
                        properties[EXECUTED_CONTACTS] = str(contacts)
        except Exception:
            ou.OMPL_ERROR(f"recording the run of {name} failed: {traceback.format_exc()}")
        self.runs.setdefault(name, []).append(properties)

    def write_into(self, benchmark: ot.Benchmark) -> None:
        """Add the recorded properties to the benchmark's experiment (planners in order)."""
        experiment = benchmark.getRecordedExperimentData()
        planners = experiment.planners
        for planner_experiment, extra_runs in zip(planners, self.runs.values(), strict=True):
            runs = planner_experiment.runs
            for run, extra in zip(runs, extra_runs, strict=True):
                for key, value in extra.items():
                    run[key] = value
            planner_experiment.runs = runs
        experiment.planners = planners


def merged_recorder(parts: list[RunRecorder]) -> RunRecorder:
    """One recorder of the planners recorded by ``parts`` (in their order)."""
    merged = RunRecorder()
    for part in parts:
        merged.runs |= part.runs
        merged.paths |= part.paths
        merged.grid_paths |= part.grid_paths
        merged.expanded_cells |= part.expanded_cells
    return merged


def run_benchmark(
    benchmark: ot.Benchmark,
    request: ot.Request,
    robot: Robot | None = None,
    *,
    before_run: PlannerEvent | None = None,
    after_run: PlannerEvent | None = None,
    executed: ExecutedRun | None = None,
) -> RunRecorder:
    """``benchmark.benchmark(request)``, with our planners' statistics in every run.

    Each run of a grid planner gets ``expanded nodes``, ``generated nodes``, ``grid cost``,
    ``path steps``, ``validity time`` and ``search time``, and ``graph states`` holds its
    expanded-node count; every solved run of a problem with an objective gets its path's
    ``objective cost``; given a robot, every solved run also gets the ``trajectory
    duration`` of the smooth TOPP-RA trajectory along its solution. This replaces the
    benchmark's post-run event (and, with ``before_run``, its pre-run event);
    ``before_run(planner)`` and ``after_run(planner)`` are called around each run, the
    latter before the run is recorded. With ``executed`` (and a robot), every trajectory is
    also driven in simulation (see RunRecorder). Save the log afterwards, as usual.

    The request's memory limit holds in a process whose name has a space too (see
    _process_name_without_spaces).
    """
    recorder = RunRecorder(robot, executed)

    def post_run(planner: ob.Planner, run: ot.RunProperties) -> None:
        if after_run is not None:
            after_run(planner)
        recorder.post_run(planner, run)

    if before_run is not None:
        benchmark.setPreRunEvent(before_run)
    benchmark.setPostRunEvent(post_run)
    with _process_name_without_spaces():
        benchmark.benchmark(request)
    recorder.write_into(benchmark)
    return recorder


@contextlib.contextmanager
def _process_name_without_spaces() -> Iterator[None]:
    """While the block lasts, this process's name with its spaces made underscores.

    The memory limit of an OMPL Benchmark checks the process's memory use, which OMPL reads
    from /proc/self/stat split on whitespace. A space in the name (setproctitle names Dask's
    workers "dask worker [tcp://...]", pytest-xdist's "[pytest-xdist running] ...") shifts
    the fields: OMPL takes the virtual size (in bytes) for the resident set (in pages), so
    1 MB more address space reads as 4 GB more memory, and every run stops at once as a
    timeout.
    """
    comm = Path("/proc/self/comm")
    try:
        name = comm.read_text().rstrip("\n")
    except OSError:  # no /proc: OMPL reads the memory use another way
        yield
        return
    if not any(character.isspace() for character in name):
        yield
        return
    comm.write_text("".join("_" if character.isspace() else character for character in name))
    try:
        yield
    finally:
        comm.write_text(name)
