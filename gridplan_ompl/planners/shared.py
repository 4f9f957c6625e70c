"""What grid planners on one validity checker share: the validity grid, the graphs of
their rules over it and idle search arrays.

Every planner instance on the same checker object, space bounds, motion-check
resolution and grid resolution gets the same ``SharedGrid``: what one planner's search
had the checker decide, the next planner reads (four planners on one checker ask it no
more than one does), and a Benchmark's later runs pay for nothing.

A checker written in Python (ours, or a user's ``StateValidityChecker`` subclass) keeps
its grids for as long as it lives (a ``WeakKeyDictionary`` of plain data), so planners
made one after another on it share them too. A checker that cannot be weakly referenced
(OMPL's own, or the wrapper OMPL makes of a plain Python function) is found by its
``id``: its grid holds it, which keeps that id from being reused while the grid lives.
Such a grid lives while a planner holds it or while it is among the last few grids used
(``RECENT_GRIDS``), so that planners made one after another on a setup share it too; the
recent ones are let go at exit, before nanobind looks for objects still alive, so a
script ends without its leak warnings.

The checker must not change its answers under a planner (OMPL assumes the same):
``clear()`` forgets a planner's search, not what the checker answered.
"""

from __future__ import annotations

import atexit
import collections
import math
import weakref
from dataclasses import dataclass, field

import numpy as np
from ompl import base as ob

from ..batch_validity import clearances
from ..grid import GridSpec, ValidityGrid
from .graph import GraphRule, SearchGraph, tile_side
from .objectives import clearance_needed
from .search import SearchState


@dataclass(eq=False)
class SharedGrid:
    """The validity grid of one checker at one resolution, the graphs of the planners'
    rules over it, and the search arrays that planners on it are not using. ``checker``
    is held only for a checker found by its id."""

    validity: ValidityGrid
    tile: int  # side of the tiles its graphs are made ready in, where decided lazily
    checker: object | None = None
    graphs: dict[GraphRule, SearchGraph] = field(default_factory=dict)
    idle_searches: list[SearchState] = field(default_factory=list)
    # (exact up to, clearance of every cell centre), once an objective has asked for it
    _clearances: tuple[float, np.ndarray] | None = None

    def clearances(
        self, si: ob.SpaceInformation, objective: ob.OptimizationObjective | None
    ) -> np.ndarray:
        """The checker's clearance at every cell centre, as exact as ``objective`` needs;
        asked of the checker once per grid (every cell, whatever a search reaches)."""
        up_to = clearance_needed(objective)
        if self._clearances is None or self._clearances[0] < up_to:
            centres = self.validity.spec.cell_centres().reshape(-1, 2)
            self._clearances = (up_to, clearances(si, centres, up_to))
        return self._clearances[1]

    def graph(self, rule: GraphRule) -> SearchGraph:
        """The graph of ``rule`` over this grid, made on first use."""
        if rule not in self.graphs:
            self.graphs[rule] = SearchGraph(self.validity, rule, self.tile)
        return self.graphs[rule]

    def borrow_search(self) -> SearchState:
        """Search arrays for this grid, reset; give them back with ``return_search``."""
        try:
            state = self.idle_searches.pop()
        except IndexError:
            return SearchState(self.validity.spec.cell_count)
        state.reset()
        return state

    def return_search(self, state: SearchState) -> None:
        """Keep a finished search's arrays for the next planner (one idle set at most)."""
        # One idle set is enough: planners on one setup solve one after the other.
        if not self.idle_searches:
            self.idle_searches.append(state)


_BY_CHECKER: weakref.WeakKeyDictionary[object, dict[tuple, SharedGrid]] = (
    weakref.WeakKeyDictionary()
)
_BY_ID: weakref.WeakValueDictionary[tuple, SharedGrid] = weakref.WeakValueDictionary()
# Grids of checkers found by id that stay alive after their last planner: the most recent.
RECENT_GRIDS = 4
_RECENT: collections.deque[SharedGrid] = collections.deque(maxlen=RECENT_GRIDS)
atexit.register(_RECENT.clear)


def shared_grid(si: ob.SpaceInformation, resolution: float) -> SharedGrid:
    """The grid of ``si``'s current checker at ``resolution``, made on first use."""
    checker = si.getStateValidityChecker()
    space = si.getStateSpace()
    bounds = space.getBounds()
    key = (
        tuple(bounds.low),
        tuple(bounds.high),
        resolution,
        space.getLongestValidSegmentLength(),
        space.getValidSegmentCountFactor(),
    )
    try:
        grids = _BY_CHECKER.setdefault(checker, {})
    except TypeError:  # not weakly referenceable
        grid = _BY_ID.get((id(checker), *key))
        if grid is None:
            grid = _BY_ID[(id(checker), *key)] = _new_grid(si, resolution, checker)
        if grid in _RECENT:
            _RECENT.remove(grid)
        _RECENT.appendleft(grid)
        return grid
    if key not in grids:
        grids[key] = _new_grid(si, resolution, None)
    return grids[key]


def _new_grid(si: ob.SpaceInformation, resolution: float, checker: object | None) -> SharedGrid:
    spec = GridSpec.from_space(si.getStateSpace(), resolution)
    return SharedGrid(ValidityGrid.undecided(spec), tile_side(states_per_cell(si, spec)), checker)


def states_per_cell(si: ob.SpaceInformation, spec: GridSpec) -> float:
    """Checker calls a cell's state and its four forward moves take, one state at a time:
    the cell centre and each move's interior states (OMPL's segments less one)."""
    space = si.getStateSpace()
    step = space.getLongestValidSegmentLength()
    lengths = spec.resolution * np.array([1.0, 1.0, math.sqrt(2.0), math.sqrt(2.0)])
    segments = space.getValidSegmentCountFactor() * np.ceil(lengths / step)
    return float(1 + (segments - 1).sum())
