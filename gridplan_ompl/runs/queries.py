"""Solving start-goal queries one after another on one world with a named planner, and
drawing random queries that can be solved.

``gridplan plan`` solves one query and ``gridplan movingai`` a whole scenario file this
way: one SimpleSetup and one planner for the world (a grid planner builds its search
graph on the first query and keeps it), each query solved under its own time limit. The
queries are solved in contiguous chunks of CHUNK_QUERIES, each reported as it is done (a
resumable run keeps it); on a Dask cluster each chunk is a task, and a worker keeps its
solver for the next chunk of the same run. ``random_scenarios`` draws queries for a study
on a world without scenarios, and ``connected_regions`` tells apart the regions of a grid
that no move joins.
"""

from __future__ import annotations

import functools
import math
import time
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from ..checks import Point, positive_number
from ..constants import CHUNK_QUERIES
from ..errors import GridplanInputError
from ..grid import GridSpec, ValidityGrid
from ..grid.directions import node_offsets
from ..grid.validity import build
from ..planners import GridPlanner
from ..planners.graph import SearchGraph
from ..planners.registry import PATH_LENGTH, ObjectiveChoice, make_planner
from ..problem import make_setup, on_floor, seed_ompl, status_text
from ..robot import Robot, load_robot
from ..trajectory import Trajectory, time_parameterize
from ..trajectory.inputs import path_points
from ..world import MovingAIQuery, OccupancyWorld, Scenario, World, load_movingai_map

if TYPE_CHECKING:
    from .cluster import Cluster


@dataclass(frozen=True)
class QueryResult:
    """What one solve found. ``status`` is the planner's status in words
    (``problem.status_text``), ``code`` its number; ``path`` is the planner's path,
    ``(0, 2)`` when unsolved; ``cost`` is its cost under the solver's objective (its
    length for path length; NaN when unsolved); ``expanded`` counts a grid planner's
    expanded nodes (None for other planners)."""

    status: str
    code: int
    solved: bool
    length: float
    cost: float
    expanded: int | None
    planning_time: float
    path: np.ndarray


class QuerySolver:
    """One world, one robot (its radius inflated by ``safety_margin``), one planner
    (with heuristic ``weight``, where it takes one), one objective: ``solve(start, goal)``
    query after query."""

    def __init__(
        self,
        world: World,
        robot: Robot,
        planner: str,
        resolution: float,
        time_limit: float,
        safety_margin: float = 0.0,
        objective: ObjectiveChoice = PATH_LENGTH,
        weight: float = 1.0,
    ) -> None:
        self.world = world
        self.robot = robot
        self.resolution = resolution
        self.time_limit = positive_number(time_limit, "time limit (s)")
        self.setup = make_setup(world=world, robot=robot, safety_margin=safety_margin)
        self.si = self.setup.getSpaceInformation()
        self.objective = objective.make(self.si, resolution)
        self.setup.setOptimizationObjective(self.objective)
        self.planner = make_planner(planner, self.si, resolution, weight)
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
            status=status_text(status),
            code=status.getStatus().value,
            solved=solved,
            length=path.length() if path is not None else math.nan,
            cost=path.cost(self.objective).value() if path is not None else math.nan,
            expanded=self.planner.stats.expanded if isinstance(self.planner, GridPlanner) else None,
            planning_time=elapsed,
            path=path_points(path) if path is not None else np.zeros((0, 2)),
        )

    def closed_region(self, start: Point, goal: Point) -> str | None:
        """After a grid planner found no path from ``start`` to ``goal``: if no moves join
        their regions of the free grid (so there is none to find), which of them lies in
        a closed region, the smaller of the two, in words. None if they share a region,
        before a search, or for another planner."""
        planner = self.planner
        if not isinstance(planner, GridPlanner):
            return None
        graph, expanded = planner.search_graph(), planner.expanded_cells()
        if graph is None or len(expanded) == 0:
            return None
        spec = graph.spec
        labels = connected_regions(graph.move_ok.reshape(8, -1), spec.shape)
        accepted = graph.accepted.ravel()
        sizes = np.bincount(labels[accepted], minlength=labels.max() + 1)
        # The search exhausted the start's region: every cell it expanded lies in it.
        start_region = _region_at(graph, labels, tuple(expanded[0]))
        goal_region = _region_at(graph, labels, goal)
        if start_region is None or goal_region is None or goal_region == start_region:
            return None
        regions = {"start": sizes[start_region], "goal": sizes[goal_region]}
        closed = min(regions, key=lambda end: regions[end])
        other = "goal" if closed == "start" else "start"
        x, y = start if closed == "start" else goal
        area = spec.resolution**2
        return (
            f"the {closed} ({x:g}, {y:g}) lies in a closed region of "
            f"{regions[closed]:,} free cells ({regions[closed] * area:.3g} m^2) that no move "
            f"joins to the {other}'s region of {regions[other]:,} cells "
            f"({regions[other] * area:.3g} m^2)"
        )

    def simplified(self, points: np.ndarray) -> og.PathGeometric:
        """The path through ``points``, simplified by OMPL's PathSimplifier given the
        solver's objective: shortened, as a trajectory needs, at a cost under a clearance
        objective that rises less than with the length-only simplifier (measured: 2 % on
        the lab's case 2 against 15 %; 6 to 14 % on the depot map against 12 to 15 %)."""
        path = og.PathGeometric(self.si)
        state = self.si.allocState()
        for x, y in points.tolist():
            state[0], state[1] = x, y
            path.append(state)
        og.PathSimplifier(self.si, None, self.objective).simplifyMax(path)
        return path

    def trajectory(self, points: np.ndarray) -> tuple[og.PathGeometric, Trajectory]:
        """The path through ``points`` simplified (``simplified``) and the smooth TOPP-RA
        trajectory of the solver's robot along it."""
        path = self.simplified(points)
        return path, time_parameterize(path, self.robot, mode="smooth", si=self.si)


def _region_at(graph: SearchGraph, labels: np.ndarray, point: Point) -> int | None:
    """The region label of the grid cell ``point`` lies in, or of the nearest accepted cell
    around it; None if there is none."""
    spec = graph.spec
    home = spec.cell_of(*point)
    if home is None:
        return None
    around = [
        (math.dist(spec.centre(i, j), point), i, j)
        for i in range(home[0] - 1, home[0] + 2)
        for j in range(home[1] - 1, home[1] + 2)
        if 0 <= i < spec.shape[0] and 0 <= j < spec.shape[1] and graph.accepted[i, j]
    ]
    if not around:
        return None
    _, i, j = min(around)
    return int(labels[graph.node((i, j))])


# ``on_chunk(first, results)``: the results of ``queries[first : first + len(results)]``.
ChunkEvent = Callable[[int, list["QueryResult"]], None]


def solve_queries(
    world: OccupancyWorld,
    queries: Sequence[MovingAIQuery],
    planner: str,
    time_limit: float,
    on_chunk: ChunkEvent | None = None,
    seed: int | None = None,
    cluster: Cluster | None = None,
) -> list[QueryResult]:
    """Each query solved in turn on the map's own cells with one planner, in the queries'
    order; ``on_chunk(first, results)`` after each chunk of CHUNK_QUERIES of them. OMPL's
    random numbers are seeded with ``seed`` first when given (``problem.seed_ompl``).

    Without ``cluster`` the queries are solved in this process; with one, each chunk is a
    task on that Dask cluster, whose workers load the MovingAI map from the world's file
    and keep their solver for the run's later chunks."""
    if cluster is not None:
        return _solved_on(cluster, world, queries, planner, time_limit, on_chunk, seed)
    if seed is not None:
        seed_ompl(seed)
    solver = QuerySolver(world, load_robot(), planner, world.resolution, time_limit)
    results: list[QueryResult] = []
    for start, chunk in _chunks(queries):
        solved = [solver.solve(query.start, query.goal) for query in chunk]
        if on_chunk is not None:
            on_chunk(start, solved)
        results += solved
    return results


def _solved_on(
    cluster: Cluster,
    world: OccupancyWorld,
    queries: Sequence[MovingAIQuery],
    planner: str,
    time_limit: float,
    on_chunk: ChunkEvent | None,
    seed: int | None,
) -> list[QueryResult]:
    """``solve_queries`` on a Dask cluster, a task per chunk."""
    from .cluster import Task, dask_client, run_tasks

    if world.source is None:
        raise GridplanInputError(
            f"world {world.name!r} has no file for the cluster's workers to load"
        )
    map_file = Path(world.source).resolve()
    run = uuid.uuid4().hex  # a worker's solver serves this run's chunks alone
    chunks = _chunks(queries)
    tasks = [
        Task(
            f"queries on lines {chunk[0].line}-{chunk[-1].line}",
            _solve_chunk,
            (map_file, chunk, planner, time_limit, seed, run),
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
    seed: int | None,
    run: str,
) -> list[QueryResult]:
    """One chunk, on its worker, with the worker's solver of the run ``run``."""
    solver = _solver(map_file, planner, time_limit, seed, run)
    return [solver.solve(query.start, query.goal) for query in queries]


@functools.lru_cache(maxsize=1)
def _solver(
    map_file: Path, planner: str, time_limit: float, seed: int | None, run: str
) -> QuerySolver:
    if seed is not None:
        seed_ompl(seed)
    world = load_movingai_map(map_file)
    return QuerySolver(world, load_robot(), planner, world.resolution, time_limit)


def _forget_solver() -> None:
    """On each worker after a run: OMPL objects still alive when a worker exits would print
    nanobind's page of leaked objects."""
    _solver.cache_clear()


def connected_regions(move_ok: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """(nx * ny,) region label of each node ``i * ny + j`` of a grid whose allowed moves are
    ``move_ok`` (8, nodes), in the order of ``grid.directions.DIRECTIONS``: two nodes share
    a label when moves join them (in either direction). A node no move reaches is a
    region of its own."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    nodes = shape[0] * shape[1]
    offsets = node_offsets(shape[1])
    sources = [np.flatnonzero(move_ok[d]) for d in range(len(offsets))]
    tails = np.concatenate(sources)
    heads = np.concatenate([found + offset for found, offset in zip(sources, offsets, strict=True)])
    graph = coo_matrix((np.ones(len(tails), dtype=np.int8), (tails, heads)), (nodes, nodes))
    _, labels = connected_components(graph, directed=True, connection="weak")
    return labels


def random_scenarios(
    world: World, robot: Robot, resolution: float, count: int, seed: int
) -> dict[str, Scenario]:
    """``count`` queries ``random1``, ``random2``, ... drawn with numpy's generator seeded
    ``seed``: start and goal are two different cell centres of the grid of ``resolution``
    over the world, both valid for ``robot`` and in the largest region of valid cells
    that valid moves join (so a grid planner can solve every query, and the others can).
    The same arguments draw the same queries."""
    if not (isinstance(count, int) and count >= 1):
        raise GridplanInputError(
            f"the number of random queries must be a whole number >= 1, got {count!r}"
        )
    ss = make_setup(world=world, robot=robot)
    si = ss.getSpaceInformation()
    spec = GridSpec.from_space(si.getStateSpace(), resolution)
    validity = ValidityGrid.undecided(spec)
    build(si, validity)
    labels = connected_regions(validity.move_valid.reshape(8, -1), spec.shape)
    valid = validity.cell_valid.ravel()
    sizes = np.bincount(labels[valid], minlength=labels.max() + 1)
    if sizes.max(initial=0) < 2:
        raise GridplanInputError(
            f"world {world.name!r} has no two free cells of {resolution:g} m that the robot "
            "can move between; random queries need some free floor"
        )
    region = np.flatnonzero(valid & (labels == sizes.argmax()))
    rng = np.random.default_rng(seed)
    scenarios = {}
    for k in range(1, count + 1):
        start, goal = (
            _readable(si, centre)
            for centre in spec.node_centres(rng.choice(region, size=2, replace=False))
        )
        name = f"random{k}"
        scenarios[name] = Scenario(
            name=name,
            start=start,
            goal=goal,
            description=f"random query {k} of {count}, seed {seed}",
        )
    return scenarios


def _readable(si: ob.SpaceInformation, centre: np.ndarray) -> Point:
    """A cell centre rounded to the nanometre (0.025, not 0.025000000000000001), unless
    that moves it off the valid states."""
    rounded = (round(float(centre[0]), 9), round(float(centre[1]), 9))
    state = si.allocState()
    state[0], state[1] = rounded
    return rounded if si.isValid(state) else (float(centre[0]), float(centre[1]))
