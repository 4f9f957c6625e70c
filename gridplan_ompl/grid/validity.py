"""Which cells of a grid are valid states, and which moves between neighbours are valid motions.

A move is valid when both cell centres are valid and so are the intermediate states
OMPL's motion validator would check, so every path along valid moves passes
``PathGeometric.check()``. Queries go through ``batch_validity``: batched where the
checker offers it, state by state otherwise. Where the checker also gives each valid
cell a free radius (every state closer than that is valid), a move whose two radii
together exceed its length is valid without looking at its intermediate states: on the
lab that decides nearly every move.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np
from ompl import base as ob

from ..batch_validity import free_radii, motions_valid
from .directions import DIRECTIONS, FORWARD, OPPOSITE
from .spec import GridSpec

# Cells whose radii one call asks for: bounds the temporary arrays on fine grids.
_CELLS_PER_BLOCK = 200_000


@dataclass(frozen=True)
class GridValidity:
    """Cell and move validity, and how the moves were decided: ``certified_moves`` by the
    free radii of their cells, ``checked_moves`` by asking the checker about them. Valid
    moves join valid cells only."""

    spec: GridSpec
    cell_valid: np.ndarray  # bool (nx, ny)
    move_valid: np.ndarray  # bool (8, nx, ny): the move DIRECTIONS[d] from the cell is valid
    certified_moves: int = 0
    checked_moves: int = 0


def compute_grid_validity(
    si: ob.SpaceInformation, spec: GridSpec, should_stop: Callable[[], bool]
) -> GridValidity | None:
    """Cell and move validity of the grid, or None if ``should_stop()`` became true."""
    radii = _cell_radii(si, spec, should_stop)
    if radii is None:
        return None
    move_valid = np.zeros((8, *spec.shape), dtype=bool)
    unsure = np.zeros((len(FORWARD), *spec.shape), dtype=bool)
    forward = np.array(FORWARD, dtype=np.int64)
    lengths = spec.resolution * np.hypot(*DIRECTIONS[forward].T)
    certified = _certify_moves(radii, DIRECTIONS, forward, OPPOSITE, lengths, move_valid, unsure)
    checked = 0
    ny = spec.shape[1]
    for k, d in enumerate(FORWARD):
        nodes = np.flatnonzero(unsure[k])
        if len(nodes) == 0:
            continue
        di, dj = DIRECTIONS[d]
        ok = motions_valid(
            si, spec.node_centres(nodes), spec.node_centres(nodes + di * ny + dj), should_stop
        )
        if ok is None:
            return None
        i, j = np.divmod(nodes[ok], ny)
        move_valid[d, i, j] = True
        move_valid[OPPOSITE[d], i + di, j + dj] = True
        checked += len(nodes)
    return GridValidity(
        spec=spec,
        cell_valid=radii >= 0,
        move_valid=move_valid,
        certified_moves=certified,
        checked_moves=checked,
    )


def _certify_moves(radii, directions, forward, opposite, lengths, move_valid, unsure):
    """Mark the moves (both ways) whose cells' free radii add up to more than their
    length in ``move_valid``, the other moves between valid cells in ``unsure[k]`` (k
    indexing ``forward``); return how many moves were certified."""
    nx, ny = radii.shape
    certified = 0
    for i in range(nx):
        for j in range(ny):
            if radii[i, j] < 0:
                continue
            for k in range(len(forward)):
                d = forward[k]
                ti, tj = i + directions[d, 0], j + directions[d, 1]
                if not (0 <= ti < nx and 0 <= tj < ny) or radii[ti, tj] < 0:
                    continue
                if radii[i, j] + radii[ti, tj] > lengths[k]:
                    move_valid[d, i, j] = True
                    move_valid[opposite[d], ti, tj] = True
                    certified += 1
                else:
                    unsure[k, i, j] = True
    return certified


# Compiled by a call, not a decorator, so that mutmut mutates it (see compilation.py).
_certify_moves = numba.njit(cache=True)(_certify_moves)


def _cell_radii(
    si: ob.SpaceInformation, spec: GridSpec, should_stop: Callable[[], bool]
) -> np.ndarray | None:
    """(nx, ny) free radius of every cell centre (-inf at invalid ones), block by block."""
    nx, ny = spec.shape
    radii = np.empty(spec.shape)
    rows = max(1, _CELLS_PER_BLOCK // ny)
    ys = spec.low[1] + (np.arange(ny) + 0.5) * spec.resolution
    for first in range(0, nx, rows):
        xs = spec.low[0] + (np.arange(first, min(first + rows, nx)) + 0.5) * spec.resolution
        block = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
        answer = free_radii(si, block, should_stop)
        if answer is None:
            return None
        radii[first : first + len(xs)] = answer.reshape(len(xs), ny)
    return radii
