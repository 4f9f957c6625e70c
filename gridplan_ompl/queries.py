"""Solving start-goal queries one after another on one world with a named planner.

``gridplan plan`` solves one query and ``gridplan movingai`` a whole scenario file this
way: one SimpleSetup and one planner for the world (a grid planner builds its search
graph on the first query and keeps it), each query solved under its own time limit. The
queries are solved in contiguous chunks of CHUNK_QUERIES, each reported as it is done (a
resumable run keeps it); on a Dask cluster each chunk is a task, and a worker keeps its
solver for the next chunk of the same run.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from .benchmark.planners import make_planner
from .checks import Point, positive_number
from .errors import GridplanInputError
from .planners import GridPlanner
from .problem import make_setup, on_floor
from .robot import Robot, load_robot
from .trajectory.inputs import path_points
from .world import MovingAIQuery, OccupancyWorld, World, load_movingai_map

if TYPE_CHECKING:
    from .cluster import Cluster

# Queries per chunk: what a lost worker or an interrupted run costs at most (per worker),
# against a task's round trip on a cluster (5 to 12 ms).
CHUNK_QUERIES = 20


@dataclass(frozen=True)
class QueryResult:
    """What one solve found. ``path`` is the planner's path, ``(0, 2)`` when unsolved;
    ``expanded`` counts a grid planner's expanded nodes (None for other planners)."""

    status: str
    solved: bool
    length: float
    expanded: int | None
    planning_time: float
    path: np.ndarray


class QuerySolver:
    """One world, one robot (its radius inflated by ``safety_margin``), one planner:
    ``solve(start, goal)`` query after query."""

    def __init__(
        self,
        world: World,
        robot: Robot,
        planner: str,
        resolution: float,
        time_limit: float,
        start: Point,
        goal: Point,
        safety_margin: float = 0.0,
    ) -> None:
        self.world = world
        self.robot = robot
        self.time_limit = positive_number(time_limit, "time limit (s)")
        self.setup = make_setup(
            start=start, goal=goal, world=world, robot=robot, safety_margin=safety_margin
        )
        self.si = self.setup.getSpaceInformation()
        self.planner = make_planner(planner, self.si, resolution)
        self.setup.setPlanner(self.planner)
        # Before any query's time limit starts: a grid planner's setup compiles (or loads)
        # its kernels, which on a fresh install takes seconds.
        self.setup.setup()

    def check_valid(self, what: str, point: Point) -> None:
        """GridplanInputError unless the robot may stand at ``point``."""
        x, y = on_floor(self.world, what, point)
        state = self.si.allocState()
        state[0], state[1] = x, y
        if not self.si.isValid(state):
            raise GridplanInputError(
                f"{what} ({x:g}, {y:g}) is in collision: the robot there "
                f"overlaps an obstacle of {self.world.name!r}"
            )

    def solve(self, start: Point, goal: Point) -> QueryResult:
        """Plan from ``start`` to ``goal`` (both checked valid) within the time limit."""
        for what, point in (("start", start), ("goal", goal)):
            self.check_valid(what, point)
        a, b = self.si.allocState(), self.si.allocState()
        a[0], a[1] = start
        b[0], b[1] = goal
        self.setup.clear()
        self.setup.setStartAndGoalStates(a, b)
        began = time.perf_counter()
        status = self.setup.solve(ob.timedPlannerTerminationCondition(self.time_limit))
        elapsed = time.perf_counter() - began
        solved = self.setup.haveExactSolutionPath()
        path = self.setup.getSolutionPath() if solved else None
        return QueryResult(
            status=str(status),
            solved=solved,
            length=path.length() if path is not None else math.nan,
            expanded=self.planner.stats.expanded if isinstance(self.planner, GridPlanner) else None,
            planning_time=elapsed,
            path=path_points(path) if path is not None else np.zeros((0, 2)),
        )

    def simplified(self, points: np.ndarray) -> og.PathGeometric:
        """The path through ``points``, shortened by OMPL's PathSimplifier."""
        path = og.PathGeometric(self.si)
        state = self.si.allocState()
        for x, y in points.tolist():
            state[0], state[1] = x, y
            path.append(state)
        og.PathSimplifier(self.si).simplifyMax(path)
        return path


# ``on_chunk(first, results)``: the results of ``queries[first : first + len(results)]``.
ChunkEvent = Callable[[int, list["QueryResult"]], None]


def solve_queries(
    world: OccupancyWorld,
    queries: Sequence[MovingAIQuery],
    planner: str,
    time_limit: float,
    on_chunk: ChunkEvent | None = None,
) -> list[QueryResult]:
    """Each query solved in turn on the map's own cells with one planner;
    ``on_chunk(first, results)`` after each chunk of CHUNK_QUERIES of them."""
    first = queries[0]
    solver = QuerySolver(
        world, load_robot(), planner, world.resolution, time_limit, first.start, first.goal
    )
    results: list[QueryResult] = []
    for start, chunk in _chunks(queries):
        solved = [solver.solve(query.start, query.goal) for query in chunk]
        if on_chunk is not None:
            on_chunk(start, solved)
        results += solved
    return results


def solve_queries_on(
    cluster: Cluster,
    map_file: Path,
    queries: Sequence[MovingAIQuery],
    planner: str,
    time_limit: float,
    on_chunk: ChunkEvent | None = None,
) -> list[QueryResult]:
    """``solve_queries`` on a Dask cluster, each chunk a task; a worker loads the MovingAI
    map ``map_file`` (an absolute path) and builds its solver once for all the chunks of
    this call that it solves. The results come back in the queries' order."""
    from .cluster import Task, dask_client, run_tasks

    chunks = _chunks(queries)
    tasks = [
        Task(
            f"queries on lines {chunk[0].line}-{chunk[-1].line}",
            _solve_chunk,
            (map_file, chunk, planner, time_limit, queries[0]),
        )
        for _, chunk in chunks
    ]
    with dask_client(cluster) as client:

        def arrived(index: int, results: list[QueryResult]) -> None:
            if on_chunk is not None:
                on_chunk(chunks[index][0], results)

        solved = run_tasks(client, tasks, arrived)
        client.run(_forget_solver)
    return [result for chunk in solved for result in chunk]


def _chunks(queries: Sequence[MovingAIQuery]) -> list[tuple[int, Sequence[MovingAIQuery]]]:
    """The queries in contiguous chunks of CHUNK_QUERIES, each with its first one's index."""
    return [
        (start, queries[start : start + CHUNK_QUERIES])
        for start in range(0, len(queries), CHUNK_QUERIES)
    ]


def _solve_chunk(
    map_file: Path,
    queries: Sequence[MovingAIQuery],
    planner: str,
    time_limit: float,
    first: MovingAIQuery,
) -> list[QueryResult]:
    """One chunk, on its worker, with the solver of the run whose first query is ``first``."""
    solver = _solver(map_file, planner, time_limit, first.start, first.goal)
    return [solver.solve(query.start, query.goal) for query in queries]


@functools.lru_cache(maxsize=1)
def _solver(
    map_file: Path, planner: str, time_limit: float, start: Point, goal: Point
) -> QuerySolver:
    world = load_movingai_map(map_file)
    return QuerySolver(world, load_robot(), planner, world.resolution, time_limit, start, goal)


def _forget_solver() -> None:
    """On each worker after a run: OMPL objects still alive when a worker exits would print
    nanobind's page of leaked objects."""
    _solver.cache_clear()
