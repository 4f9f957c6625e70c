"""Move rules over a validity grid, as compiled loops over a rectangle of cells.

A rule says which cells a path may use (*accepted*: every cell whose centre lies
within the robot's footprint radius is valid; cells beyond the grid count as invalid, so
the robot never hangs over the bounds) and which moves between accepted cells it may
take: every valid motion (``ANY_MOVE``) or, without corner cutting, diagonal ones only
where both cells they pass are accepted too (``NO_CORNER_CUTTING``). The loops work on
flattened cells (``i * ny + j``) over any rectangle, so a graph is computed for a whole
grid at once or tile by tile, with the same answers; allowed moves are one bit per
direction of ``directions.DIRECTIONS``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .directions import DIRECTIONS, FORWARD, OPPOSITE
from .validity import VALID

ANY_MOVE = 0
NO_CORNER_CUTTING = 1

# The moves opposite to the forward ones (west, south and the two diagonals west).
_BACKWARD = np.isin(np.arange(8), OPPOSITE[list(FORWARD)])

# A rectangle of cells [i0, i1) x [j0, j1).
Rectangle = tuple[int, int, int, int]


def footprint_offsets(radius_cells: float) -> np.ndarray:
    """(K, 2) offsets of the cells whose centres lie within ``radius_cells`` of a cell's
    centre (a closed disc, with 1e-9 square cells of slack for a radius given a rounding
    error short of whole cells); (0, 0) first."""
    reach = math.floor(radius_cells + 1e-9)
    steps = np.arange(-reach, reach + 1)
    di, dj = (a.reshape(-1) for a in np.meshgrid(steps, steps, indexing="ij"))
    inside = di * di + dj * dj <= radius_cells**2 + 1e-9
    order = np.argsort(di[inside] ** 2 + dj[inside] ** 2, kind="stable")
    return np.stack([di[inside][order], dj[inside][order]], axis=1).astype(np.int64)


def grown(rectangle: Rectangle, reach: int, shape: tuple[int, int]) -> Rectangle:
    """``rectangle`` grown by ``reach`` cells on every side, within a grid of ``shape``."""
    i0, i1, j0, j1 = rectangle
    nx, ny = shape
    return (max(0, i0 - reach), min(nx, i1 + reach), max(0, j0 - reach), min(ny, j1 + reach))


@numba.njit(cache=True)
def accept_cells(cells, nx, ny, rectangle, footprint, accepted):
    """``accepted[n]`` for the cells n of ``rectangle``: every cell at a footprint offset
    is inside the grid and VALID in ``cells``."""
    i0, i1, j0, j1 = rectangle
    for i in range(i0, i1):
        for j in range(j0, j1):
            ok = True
            for k in range(footprint.shape[0]):
                a, b = i + footprint[k, 0], j + footprint[k, 1]
                if not (0 <= a < nx and 0 <= b < ny) or cells[a * ny + b] != VALID:
                    ok = False
                    break
            accepted[i * ny + j] = ok


@numba.njit(inline="always")
def cells_allow(accepted, nx, ny, i, j, d, directions, rule):
    """Do the cells allow move d from accepted cell (i, j): its target accepted and, for
    a diagonal without corner cutting, both cells it passes too?"""
    di, dj = directions[d, 0], directions[d, 1]
    a, b = i + di, j + dj
    if not (0 <= a < nx and 0 <= b < ny) or not accepted[a * ny + b]:
        return False
    if rule == NO_CORNER_CUTTING and di != 0 and dj != 0:
        return accepted[a * ny + j] and accepted[i * ny + b]
    return True


@numba.njit(cache=True)
def moves_to_decide(accepted, decided, nx, ny, rectangle, rule):
    """(nodes, directions) of the moves from the cells of ``rectangle`` that the cells
    allow and whose motion is not decided yet, each motion once."""
    count = _undecided_moves(accepted, decided, nx, ny, rectangle, rule, None, None)
    nodes = np.empty(count, dtype=np.int64)
    directions = np.empty(count, dtype=np.int64)
    _undecided_moves(accepted, decided, nx, ny, rectangle, rule, nodes, directions)
    return nodes, directions


@numba.njit(cache=True)
def _undecided_moves(accepted, decided, nx, ny, rectangle, rule, nodes, directions):
    """Count the moves ``moves_to_decide`` lists, writing them where arrays are given."""
    i0, i1, j0, j1 = rectangle
    count = 0
    for i in range(i0, i1):
        for j in range(j0, j1):
            n = i * ny + j
            if not accepted[n]:
                continue
            for d in range(8):
                a, b = i + DIRECTIONS[d, 0], j + DIRECTIONS[d, 1]
                # A move back to a cell of the rectangle is listed from there, forward.
                backward = _BACKWARD[d] and i0 <= a < i1 and j0 <= b < j1
                if (
                    not backward
                    and (decided[n] >> d) & 1 == 0
                    and cells_allow(accepted, nx, ny, i, j, d, DIRECTIONS, rule)
                ):
                    if nodes is not None:
                        nodes[count] = n
                        directions[count] = d
                    count += 1
    return count


@numba.njit(cache=True)
def allow_moves(accepted, motions, nx, ny, rectangle, rule, moves):
    """``moves[n]`` for the cells n of ``rectangle``: bit d set where the cells allow
    move d and its motion is valid (``motions``, decided wherever the cells allow)."""
    i0, i1, j0, j1 = rectangle
    for i in range(i0, i1):
        for j in range(j0, j1):
            n = i * ny + j
            bits = 0
            if accepted[n]:
                for d in range(8):
                    if (motions[n] >> d) & 1 and cells_allow(
                        accepted, nx, ny, i, j, d, DIRECTIONS, rule
                    ):
                        bits |= 1 << d
            moves[n] = bits
