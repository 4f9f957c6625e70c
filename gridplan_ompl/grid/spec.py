"""Cell geometry of a regular grid over 2D state-space bounds.

Cell ``(i, j)`` has its centre at ``(lo_x + (i + 0.5) r, lo_y + (j + 0.5) r)``; each axis
has ``floor((hi - lo) / r + 1e-9)`` cells. Arrays over the grid are indexed ``[i, j]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from ompl import base as ob

from ..checks import positive_number
from ..errors import GridplanInputError

# Grids larger than this are refused: validity alone would take minutes and gigabytes.
MAX_CELLS = 25_000_000


@dataclass(frozen=True)
class GridSpec:
    low: np.ndarray  # (2,) lower bounds of the space
    high: np.ndarray  # (2,) upper bounds
    resolution: float
    shape: tuple[int, int]  # cells along x, along y

    @classmethod
    def from_bounds(cls, low, high, resolution: float) -> GridSpec:
        """The grid of ``resolution`` cells over the box from ``low`` to ``high``, anchored at
        ``low`` (a remainder short of a cell is left out). GridplanInputError for a resolution
        that is not positive, coarser than the box, or gives more than MAX_CELLS cells (the
        message names the coarsest that fits)."""
        low, high = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
        resolution = positive_number(resolution, "grid resolution (m)")
        extent = high - low
        nx, ny = (int(v) for v in np.floor(extent / resolution + 1e-9))
        shape = (nx, ny)
        if min(shape) < 1:
            raise GridplanInputError(
                f"grid resolution {resolution} m is coarser than the space "
                f"({extent[0]:g} x {extent[1]:g}); use at most {extent.min():g} m"
            )
        if shape[0] * shape[1] > MAX_CELLS:
            # Rounded up to 3 significant digits, so that the advice is itself accepted.
            finest = math.sqrt(extent[0] * extent[1] / MAX_CELLS)
            scale = 10.0 ** (2 - math.floor(math.log10(finest)))
            finest = math.ceil(finest * scale) / scale
            raise GridplanInputError(
                f"grid resolution {resolution} m gives {shape[0]} x {shape[1]} cells, more than "
                f"{MAX_CELLS:,}; use a resolution of at least {finest:g} m"
            )
        return cls(low=low, high=high, resolution=resolution, shape=shape)

    @classmethod
    def from_space(cls, space: ob.StateSpace, resolution: float) -> GridSpec:
        """``from_bounds`` over a 2D RealVectorStateSpace's bounds; GridplanInputError for
        another dimension."""
        if space.getDimension() != 2:
            raise GridplanInputError(
                "grid planners need a 2D RealVectorStateSpace, "
                f"got dimension {space.getDimension()}"
            )
        bounds = space.getBounds()
        return cls.from_bounds(bounds.low, bounds.high, resolution)

    @property
    def cell_count(self) -> int:
        """Number of cells, ``nx * ny``."""
        return self.shape[0] * self.shape[1]

    def centre(self, i: int, j: int) -> tuple[float, float]:
        """The centre (x, y) of cell (i, j), in the space's units."""
        r = self.resolution
        return (float(self.low[0] + (i + 0.5) * r), float(self.low[1] + (j + 0.5) * r))

    def cell_centres(self) -> np.ndarray:
        """(nx, ny, 2) array of every cell centre."""
        xs = self.low[0] + (np.arange(self.shape[0]) + 0.5) * self.resolution
        ys = self.low[1] + (np.arange(self.shape[1]) + 0.5) * self.resolution
        return np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1)

    def node_centres(self, nodes: np.ndarray) -> np.ndarray:
        """(K, 2) centres of flattened cell indices ``i * ny + j``."""
        i, j = np.divmod(np.asarray(nodes), self.shape[1])
        return self.low + (np.stack([i, j], axis=-1) + 0.5) * self.resolution

    def cell_of(self, x: float, y: float) -> tuple[int, int] | None:
        """The cell containing (x, y); points on the upper bound belong to the last cell."""
        if not (self.low[0] <= x <= self.high[0] and self.low[1] <= y <= self.high[1]):
            return None
        i = min(int((x - self.low[0]) / self.resolution), self.shape[0] - 1)
        j = min(int((y - self.low[1]) / self.resolution), self.shape[1] - 1)
        return (i, j)
