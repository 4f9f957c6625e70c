"""Move rules over a validity grid as plain array functions: footprint and corner cutting."""

from __future__ import annotations

import numpy as np

from .directions import DIRECTIONS


def footprint_accepted(cell_valid: np.ndarray, radius_cells: float) -> np.ndarray:
    """Cells whose every cell with a centre within ``radius_cells`` is valid.

    Cells outside the grid count as invalid: the robot may not hang over the bounds.
    """
    reach = int(np.floor(radius_cells + 1e-9))
    if reach < 1:
        return cell_valid.copy()
    from scipy import ndimage  # here, not at import: it adds 0.1 s to every process

    offsets = np.arange(-reach, reach + 1)
    disk = offsets[:, None] ** 2 + offsets[None, :] ** 2 <= radius_cells**2 + 1e-9
    return ndimage.binary_erosion(cell_valid, structure=disk, border_value=0)


def neighbour(mask: np.ndarray, di: int, dj: int) -> np.ndarray:
    """``mask`` of the cell at (i + di, j + dj) for every cell (False beyond the grid)."""
    shifted = np.zeros_like(mask)
    nx, ny = mask.shape
    src_i = slice(max(di, 0), nx + min(di, 0))
    dst_i = slice(max(-di, 0), nx + min(-di, 0))
    src_j = slice(max(dj, 0), ny + min(dj, 0))
    dst_j = slice(max(-dj, 0), ny + min(-dj, 0))
    shifted[dst_i, dst_j] = mask[src_i, src_j]
    return shifted


def moves_between(accepted: np.ndarray, move_valid: np.ndarray) -> np.ndarray:
    """(8, nx, ny): valid moves that start and end on accepted cells."""
    moves = move_valid & accepted
    for d, (di, dj) in enumerate(DIRECTIONS):
        moves[d] &= neighbour(accepted, di, dj)
    return moves


def forbid_corner_cutting(move_ok: np.ndarray, accepted: np.ndarray) -> np.ndarray:
    """Diagonal moves only where both orthogonal neighbours they pass are accepted."""
    move_ok = move_ok.copy()
    for d, (di, dj) in enumerate(DIRECTIONS):
        if di != 0 and dj != 0:
            move_ok[d] &= neighbour(accepted, di, 0) & neighbour(accepted, 0, dj)
    return move_ok
