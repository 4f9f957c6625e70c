"""GridPlanner: the OMPL planner protocol (solve, clear) shared by the grid planners.

A subclass says only what its algorithm changes: which moves it allows between grid
cells (``allowed_moves``, its move rule), which nodes an expansion offers
(``expansion_rule``: the search loop's own single steps or a compiled rule it runs), any per-query
marks that rule reads (``query_marks``) and the heuristic the paper gives it. Everything
else lives here: snapping the start and goal to cells, the search graph (the planner's
move rule over the validity grid that every planner on the same checker, space and
resolution shares: see ``shared.py``; reused across ``clear()``/``solve()``), the
resumable search with termination polling, the solution path and the per-solve
statistics.
"""

from __future__ import annotations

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
from ..batch_validity import free_radii, motions_valid
from ..errors import GridplanInputError
from ..grid import GridSpec, GridValidity, compute_grid_validity
from ..grid.directions import MOVE_COSTS, node_offsets
from . import search
from .shared import OwnGrids, SharedGrid, shared_grid

HEURISTICS = {"octile": search.OCTILE, "euclidean": search.EUCLIDEAN}
_PAPER_HEURISTICS = {"half_manhattan": search.HALF_MANHATTAN, "euclidean": search.EUCLIDEAN}

# Nodes expanded between termination-condition polls: 5-12 ms of search on the lab.
_EXPANSIONS_PER_POLL = 20_000

_NO_MARKS = np.zeros(0, dtype=np.bool_)


@dataclass
class SearchStats:
    """What one ``solve`` did. ``grid_cost`` is in the paper's units: 10 per orthogonal
    step, 14 per diagonal step (a two-cell jump counts 20 or 28); a segment at any other
    angle (an any-angle planner's) counts 10 per cell of its Euclidean length."""

    expanded: int = 0
    generated: int = 0
    path_steps: int = 0
    grid_cost: int = 0
    validity_time: float = 0.0
    search_time: float = 0.0


@dataclass(frozen=True)
class SearchGraph:
    """A validity grid under one planner's move rule: the graph its search runs on."""

    validity: GridValidity
    accepted: np.ndarray  # (nx, ny) bool: cells a path may use
    move_ok: np.ndarray  # (8, nodes) bool, C-contiguous: move d from node n is allowed

    @property
    def spec(self) -> GridSpec:
        return self.validity.spec

    def node(self, cell: tuple[int, int]) -> int:
        """The flattened index ``i * ny + j`` of cell (i, j)."""
        return cell[0] * self.spec.shape[1] + cell[1]


class _Stop(Exception):
    """Ends a solve early with an OMPL status and a line for OMPL's log."""

    def __init__(self, status: int, message: str = "", log: Callable[[str], None] = ou.OMPL_WARN):
        super().__init__(message)
        self.status = status
        self.log = log


class GridPlanner(ob.Planner):
    """Base of the grid planners; see the subclasses for each algorithm."""

    paper_heuristic: ClassVar[str] = "euclidean"
    # search.SINGLE_STEPS or a search.ExpansionRule; each subclass sets its own.
    expansion_rule: search.ExpansionRule | None

    # The defaults are each subclass's, which always passes both.
    def __init__(self, si: ob.SpaceInformation, resolution: float, heuristic: str) -> None:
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
        self.stats = SearchStats()
        self.last_path: np.ndarray | None = None  # (K, 2) waypoints of the last solution
        self._graph: SearchGraph | None = None
        self._own_grids = OwnGrids()
        self._expanded_nodes: np.ndarray | None = None

    # Subclass hooks -------------------------------------------------------------------

    def allowed_moves(self, validity: GridValidity) -> tuple[np.ndarray, np.ndarray]:
        """(accepted cells (nx, ny), allowed moves (8, nx, ny)) under this planner's rules."""
        raise NotImplementedError

    def query_marks(self, graph: SearchGraph, start: int, goal: int) -> np.ndarray:
        """The per-node array the expansion rule reads as ``marks`` for this query."""
        return _NO_MARKS

    def solution_nodes(
        self, graph: SearchGraph, state: search.SearchState, goal: int
    ) -> np.ndarray:
        """The path's nodes from the start to ``goal`` once the search has reached it: the
        chain of parents. Planners whose parents are not adjacent cells, or are not final
        when the goal is reached, refine it here."""
        return search.trace_path(state.parent, goal)

    # OMPL protocol --------------------------------------------------------------------

    def setup(self) -> None:
        super().setup()
        self._warm_up()
        compilation.report(ou.OMPL_INFORM)

    def clear(self) -> None:
        super().clear()
        self.stats = SearchStats()
        self._expanded_nodes = None
        self.last_path = None

    def solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus:
        # An exception escaping into OMPL would abort a whole Benchmark: report a crash.
        try:
            return ob.PlannerStatus(self._solve(ptc))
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

    def _warm_up(self) -> None:  # pragma: no mutate block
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
        validity = compute_grid_validity(si, spec, lambda: False)
        if validity is None:
            return
        # A motion checked state by state too, whether or not the cells' radii certify it.
        centres = spec.cell_centres().reshape(-1, 2)
        motions_valid(si, centres[:1], centres[-1:])
        accepted, move_ok = self.allowed_moves(validity)
        graph = SearchGraph(validity, accepted, np.ascontiguousarray(move_ok.reshape(8, -1)))
        ny, last = spec.shape[1], spec.cell_count - 1
        state = search.SearchState(spec.cell_count)
        search.search_kernel(
            self.expansion_rule, graph.move_ok, self.query_marks(graph, 0, last),
            node_offsets(ny), MOVE_COSTS, 0, last, ny, self._heuristic_kind, 4, state.arrays,
        )  # fmt: skip
        # The start is its own parent: a path of one node, whatever the search found.
        self.solution_nodes(graph, state, 0)

    def _solve(self, ptc: ob.PlannerTerminationCondition) -> int:
        self.stats = SearchStats()
        self.last_path = None
        self._expanded_nodes = None
        try:
            start, goal = self._query()
            started = time.perf_counter()
            grid = self._shared_grid(ptc)
            graph = self._graph_on(grid)
            self.stats.validity_time = time.perf_counter() - started
            started = time.perf_counter()
            try:
                start_node, goal_node = self._end_nodes(graph, start, goal)
                nodes = self._search(grid, graph, start_node, goal_node, ptc)
            finally:
                self.stats.search_time = time.perf_counter() - started
        except _Stop as stop:
            if str(stop):
                stop.log(f"{self.getName()}: {stop}")
            return stop.status
        finally:
            compilation.report(ou.OMPL_INFORM)
        self._add_solution(graph, nodes, start, goal)
        return ob.PlannerStatus.EXACT_SOLUTION

    def _query(self) -> tuple[ob.State, ob.State]:
        """The start and goal states, both valid and in bounds."""
        goal = self.getProblemDefinition().getGoal()
        if not isinstance(goal, ob.GoalState):  # GoalStates has a getState(index) too
            raise _Stop(
                ob.PlannerStatus.UNRECOGNIZED_GOAL_TYPE,
                "the goal must be a single goal state",
                ou.OMPL_ERROR,
            )
        inputs = self.getPlannerInputStates()
        inputs.restart()
        start = inputs.nextStart()
        if start is None:
            raise _Stop(
                ob.PlannerStatus.INVALID_START, "the start state is invalid or out of bounds"
            )
        si = self.getSpaceInformation()
        goal_state = goal.getState()
        if not (si.satisfiesBounds(goal_state) and si.isValid(goal_state)):
            raise _Stop(ob.PlannerStatus.INVALID_GOAL, "the goal is invalid or out of bounds")
        return start, goal_state

    def _shared_grid(self, ptc: ob.PlannerTerminationCondition) -> SharedGrid:
        """The validity grid of the current space and checker that every planner
        instance on them shares, built by the first that needs it."""
        grid = shared_grid(self.getSpaceInformation(), self.resolution, ptc, self._own_grids)
        if grid is None:
            raise _Stop(ob.PlannerStatus.TIMEOUT)
        return grid

    def _graph_on(self, grid: SharedGrid) -> SearchGraph:
        """This planner's graph over ``grid``, built on first use and whenever the grid
        changes."""
        if self._graph is None or self._graph.validity is not grid.validity:
            accepted, move_ok = self.allowed_moves(grid.validity)
            self._graph = SearchGraph(
                validity=grid.validity,
                accepted=accepted,
                move_ok=np.ascontiguousarray(move_ok.reshape(8, -1)),
            )
        return self._graph

    def _end_nodes(self, graph: SearchGraph, start: ob.State, goal: ob.State) -> tuple[int, int]:
        """The nodes the start leaves from and the goal is reached from."""
        start_cell = self._connect(graph, start, towards_cell=True)
        if start_cell is None:
            raise _Stop(ob.PlannerStatus.INVALID_START, "the start reaches no free grid cell")
        goal_cell = self._connect(graph, goal, towards_cell=False)
        if goal_cell is None:
            raise _Stop(ob.PlannerStatus.INVALID_GOAL, "the goal reaches no free grid cell")
        return graph.node(start_cell), graph.node(goal_cell)

    def _connect(
        self, graph: SearchGraph, state: ob.State, towards_cell: bool
    ) -> tuple[int, int] | None:
        """The cell whose centre the state reaches by a valid motion: its own cell if it
        can, else the nearest of the eight neighbouring cells.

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
        grid: SharedGrid,
        graph: SearchGraph,
        start: int,
        goal: int,
        ptc: ob.PlannerTerminationCondition,
    ) -> np.ndarray:
        """The nodes of the path from ``start`` to ``goal``, polling ``ptc`` as it goes."""
        ny = graph.spec.shape[1]
        marks = self.query_marks(graph, start, goal)
        offsets = node_offsets(ny)
        state = grid.borrow_search()
        try:
            outcome = search.RUNNING
            while outcome == search.RUNNING and not ptc():
                outcome = search.search_kernel(
                    self.expansion_rule, graph.move_ok, marks, offsets, MOVE_COSTS, start,
                    goal, ny, self._heuristic_kind, _EXPANSIONS_PER_POLL, state.arrays,
                )  # fmt: skip
            self.stats.expanded, self.stats.generated = state.expanded, state.generated
            self._expanded_nodes = state.expanded_nodes()
            if outcome == search.FOUND:
                return self.solution_nodes(graph, state, goal)
        finally:
            grid.return_search(state)
        if outcome == search.RUNNING:
            raise _Stop(ob.PlannerStatus.TIMEOUT)
        raise _Stop(
            ob.PlannerStatus.INFEASIBLE, "no path found (reachable cells exhausted)", ou.OMPL_INFORM
        )

    def _add_solution(
        self, graph: SearchGraph, nodes: np.ndarray, start: ob.State, goal: ob.State
    ) -> None:
        """Record the path start -> cell centres -> goal with OMPL, and its statistics."""
        si = self.getSpaceInformation()
        waypoints = np.concatenate(
            [[(start[0], start[1])], graph.spec.node_centres(nodes), [(goal[0], goal[1])]]
        )
        # A cell centre equal to the exact start or goal would be a zero-length move.
        keep = np.concatenate([[True], (np.diff(waypoints, axis=0) != 0).any(axis=1)])
        self.last_path = waypoints[keep]
        path = og.PathGeometric(si)
        waypoint = si.allocState()
        for x, y in self.last_path.tolist():
            waypoint[0], waypoint[1] = x, y
            path.append(waypoint)
        self.getProblemDefinition().addSolutionPath(path, False, 0.0, self.getName())
        self.stats.path_steps, self.stats.grid_cost = _grid_steps(nodes, graph.spec.shape[1])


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
