"""A planner's graph over a validity grid: accepted cells, allowed moves and the planner's
marks, made ready for the search tile by tile or all at once.

A planner's ``GraphRule`` says how its graph follows from the validity grid: its move
rule (``grid.moves``), its robot footprint, and the per-node marks its expansion rule
reads, if any (a compiled function over a rectangle and how far it looks). A tile is
ready once the cells around it are decided, the motions its moves need are decided,
and its moves and marks are computed: only then does the search read it. A grid that is
complete (a checker with batch queries builds it whole) is made ready in one piece.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from ompl import base as ob

from ..grid.directions import MOVE_COSTS, node_offsets
from ..grid.moves import (
    Rectangle,
    accept_cells,
    allow_moves,
    footprint_offsets,
    grown,
    moves_to_decide,
)
from ..grid.validity import ValidityGrid, decide_cells, decide_motions
from . import search

# States a lazily decided tile asks the checker about, about: enough that the Python work
# of a tile (some 50 us) is small beside its checker calls, few enough that a search does
# not pay for many states it never reaches.
STATES_PER_TILE = 256


def tile_side(states_per_cell: float) -> int:
    """The side, in cells, of the square tiles a lazily decided graph is made ready in,
    for cells whose state and moves take ``states_per_cell`` checker calls."""
    return int(np.clip(round(math.sqrt(STATES_PER_TILE / states_per_cell)), 1, 16))


def _never() -> bool:
    return False


class NotReady(Exception):
    """Raised by code that must read a node that is not ready: make it ready and retry."""

    def __init__(self, node: int) -> None:
        super().__init__(f"node {node} is not ready")
        self.node = node


@dataclass(frozen=True)
class MarksRule:
    """A planner's per-node marks: ``function(graph_arrays, accepted, nx, rectangle)``
    (compiled) writes them for the cells of ``rectangle``, reading moves at most ``reach``
    cells away."""

    function: Callable[..., Any]
    reach: int


@dataclass(frozen=True)
class GraphRule:
    """How a planner's graph follows from the validity grid (equal rules give equal
    graphs, so planners with equal rules share one)."""

    moves: int  # grid.moves.ANY_MOVE or NO_CORNER_CUTTING
    footprint_cells: float  # robot radius in cells (0: the checker models the robot)
    marks: MarksRule | None = None


class SearchGraph:
    """A planner's graph over ``validity``, with ``ready`` telling which nodes' moves and
    marks the search may read. ``accepted`` is (nx, ny) bool: cells a path may use."""

    def __init__(self, validity: ValidityGrid, rule: GraphRule, tile: int) -> None:
        self.validity = validity
        self.rule = rule
        self.tile = tile
        spec = validity.spec
        self.accepted = np.zeros(spec.shape, dtype=np.bool_)
        self.ready = np.zeros(spec.shape, dtype=np.bool_)
        n = spec.cell_count
        self.arrays = search.Graph(
            moves=np.zeros(n, dtype=np.uint8),
            marks=np.zeros(n, dtype=np.uint8),
            ready=self.ready.reshape(-1),
            offsets=node_offsets(spec.shape[1]),
            costs=MOVE_COSTS,
            ny=spec.shape[1],
        )
        self._footprint = footprint_offsets(rule.footprint_cells)
        footprint_reach = int(np.abs(self._footprint).max())
        self._moves_reach = rule.marks.reach if rule.marks else 0
        # Cells decided around a rectangle: its moves' cells, and their footprints.
        self._cells_reach = self._moves_reach + 1 + footprint_reach

    @property
    def spec(self):
        """The grid's geometry (the validity grid's ``GridSpec``)."""
        return self.validity.spec

    def node(self, cell: tuple[int, int]) -> int:
        """The flattened index ``i * ny + j`` of cell (i, j)."""
        return cell[0] * self.spec.shape[1] + cell[1]

    @property
    def move_ok(self) -> np.ndarray:
        """(8, nx, ny) bool: move d from cell (i, j) is allowed (where ready)."""
        bits = self.arrays.moves[None, :] >> np.arange(8, dtype=np.uint8)[:, None]
        return (bits & 1).astype(bool).reshape(8, *self.spec.shape)

    @property
    def complete(self) -> bool:
        """Is every node ready for the search?"""
        return bool(self.ready.all())

    def make_ready_at(
        self, si: ob.SpaceInformation, node: int, should_stop: Callable[[], bool] = _never
    ) -> bool:
        """Make the tile of ``node`` ready; False if ``should_stop()`` came first."""
        i, j = divmod(node, self.spec.shape[1])
        side = self.tile
        i0, j0 = i - i % side, j - j % side
        tile = (i0, min(i0 + side, self.spec.shape[0]), j0, min(j0 + side, self.spec.shape[1]))
        return self.make_ready(si, tile, should_stop)

    def make_ready_around(
        self, si: ob.SpaceInformation, cell: tuple[int, int], should_stop=_never
    ) -> bool:
        """Make ready every tile within one cell of ``cell``."""
        nx, ny = self.spec.shape
        for i in {max(cell[0] - 1, 0), cell[0], min(cell[0] + 1, nx - 1)}:
            for j in {max(cell[1] - 1, 0), cell[1], min(cell[1] + 1, ny - 1)}:
                if not self.ready[i, j] and not self.make_ready_at(si, i * ny + j, should_stop):
                    return False
        return True

    def make_ready(
        self,
        si: ob.SpaceInformation,
        rectangle: Rectangle,
        should_stop: Callable[[], bool] = _never,
    ) -> bool:
        """Decide what the moves and marks of ``rectangle``'s cells depend on, compute
        them and mark the cells ready; False if ``should_stop()`` came first (what was
        decided by then is kept)."""
        validity, shape = self.validity, self.spec.shape
        nx, ny = shape
        window = grown(rectangle, self._cells_reach, shape)
        if not decide_cells(si, validity, window, should_stop):
            return False
        accepted = self.accepted.reshape(-1)
        with_moves = grown(rectangle, self._moves_reach, shape)
        accept_cells(validity.cells, nx, ny, grown(with_moves, 1, shape), self._footprint, accepted)
        if not validity.complete:
            nodes, directions = moves_to_decide(
                accepted, validity.decided, nx, ny, with_moves, self.rule.moves
            )
            if not decide_motions(si, validity, nodes, directions, should_stop):
                return False
        allow_moves(
            accepted, validity.motions, nx, ny, with_moves, self.rule.moves, self.arrays.moves
        )
        if self.rule.marks is not None:
            self.rule.marks.function(self.arrays, accepted, nx, rectangle)
        i0, i1, j0, j1 = rectangle
        self.ready[i0:i1, j0:j1] = True
        return True

    def make_all_ready(
        self, si: ob.SpaceInformation, should_stop: Callable[[], bool] = _never
    ) -> bool:
        """Make every cell ready in one piece."""
        nx, ny = self.spec.shape
        return self.make_ready(si, (0, nx, 0, ny), should_stop)
