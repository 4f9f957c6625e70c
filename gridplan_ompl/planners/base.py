"""GridPlanner: the OMPL planner protocol (setup, solve, clear) shared by the grid planners.

A subclass says only what its algorithm changes: its graph rule (``graph_rule``: the
move rule, the robot footprint and any per-node marks its expansion rule reads), which
nodes an expansion offers (``expansion_rule``: the search loop's own single steps or a
compiled rule it runs) and the heuristic the paper gives it. Everything else lives here:
the validity grid that every planner on the same checker, space and resolution shares
(``shared.py``), how it is decided (``setup`` builds it whole for a checker with batch
queries; a search asks any other checker only about the cells it reaches), snapping the
start and goal to cells, the resumable search with termination polling, the solution
path from the exact start to the exact goal and the per-solve statistics.

OMPL's convention holds: ``setup`` prepares and ``solve`` searches, so the time limit a
user gives a solve is the search's. Whatever a solve had the checker decide is kept for
the next, a solve cut off by its time limit included, and ``clear()`` forgets the
search, not the checker's answers.
"""

from __future__ import annotations

import contextlib
import math
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from .. import compilation
from ..batch_validity import BatchStateChecker, free_radii, motions_valid, offers
from ..checks import finite_number
from ..errors import GridplanInputError
from ..grid import GridSpec, ValidityGrid
from ..grid import cache as grid_cache
from ..grid.progress import build_progress
from ..grid.validity import build
from . import search
from .goals import GoalRefused, GoalTarget, goal_target, query_for
from .graph import GraphRule, NotReady, SearchGraph
from .objectives import cell_factors, integration_step
from .shared import SharedGrid, shared_grid

HEURISTICS = {"octile": search.OCTILE, "euclidean": search.EUCLIDEAN}
_PAPER_HEURISTICS = {"half_manhattan": search.HALF_MANHATTAN, "euclidean": search.EUCLIDEAN}

# Nodes expanded between termination-condition polls: 5-12 ms of search on the lab.
_EXPANSIONS_PER_POLL = 20_000


@dataclass
class SearchStats:
    """What one ``solve`` did. ``grid_cost`` is in the paper's units: 10 per orthogonal
    step, 14 per diagonal step (a two-cell jump counts 20 or 28); a segment at any other
    angle (an any-angle planner's) counts 10 per cell of its Euclidean length. ``cost`` is
    the returned path's cost under the problem definition's objective (its length when
    none is set), as ``path.cost(objective)`` gives it. ``validity_time`` is the time the
    solve spent having cells and moves decided, ``search_time`` the rest of it."""

    expanded: int = 0
    generated: int = 0
    path_steps: int = 0
    grid_cost: int = 0
    cost: float = math.nan  # the objective's cost of the returned path
    validity_time: float = 0.0
    search_time: float = 0.0


class _Stop(Exception):
    """Ends a solve early with an OMPL status and a line for OMPL's log."""

    def __init__(self, status: int, message: str = "", log: Callable[[str], None] = ou.OMPL_WARN):
        super().__init__(message)
        self.status = status
        self.log = log


class _Timer:
    """Adds up the wall time spent inside ``with`` blocks."""

    def __init__(self) -> None:
        self.seconds = 0.0

    def __enter__(self) -> None:
        self._started = time.perf_counter()

    def __exit__(self, *exception: object) -> None:
        self.seconds += time.perf_counter() - self._started


class GridPlanner(ob.Planner):
    """Base of the grid planners; see the subclasses for each algorithm."""

    paper_heuristic: ClassVar[str] = "euclidean"
    # search.SINGLE_STEPS or a search.ExpansionRule; each subclass sets its own.
    expansion_rule: search.ExpansionRule | None
    # Does the planner optimise objectives other than path length (a cost per cell)?
    weighs_cells: ClassVar[bool] = True

    # The defaults are each subclass's, which always passes them.
    def __init__(
        self, si: ob.SpaceInformation, resolution: float, heuristic: str, weight: float = 1.0
    ) -> None:
        # Named after its class; OMPL's setName renames an instance.
        super().__init__(si, type(self).__name__)
        # Validate the grid now, so a bad resolution fails here rather than inside solve().
        self.resolution = GridSpec.from_space(si.getStateSpace(), resolution).resolution
        if heuristic == "paper":
            self._heuristic_kind = _PAPER_HEURISTICS[self.paper_heuristic]
        elif heuristic in HEURISTICS:
            self._heuristic_kind = HEURISTICS[heuristic]
        else:
            raise GridplanInputError(
                f"unknown heuristic {heuristic!r}; use 'octile', 'euclidean' or 'paper'"
            )
        self.heuristic = heuristic
        self.weight = finite_number(weight, "weight", "use 1 for an optimal search")
        if self.weight < 1.0:
            raise GridplanInputError(
                f"weight {weight!r} is below 1: a weighted search inflates the heuristic by "
                "its weight (at most that many times the optimal cost); use 1 or more"
            )
        self.stats = SearchStats()
        self.last_path: np.ndarray | None = None  # (K, 2) waypoints of the last solution
        # (K, 2) centres of the cells its search went through, from the start's to the goal's
        self.last_cells: np.ndarray | None = None
        self._grid: SharedGrid | None = None
        self._graph: SearchGraph | None = None
        self._expanded_nodes: np.ndarray | None = None

    # Subclass hooks -------------------------------------------------------------------

    def graph_rule(self) -> GraphRule:
        """How this planner's graph follows from the validity grid."""
        raise NotImplementedError

    def solution_nodes(
        self, graph: SearchGraph, state: search.SearchState, goal: int
    ) -> np.ndarray:
        """The path's nodes from the start to ``goal`` once the search has reached it: the
        chain of parents. Planners whose parents are not adjacent cells, or are not final
        when the goal is reached, refine it here."""
        return search.trace_path(state.arrays.parent, goal)

    # OMPL protocol --------------------------------------------------------------------

    def setup(self) -> None:
        """OMPL's setup: compile or load the search kernels and, for a checker with batch
        queries, build the whole validity grid, before any solve's time limit starts. A fault
        here is logged, not raised (it would abort a whole Benchmark); the next solve reports
        it."""
        super().setup()
        # An exception escaping into OMPL would abort a whole Benchmark: the solve that
        # follows meets the same fault and reports it as a crash.
        try:
            self._warm_up()
            graph = self._current_graph()
            if self._builds_whole(graph):
                self._build(graph, _never)
                # The objective's cost field is precomputation too (a refused objective
                # is reported by the solve).
                if self.getProblemDefinition() is not None:
                    with contextlib.suppress(_Stop):
                        self._cell_cost(graph)
        except Exception as error:
            ou.OMPL_ERROR(f"{self.getName()}: setup failed: {type(error).__name__}: {error}")
        compilation.report(ou.OMPL_INFORM)

    def clear(self) -> None:
        """Forget the last search and its statistics (the validity grid's answers are kept)."""
        super().clear()
        self.stats = SearchStats()
        self._expanded_nodes = None
        self.last_path = self.last_cells = None

    def solve(self, condition: ob.PlannerTerminationCondition | float) -> ob.PlannerStatus:
        """Plan until ``condition`` (a termination condition, or seconds, as OMPL's
        planners take either) holds or the search ends."""
        if not isinstance(condition, ob.PlannerTerminationCondition):
            condition = ob.timedPlannerTerminationCondition(float(condition))
        # An exception escaping into OMPL would abort a whole Benchmark: report a crash.
        try:
            return ob.PlannerStatus(self._solve(condition))
        except Exception as error:
            # OMPL's console cuts a message at 1 KB: the exception first, then its trace.
            ou.OMPL_ERROR(
                f"{self.getName()}: {type(error).__name__}: {error}\n{traceback.format_exc()}"
            )
            return ob.PlannerStatus(ob.PlannerStatus.CRASH)

    # Results beyond OMPL's ------------------------------------------------------------

    def expanded_cells(self) -> np.ndarray:
        """(K, 2) centres of the cells the last solve expanded (the paper's Fig. 4)."""
        if self._expanded_nodes is None or self._graph is None:
            return np.zeros((0, 2))
        return self._graph.spec.node_centres(np.sort(self._expanded_nodes))

    def search_graph(self) -> SearchGraph | None:
        """The graph the last solve searched, or None before the first solve."""
        return self._graph

    # The solve, step by step ----------------------------------------------------------

    def _warm_up(self) -> None:
        """Run each compiled kernel a solve runs once, on at most 2 x 2 cells mid-grid.

        OMPL calls ``setup`` before a solve's time limit starts (SimpleSetup before each
        solve, a Benchmark once per planner): the first solve of a process would otherwise
        spend that limit compiling the kernels, or loading them from numba's cache.
        """
        si = self.getSpaceInformation()
        whole = GridSpec.from_space(si.getStateSpace(), self.resolution)
        cells = np.minimum(whole.shape, 2)
        low = whole.low + (np.array(whole.shape) - cells) // 2 * self.resolution
        spec = GridSpec.from_bounds(low, low + cells * self.resolution, self.resolution)
        validity = ValidityGrid.undecided(spec)
        if offers(si.getStateValidityChecker(), BatchStateChecker):
            build(si, validity)
        graph = SearchGraph(validity, self.graph_rule(), tile=2)
        graph.make_all_ready(si)
        last = spec.cell_count - 1
        state = search.SearchState(spec.cell_count)
        query = search.Query(0, last, self._heuristic_kind)
        search.search_kernel(self.expansion_rule, graph.arrays, query, state.arrays, 4)
        # The start is its own parent: a path of one node, whatever the search found.
        self.solution_nodes(graph, state, 0)

    def _current_graph(self) -> SearchGraph:
        """This planner's graph over the shared grid of the current checker."""
        self._grid = shared_grid(self.getSpaceInformation(), self.resolution)
        self._graph = self._grid.graph(self.graph_rule())
        return self._graph

    def _builds_whole(self, graph: SearchGraph) -> bool:
        """Is the graph built whole before searching (a checker with batch queries)?"""
        checker = self.getSpaceInformation().getStateValidityChecker()
        return offers(checker, BatchStateChecker) and not graph.complete

    def _build(self, graph: SearchGraph, should_stop: Callable[[], bool]) -> bool:
        """Build the whole grid, or load it from the disk cache, and make the graph ready;
        False if ``should_stop()`` came first (what was built is kept)."""
        si = self.getSpaceInformation()
        validity = graph.validity
        if not validity.complete:
            key = grid_cache.grid_key(si, validity.spec)
            if key is None or not grid_cache.load(validity, key):
                with build_progress(validity.spec.cell_count) as progress:
                    if not build(si, validity, should_stop, progress):
                        return False
                if key is not None:
                    grid_cache.save(validity, key)
        return graph.make_all_ready(si, should_stop)

    def _solve(self, ptc: ob.PlannerTerminationCondition) -> int:
        self.stats = SearchStats()
        self.last_path = self.last_cells = None
        self._expanded_nodes = None
        validity_timer = _Timer()
        started = time.perf_counter()
        try:
            start = self._start()
            graph = self._current_graph()
            with validity_timer:
                if self._builds_whole(graph) and not self._build(graph, ptc):
                    raise _Stop(ob.PlannerStatus.TIMEOUT)
            cell_cost = self._cell_cost(graph)
            if cell_cost is not None:
                self._warn_if_approximate()
            start_node = self._join(graph, start, True, ptc, validity_timer)
            if start_node is None:
                raise _Stop(ob.PlannerStatus.INVALID_START, "the start reaches no free grid cell")
            target = self._target(graph, ptc, validity_timer)
            scale = self.weight * (1.0 if cell_cost is None else float(cell_cost.min()))
            query = query_for(start_node, target, self._heuristic_kind, scale, cell_cost)
            nodes = self._search(graph, query, ptc, validity_timer)
            self._add_solution(graph, nodes, start, target.end_of(int(nodes[-1])))
        except _Stop as stop:
            if str(stop):
                stop.log(f"{self.getName()}: {stop}")
            return stop.status
        finally:
            self.stats.validity_time = validity_timer.seconds
            self.stats.search_time = time.perf_counter() - started - validity_timer.seconds
            compilation.report(ou.OMPL_INFORM)
        return ob.PlannerStatus.EXACT_SOLUTION

    def _start(self) -> ob.State:
        """The start state, valid and in bounds."""
        inputs = self.getPlannerInputStates()
        inputs.restart()
        start = inputs.nextStart()
        if start is None:
            raise _Stop(
                ob.PlannerStatus.INVALID_START, "the start state is invalid or out of bounds"
            )
        return start

    def _cell_cost(self, graph: SearchGraph) -> np.ndarray | None:
        """The cost factor of each cell under the problem definition's objective (None
        for path length); a solve for an objective the planner cannot optimise exactly
        is aborted with a line saying why."""
        objective = self.getProblemDefinition().getOptimizationObjective()
        assert self._grid is not None
        grid, si = self._grid, self.getSpaceInformation()
        try:
            factors = cell_factors(objective, lambda: grid.clearances(si, objective))
        except GridplanInputError as refused:
            raise _Stop(ob.PlannerStatus.ABORT, str(refused), ou.OMPL_ERROR) from None
        if factors is not None and not self.weighs_cells:
            raise _Stop(
                ob.PlannerStatus.ABORT,
                f"{self.getName()} optimises path length only (objective "
                f"{type(objective).__name__}); use ModifiedAStar, GridAStar or JumpAStar",
                ou.OMPL_ERROR,
            )
        return factors

    def _warn_if_approximate(self) -> None:
        """A line in OMPL's log when the objective integrates more finely than the grid's
        moves, which the search weighs by their two cells alone."""
        step = integration_step(self.getProblemDefinition().getOptimizationObjective())
        diagonal = math.sqrt(2.0) * self.resolution
        if step < diagonal * (1 - 1e-9):
            ou.OMPL_WARN(
                f"{self.getName()}: the objective integrates every {step:g} m, finer than the "
                f"grid's diagonal moves ({diagonal:g} m), which are weighed by their two cells' "
                "factors: the path is optimal for that approximation, its reported cost is "
                f"the objective's; give the objective integration_step={diagonal:g} to make "
                "it exact"
            )

    def _target(
        self, graph: SearchGraph, ptc: ob.PlannerTerminationCondition, validity_timer: _Timer
    ) -> GoalTarget:
        """The problem definition's goal as goal cells (``goals.py``)."""
        goal = self.getProblemDefinition().getGoal()
        try:
            return goal_target(
                self.getSpaceInformation(),
                graph,
                goal,
                lambda state: self._join(graph, state, False, ptc, validity_timer),
            )
        except GoalRefused as refused:
            log = ou.OMPL_ERROR if refused.status != ob.PlannerStatus.INVALID_GOAL else ou.OMPL_WARN
            raise _Stop(refused.status, str(refused), log) from None

    def _join(
        self,
        graph: SearchGraph,
        state: ob.State,
        towards_cell: bool,
        ptc: ob.PlannerTerminationCondition,
        validity_timer: _Timer,
    ) -> int | None:
        """The node of the cell ``state`` joins (``_connect``), its tiles made ready first."""
        home = graph.spec.cell_of(state[0], state[1])
        if home is None:
            return None
        with validity_timer:
            if not graph.make_ready_around(self.getSpaceInformation(), home, ptc):
                raise _Stop(ob.PlannerStatus.TIMEOUT)
        cell = self._connect(graph, state, towards_cell)
        return None if cell is None else graph.node(cell)

    def _connect(
        self, graph: SearchGraph, state: ob.State, towards_cell: bool
    ) -> tuple[int, int] | None:
        """The cell whose centre the state reaches by a valid motion: its own cell if it
        can, else the nearest of the eight neighbouring cells (which must be ready).

        A motion shorter than the free radii of its two ends together is valid without a
        check (every state on it is within one of them); ``si.checkMotion`` decides the
        others."""
        si = self.getSpaceInformation()
        spec = graph.spec
        x, y = state[0], state[1]
        home = spec.cell_of(x, y)
        if home is None:
            return None
        candidates = []
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                i, j = home[0] + di, home[1] + dj
                if 0 <= i < spec.shape[0] and 0 <= j < spec.shape[1] and graph.accepted[i, j]:
                    cx, cy = spec.centre(i, j)
                    candidates.append(
                        (math.hypot(cx - x, cy - y), (di, dj) != (0, 0), i, j, cx, cy)
                    )
        candidates.sort()
        points = [(x, y)] + [(cx, cy) for *_, cx, cy in candidates]
        own_radius, *radii = free_radii(si, np.array(points)).tolist()
        centre = si.allocState()
        for (distance, _, i, j, cx, cy), radius in zip(candidates, radii, strict=True):
            if own_radius + radius > distance:
                return (i, j)
            centre[0], centre[1] = cx, cy
            motion = (
                si.checkMotion(state, centre) if towards_cell else si.checkMotion(centre, state)
            )
            if motion:
                return (i, j)
        return None

    def _search(
        self,
        graph: SearchGraph,
        query: search.Query,
        ptc: ob.PlannerTerminationCondition,
        validity_timer: _Timer,
    ) -> np.ndarray:
        """The nodes of the path from the query's start to a goal node, polling ``ptc`` as
        it goes and making ready the tiles the search reaches."""
        assert self._grid is not None
        si = self.getSpaceInformation()
        state = self._grid.borrow_search()
        try:
            outcome = search.RUNNING
            while outcome in (search.RUNNING, search.NEEDS) and not ptc():
                if outcome == search.NEEDS:
                    with validity_timer:
                        if not graph.make_ready_at(si, state.needed, ptc):
                            break
                outcome = search.run_search(
                    self.expansion_rule, graph.arrays, query, state.arrays, _EXPANSIONS_PER_POLL
                )
            self.stats.expanded, self.stats.generated = state.expanded, state.generated
            self._expanded_nodes = state.expanded_nodes()
            if outcome == search.FOUND:
                reached = int(state.expanded_nodes()[-1])
                return self._ready_solution(graph, state, reached, ptc, validity_timer)
        finally:
            self._grid.return_search(state)
        if outcome == search.EXHAUSTED:
            raise _Stop(
                ob.PlannerStatus.INFEASIBLE,
                "no path found (reachable cells exhausted)",
                ou.OMPL_INFORM,
            )
        raise _Stop(ob.PlannerStatus.TIMEOUT)

    def _ready_solution(
        self,
        graph: SearchGraph,
        state: search.SearchState,
        goal: int,
        ptc: ob.PlannerTerminationCondition,
        validity_timer: _Timer,
    ) -> np.ndarray:
        """``solution_nodes``, making ready what it needs to read (a planner that
        refines its path may look at nodes the search did not)."""
        si = self.getSpaceInformation()
        while True:
            try:
                return self.solution_nodes(graph, state, goal)
            except NotReady as missing:
                with validity_timer:
                    if ptc() or not graph.make_ready_at(si, missing.node, ptc):
                        raise _Stop(ob.PlannerStatus.TIMEOUT) from None

    def _add_solution(
        self,
        graph: SearchGraph,
        nodes: np.ndarray,
        start: ob.State,
        end: tuple[float, float] | None,
    ) -> None:
        """Record the path from the exact start through the cell centres to the exact
        goal state (``end``; None: the last cell satisfies the goal) with OMPL, and its
        statistics and cost under the problem definition's objective."""
        si = self.getSpaceInformation()
        self.last_cells = graph.spec.node_centres(nodes)
        self.last_path = _with_true_ends(si, (start[0], start[1]), self.last_cells, end)
        path = og.PathGeometric(si)
        waypoint = si.allocState()
        for x, y in self.last_path.tolist():
            waypoint[0], waypoint[1] = x, y
            path.append(waypoint)
        pdef = self.getProblemDefinition()
        objective = pdef.getOptimizationObjective() or ob.PathLengthOptimizationObjective(si)
        self.stats.cost = path.cost(objective).value()
        pdef.addSolutionPath(path, False, 0.0, self.getName())
        self.stats.path_steps, self.stats.grid_cost = _grid_steps(nodes, graph.spec.shape[1])


def _never() -> bool:
    return False


def _with_true_ends(
    si: ob.SpaceInformation,
    start: tuple[float, float],
    centres: np.ndarray,
    goal: tuple[float, float] | None,
) -> np.ndarray:
    """The waypoints start, cell centres, goal (where there is one to go on to). The
    first centre is that of the cell the start was snapped to: it is dropped where it is
    the start itself, or where the start goes straight to the next waypoint by a valid
    motion (no detour, no turn back); the last centre likewise for the goal."""
    waypoints = [np.asarray(start, dtype=float), *centres]
    if goal is not None:
        waypoints.append(np.asarray(goal, dtype=float))
    for first in (True, False) if goal is not None else (True,):
        # Indices of the end, its cell's centre and the waypoint beyond it.
        end, snapped, beyond = (0, 1, 2) if first else (-1, -2, -3)
        if len(waypoints) < 3:
            break
        if (waypoints[snapped] == waypoints[end]).all():
            del waypoints[snapped]
            continue
        ends = (waypoints[end], waypoints[beyond])
        if motions_valid(si, *(ends if first else ends[::-1]))[0]:
            del waypoints[snapped]
    return np.array(waypoints)


def _grid_steps(nodes: np.ndarray, ny: int) -> tuple[int, int]:
    """(moves, cost in the paper's units) of a cell sequence."""
    i, j = np.divmod(nodes, ny)
    di, dj = np.abs(np.diff(i)), np.abs(np.diff(j))
    diagonal, longest = np.minimum(di, dj), np.maximum(di, dj)
    cost = 14 * diagonal + 10 * (longest - diagonal)
    on_grid = (diagonal == 0) | (diagonal == longest)
    if not on_grid.all():  # an any-angle planner's segments
        cost = np.where(on_grid, cost, 10 * np.hypot(di, dj))
    return len(di), round(float(cost.sum()))
