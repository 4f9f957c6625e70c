"""What counts as reaching the goal, on the grid: OMPL's goal types as goal cells.

- ``GoalState``: the goal state's own cell (the cell it is joined to, as the start is),
  and, where its threshold reaches farther, every cell whose centre lies within the
  threshold (OMPL's test: ``distanceGoal < threshold``).
- ``GoalStates``: the same for each of its states; the search ends at the cheapest,
  whatever their order.
- Any other ``GoalRegion`` (a Python subclass with ``distanceGoal``): every cell whose
  centre satisfies it, each cell's centre asked once per solve; the search then has no
  heuristic (a region's distance need not be a consistent one).
- Anything else is refused.

A path that ends at a goal state's own cell goes on to that exact state; one that ends at
another goal cell stops at its centre, which satisfies the goal.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from ompl import base as ob

from . import search
from .graph import SearchGraph

# The octile distance over the Euclidean one, at most (the grid heuristics are at most
# octile): a threshold's reach in the heuristic's terms.
_OCTILE_STRETCH = math.sqrt(4.0 - 2.0 * math.sqrt(2.0))
# A goal state's own cell (its cell or a neighbour) has its centre this near, in cells.
_OWN_CELL_REACH = math.hypot(1.5, 1.5)


class GoalRefused(Exception):
    """A goal the planner cannot plan for, with the OMPL status to report."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status


@dataclass
class GoalTarget:
    """The goal as a search looks for it (the goal fields of ``search.Query``) and how a
    path ends at each goal state's own cell."""

    node: int
    nodes: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    reach: float = 0.0
    heuristic: bool = True
    cells: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.uint8))
    ends: dict[int, tuple[float, float]] = field(default_factory=dict)

    def end_of(self, node: int) -> tuple[float, float] | None:
        """The exact goal state a path ending at ``node`` goes on to (None: it ends at the
        node's centre)."""
        return self.ends.get(node)


def goal_target(
    si: ob.SpaceInformation,
    graph: SearchGraph,
    goal: ob.Goal,
    join: Callable[[ob.State], int | None],
) -> GoalTarget:
    """The target of ``goal`` on ``graph``; ``join(state)`` is the node a valid goal
    state is joined to (None where it reaches none)."""
    if isinstance(goal, ob.GoalState):
        states, threshold = [goal.getState()], goal.getThreshold()
    elif isinstance(goal, ob.GoalStates):
        states = [goal.getState(k) for k in range(goal.getStateCount())]
        threshold = goal.getThreshold()
    elif isinstance(goal, ob.GoalRegion):
        return _region_target(si, graph, goal)
    else:
        raise GoalRefused(
            ob.PlannerStatus.UNRECOGNIZED_GOAL_TYPE,
            f"a goal of type {type(goal).__name__} is not one the grid planners plan for: "
            "give a GoalState, GoalStates or a GoalRegion with distanceGoal",
        )
    valid = [state for state in states if si.satisfiesBounds(state) and si.isValid(state)]
    if not valid:
        raise GoalRefused(ob.PlannerStatus.INVALID_GOAL, "the goal is invalid or out of bounds")
    ends: dict[int, tuple[float, float]] = {}
    for state in valid:
        node = join(state)
        if node is not None and node not in ends:
            ends[node] = (state[0], state[1])
    if not ends:
        raise GoalRefused(ob.PlannerStatus.INVALID_GOAL, "the goal reaches no free grid cell")
    nodes = np.array(list(ends), dtype=np.int64)
    spec = graph.spec
    # OMPL's default threshold is a rounding error: no cell centre but the state's own.
    within = threshold >= 1e-9 * spec.resolution
    if not within and len(nodes) == 1:
        return GoalTarget(int(nodes[0]), ends=ends)
    cells = np.zeros(spec.cell_count, dtype=np.uint8)
    cells[nodes] = 1
    if not within:
        return GoalTarget(int(nodes[0]), nodes[1:], cells=cells, ends=ends)
    for x, y in [(state[0], state[1]) for state in valid]:
        _mark_within(cells, spec, x, y, threshold)
    # A goal cell lies within the threshold of a goal state, whose own cell is near it:
    # the heuristic to the nearest own cell, less this reach, never overestimates.
    reach = _OCTILE_STRETCH * (threshold / spec.resolution + _OWN_CELL_REACH)
    return GoalTarget(int(nodes[0]), nodes[1:], reach, cells=cells, ends=ends)


def _mark_within(cells: np.ndarray, spec, x: float, y: float, threshold: float) -> None:
    """Mark the cells whose centre lies within ``threshold`` of (x, y) (strictly)."""
    nx, ny = spec.shape
    r = spec.resolution
    i0 = max(0, math.floor((x - threshold - spec.low[0]) / r))
    i1 = min(nx, math.ceil((x + threshold - spec.low[0]) / r) + 1)
    j0 = max(0, math.floor((y - threshold - spec.low[1]) / r))
    j1 = min(ny, math.ceil((y + threshold - spec.low[1]) / r) + 1)
    if i0 >= i1 or j0 >= j1:
        return
    i, j = np.meshgrid(np.arange(i0, i1), np.arange(j0, j1), indexing="ij")
    cx, cy = spec.low[0] + (i + 0.5) * r, spec.low[1] + (j + 0.5) * r
    within = np.hypot(cx - x, cy - y) < threshold
    cells[(i * ny + j)[within]] = 1


def _region_target(si: ob.SpaceInformation, graph: SearchGraph, goal: ob.GoalRegion) -> GoalTarget:
    spec = graph.spec
    state = si.allocState()
    cells = np.zeros(spec.cell_count, dtype=np.uint8)
    for node, (x, y) in enumerate(spec.cell_centres().reshape(-1, 2).tolist()):
        state[0], state[1] = x, y
        cells[node] = goal.isSatisfied(state)
    satisfied = np.flatnonzero(cells)
    if len(satisfied) == 0:
        raise GoalRefused(
            ob.PlannerStatus.INVALID_GOAL, "no grid cell's centre satisfies the goal region"
        )
    return GoalTarget(int(satisfied[0]), heuristic=False, cells=cells)


def query_for(
    start: int, target: GoalTarget, heuristic: int, scale: float, cell_cost: np.ndarray | None
) -> search.Query:
    """The search's query from the start node to ``target``."""
    return search.Query(
        start,
        target.node,
        heuristic if target.heuristic else search.ZERO,
        target.nodes,
        target.reach,
        scale,
        target.cells,
        np.zeros(0) if cell_cost is None else cell_cost,
    )
