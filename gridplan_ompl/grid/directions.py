"""The eight moves between neighbouring grid cells: offsets, costs and opposites."""

from __future__ import annotations

import math

import numpy as np

# The eight moves as (di, dj): east, north, west, south, then the diagonals.
DIRECTIONS = np.array(
    [(1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1)], dtype=np.int64
)
# The move opposite to move d is OPPOSITE[d].
OPPOSITE = np.array([2, 3, 0, 1, 6, 7, 4, 5])
# Every undirected move once: east, north, north-east, south-east.
FORWARD = (0, 1, 4, 7)
# Length of each move in cells.
MOVE_COSTS = np.where((DIRECTIONS != 0).all(axis=1), math.sqrt(2.0), 1.0)


def node_offsets(ny: int) -> np.ndarray:
    """Offset of each move between flattened cell indices ``i * ny + j``."""
    return DIRECTIONS[:, 0] * ny + DIRECTIONS[:, 1]


# The move along (sign di + 1, sign dj + 1); -1 for no move.
MOVE_ALONG = np.array([[6, 2, 5], [3, -1, 1], [7, 0, 4]], dtype=np.int64)
