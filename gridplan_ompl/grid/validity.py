"""Which cells of a grid are valid states and which moves between neighbours are valid
motions, decided all at once or cell by cell as a search reaches them.

A move is valid when both cell centres are valid and so are the intermediate states
OMPL's motion validator would check, so every path along valid moves passes
``PathGeometric.check()``. Queries go through ``batch_validity``: batched where the
checker offers it, state by state otherwise. ``build`` decides the whole grid block by
block; where the checker also gives each valid cell a free radius (every state closer
than that is valid), a move whose two radii together exceed its length is valid
without looking at its intermediate states (on the lab that decides nearly every move).
``decide_cells`` and ``decide_motions`` decide given cells and moves only, for a search
that asks a checker without batch queries about what it reaches.

Everything decided stays decided: a build cut short by a stop request keeps its
finished blocks and goes on from there next time.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np
from ompl import base as ob

from ..batch_validity import free_radii, motions_valid, states_valid
from .directions import DIRECTIONS, FORWARD, OPPOSITE
from .progress import Progress
from .spec import GridSpec

# Cell states of ValidityGrid.cells.
UNKNOWN, VALID, INVALID = 0, 1, 2

# Cells whose radii one block of the build asks for: bounds the temporary arrays.
_CELLS_PER_BLOCK = 200_000


def _never() -> bool:
    return False


def _no_progress(done: int, total: int) -> None:
    pass


@dataclass(eq=False)
class ValidityGrid:
    """Cell and move validity of a grid as far as decided. Nodes are cells flattened as
    ``i * ny + j``; ``cells[n]`` is UNKNOWN, VALID or INVALID; bit d of ``decided[n]``
    is set once move ``DIRECTIONS[d]`` from node n is decided, and then bit d of
    ``motions[n]`` says whether it is valid. Moves are decided both ways at once, and
    only between valid cells (any other move is invalid by definition).
    ``certified_moves`` were decided by free radii, ``checked_moves`` by asking the
    checker."""

    spec: GridSpec
    cells: np.ndarray
    motions: np.ndarray
    decided: np.ndarray
    certified_moves: int = 0
    checked_moves: int = 0
    built_rows: int = 0  # rows of cells (along x) that ``build`` has finished

    @classmethod
    def undecided(cls, spec: GridSpec) -> ValidityGrid:
        """A grid of ``spec`` with nothing decided yet."""
        n = spec.cell_count
        return cls(
            spec,
            np.zeros(n, dtype=np.uint8),
            np.zeros(n, dtype=np.uint8),
            np.zeros(n, dtype=np.uint8),
        )

    @property
    def complete(self) -> bool:
        """Is every cell and move of the grid decided?"""
        return self.built_rows == self.spec.shape[0]

    @property
    def cell_valid(self) -> np.ndarray:
        """(nx, ny) bool: the cells decided valid."""
        return (self.cells == VALID).reshape(self.spec.shape)

    @property
    def move_valid(self) -> np.ndarray:
        """(8, nx, ny) bool: the moves decided valid, by direction."""
        bits = (self.motions & self.decided)[None, :] >> np.arange(8, dtype=np.uint8)[:, None]
        return (bits & 1).astype(bool).reshape(8, *self.spec.shape)


def decide_cells(
    si: ob.SpaceInformation,
    grid: ValidityGrid,
    rectangle: tuple[int, int, int, int],
    should_stop: Callable[[], bool] = _never,
) -> bool:
    """Decide the undecided cells of ``rectangle`` ([i0, i1) x [j0, j1)); False if
    ``should_stop()`` came first (what was decided by then is kept)."""
    i0, i1, j0, j1 = rectangle
    nx, ny = grid.spec.shape
    i, j = np.nonzero(grid.cells.reshape(nx, ny)[i0:i1, j0:j1] == UNKNOWN)
    if len(i) == 0:
        return True
    nodes = (i + i0) * ny + (j + j0)
    valid = states_valid(si, grid.spec.node_centres(nodes), should_stop)
    if valid is None:
        return False
    grid.cells[nodes] = np.where(valid, VALID, INVALID)
    return True


def decide_motions(
    si: ob.SpaceInformation,
    grid: ValidityGrid,
    nodes: np.ndarray,
    directions: np.ndarray,
    should_stop: Callable[[], bool] = _never,
) -> bool:
    """Decide move ``directions[k]`` from ``nodes[k]`` for each k where it is undecided
    (both cells must be decided VALID); False if ``should_stop()`` came first."""
    nodes = np.asarray(nodes, dtype=np.int64)
    directions = np.asarray(directions, dtype=np.int64)
    undecided = (grid.decided[nodes] >> directions.astype(np.uint8)) & 1 == 0
    nodes, directions = nodes[undecided], directions[undecided]
    if len(nodes) == 0:
        return True
    ny = grid.spec.shape[1]
    targets = nodes + DIRECTIONS[directions, 0] * ny + DIRECTIONS[directions, 1]
    valid = motions_valid(
        si, grid.spec.node_centres(nodes), grid.spec.node_centres(targets), should_stop
    )
    if valid is None:
        return False
    _set_moves(grid.decided, grid.motions, nodes, directions, targets, valid, OPPOSITE)
    grid.checked_moves += len(nodes)
    return True


@numba.njit(cache=True)
def _set_moves(decided, motions, nodes, directions, targets, valid, opposite):
    """Record each move as decided, both ways, and valid where ``valid``."""
    for k in range(len(nodes)):
        d = directions[k]
        there = opposite[d]
        decided[nodes[k]] |= np.uint8(1 << d)
        decided[targets[k]] |= np.uint8(1 << there)
        if valid[k]:
            motions[nodes[k]] |= np.uint8(1 << d)
            motions[targets[k]] |= np.uint8(1 << there)


def build(
    si: ob.SpaceInformation,
    grid: ValidityGrid,
    should_stop: Callable[[], bool] = _never,
    progress: Progress = _no_progress,
) -> bool:
    """Decide every cell and every move between valid cells, block by block of rows,
    from the first block not finished yet; False if ``should_stop()`` came first."""
    spec = grid.spec
    nx, ny = spec.shape
    rows = max(1, _CELLS_PER_BLOCK // ny)
    forward = np.array(FORWARD, dtype=np.int64)
    lengths = spec.resolution * np.hypot(*DIRECTIONS[forward].T)
    while grid.built_rows < nx:
        first = grid.built_rows
        last = min(first + rows, nx)
        # The block's cells and the row after it, which its forward moves reach.
        span = min(last + 1, nx)
        radii = _row_radii(si, spec, first, span, should_stop)
        if radii is None:
            return False
        grid.cells[first * ny : span * ny] = np.where(radii.reshape(-1) >= 0, VALID, INVALID)
        unsure = np.zeros((len(forward), last - first, ny), dtype=np.bool_)
        certified = _certify_moves(
            radii, last - first, DIRECTIONS, forward, OPPOSITE, lengths,
            grid.motions.reshape(nx, ny)[first:span], grid.decided.reshape(nx, ny)[first:span],
            unsure,
        )  # fmt: skip
        nodes, directions = _unsure_moves(unsure, forward, first, ny)
        decided = decide_motions(si, grid, nodes, directions, should_stop)
        if not decided:
            return False
        grid.certified_moves += certified
        grid.built_rows = last
        progress(last * ny, nx * ny)
    return True


def _unsure_moves(
    unsure: np.ndarray, forward: np.ndarray, first_row: int, ny: int
) -> tuple[np.ndarray, np.ndarray]:
    """(nodes, directions) of the moves marked in ``unsure[k]`` (k indexing ``forward``)."""
    k, i, j = np.nonzero(unsure)
    return (i + first_row) * ny + j, forward[k]


@numba.njit(cache=True)
def _certify_moves(radii, rows, directions, forward, opposite, lengths, motions, decided, unsure):
    """For the first ``rows`` rows of ``radii`` (each row's free radius, -inf where
    invalid; one more row may follow, which forward moves reach): mark each forward
    move between valid cells whose free radii add up to more than its length as decided
    and valid in ``motions`` and ``decided`` (bit arrays over the same rows, both ways),
    each other one in ``unsure[k]``, where it is not decided yet; return how many were
    certified."""
    nx, ny = radii.shape
    certified = 0
    for i in range(rows):
        for j in range(ny):
            if radii[i, j] < 0:
                continue
            for k in range(len(forward)):
                d = forward[k]
                ti, tj = i + directions[d, 0], j + directions[d, 1]
                if not (0 <= ti < nx and 0 <= tj < ny) or radii[ti, tj] < 0:
                    continue
                if (decided[i, j] >> d) & 1:
                    continue
                if radii[i, j] + radii[ti, tj] > lengths[k]:
                    there = opposite[d]
                    motions[i, j] |= np.uint8(1 << d)
                    decided[i, j] |= np.uint8(1 << d)
                    motions[ti, tj] |= np.uint8(1 << there)
                    decided[ti, tj] |= np.uint8(1 << there)
                    certified += 1
                else:
                    unsure[k, i, j] = True
    return certified


def _row_radii(
    si: ob.SpaceInformation,
    spec: GridSpec,
    first: int,
    end: int,
    should_stop: Callable[[], bool],
) -> np.ndarray | None:
    """(end - first, ny) free radius of every cell centre of rows [first, end) (-inf at
    invalid ones), or None if ``should_stop()`` became true."""
    ny = spec.shape[1]
    xs = spec.low[0] + (np.arange(first, end) + 0.5) * spec.resolution
    ys = spec.low[1] + (np.arange(ny) + 0.5) * spec.resolution
    block = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
    answer = free_radii(si, block, should_stop)
    return None if answer is None else answer.reshape(end - first, ny)
