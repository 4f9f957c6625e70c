"""Validity of a disk robot on an occupancy grid: the exact disk test against blocked cells.

Each blocked cell is the closed square it covers; the robot is the disk of ``radius``
around (x, y). A position is valid when the disk's interior misses every blocked square,
i.e. the centre is at least ``radius`` from each of them (touching is allowed).
``radius == 0`` is a point robot: valid unless the point lies in the interior of the
blocked area, that is when some cell whose closed square holds the point is free (a point
on the edge between a free and a blocked cell is valid, and so is the corner where two
free cells touch diagonally). Cells beyond the grid are all blocked or all free.

The test is compiled (numba) and shared by the one-state and the batch queries, so they
give the same answers. A distance raster of the blocked cells settles most queries
without looking at the cells around the robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from ompl import base as ob

from ..checks import finite_number, non_negative_number, positive_number
from ..errors import GridplanInputError
from .checker import ModelValidityChecker

_SQRT2 = math.sqrt(2.0)
# Relative slack of the raster shortcut, far above rounding error and far below any cell.
_SHORTCUT_SLACK = 1e-9


@dataclass(frozen=True)
class OccupancyGrid:
    """Blocked cells of a regular grid: cell (i, j) is the closed square
    ``[x0 + i r, x0 + (i + 1) r] x [y0 + j r, y0 + (j + 1) r]`` with ``(x0, y0) = origin``
    and ``r = resolution``; ``blocked`` is indexed ``[i, j]`` (i along x)."""

    blocked: np.ndarray
    origin: tuple[float, float]
    resolution: float
    beyond_blocked: bool = True

    def __post_init__(self) -> None:
        blocked = np.asarray(self.blocked)
        if blocked.ndim != 2 or blocked.dtype != np.bool_ or 0 in blocked.shape:
            raise GridplanInputError(
                f"an occupancy grid needs a non-empty 2D bool array, got shape {blocked.shape} "
                f"of {blocked.dtype}"
            )
        origin = tuple(finite_number(v, "occupancy grid origin (m)") for v in self.origin)
        if len(origin) != 2:
            raise GridplanInputError(f"occupancy grid origin must be (x, y), got {self.origin}")
        object.__setattr__(self, "blocked", np.ascontiguousarray(blocked))
        object.__setattr__(self, "origin", origin)
        resolution = positive_number(self.resolution, "occupancy grid resolution (m)")
        object.__setattr__(self, "resolution", resolution)

    @property
    def shape(self) -> tuple[int, int]:
        return self.blocked.shape

    @property
    def bounds(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """``((x_min, y_min), (x_max, y_max))`` of the grid's cells, in metres."""
        (x0, y0), r = self.origin, self.resolution
        return ((x0, y0), (x0 + self.shape[0] * r, y0 + self.shape[1] * r))


class OccupancyDiskModel:
    """The disk test of one radius on one grid: ``is_valid``, ``are_valid`` and
    ``interior_motions_valid`` (the batch protocols of ``batch_validity``)."""

    def __init__(self, grid: OccupancyGrid, radius: float) -> None:
        self.grid = grid
        self.radius = non_negative_number(radius, "robot radius (m)")
        self._args = (
            grid.blocked,
            _clearance_cells(grid),
            *grid.origin,
            grid.resolution,
            self.radius,
            grid.beyond_blocked,
        )

    def is_valid(self, x: float, y: float) -> bool:
        return bool(_position_valid(float(x), float(y), *self._args))

    def are_valid(self, points: np.ndarray) -> np.ndarray:
        """``is_valid`` of each row of an (N, 2) array, as an (N,) bool array."""
        points = np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
        return _positions_valid(points, *self._args)

    def interior_motions_valid(
        self, starts: np.ndarray, ends: np.ndarray, segments: int
    ) -> np.ndarray:
        """Are the states at fractions k / segments (0 < k < segments) of each straight
        motion valid? The states are interpolated as OMPL's RealVectorStateSpace does."""
        starts = np.ascontiguousarray(starts, dtype=float).reshape(-1, 2)
        ends = np.ascontiguousarray(ends, dtype=float).reshape(-1, 2)
        return _interiors_valid(starts, ends, int(segments), *self._args)


class OccupancyValidityChecker(ModelValidityChecker):
    """OMPL checker of the disk test, with the batch queries of ``batch_validity``."""

    def __init__(self, si: ob.SpaceInformation, model: OccupancyDiskModel) -> None:
        super().__init__(si, model)


def _clearance_cells(grid: OccupancyGrid) -> np.ndarray:
    """(nx, ny) distance in cells from each cell's centre to the nearest blocked cell's
    centre, cells beyond the grid included (inf where nothing is blocked)."""
    from scipy import ndimage  # here, not at import: it adds 0.1 s to every process

    padded = np.pad(grid.blocked, 1, constant_values=grid.beyond_blocked)
    if not padded.any():
        return np.full(grid.shape, np.inf)
    # Contiguous, as the grid: one compiled signature serves every grid.
    return np.ascontiguousarray(ndimage.distance_transform_edt(~padded)[1:-1, 1:-1])


def _blocked_at(blocked, i, j, beyond_blocked):
    if 0 <= i < blocked.shape[0] and 0 <= j < blocked.shape[1]:
        return blocked[i, j]
    return beyond_blocked


# Compiled by a call, not a decorator, so that mutmut mutates it (see compilation.py).
_blocked_at = numba.njit(cache=True)(_blocked_at)


def _position_valid(x, y, blocked, clearance, x0, y0, resolution, radius, beyond_blocked):
    if not (math.isfinite(x) and math.isfinite(y)):
        return False
    u = (x - x0) / resolution
    v = (y - y0) / resolution
    reach = radius / resolution + 3.0
    nx, ny = blocked.shape
    if u < -reach or v < -reach or u > nx + reach or v > ny + reach:
        return not beyond_blocked  # every cell the robot can touch lies beyond the grid
    i = math.floor(u)
    j = math.floor(v)
    if radius == 0.0:
        # Is the point on the closed square of a free cell? One of the cells around the
        # cell it falls in, when it lies on a border.
        for a in range(i - 1, i + 2):
            if _gap(x, x0 + a * resolution, x0 + (a + 1) * resolution) > 0.0:
                continue
            for b in range(j - 1, j + 2):
                on_square = _gap(y, y0 + b * resolution, y0 + (b + 1) * resolution) == 0.0
                if on_square and not _blocked_at(blocked, a, b, beyond_blocked):
                    return True
        return False
    if 0 <= i < nx and 0 <= j < ny:
        if blocked[i, j]:
            return False
        # The point is within half a cell diagonal of its cell's centre, and every blocked
        # square within half a diagonal of its own centre.
        lower_bound = (clearance[i, j] - _SQRT2) * resolution
        if lower_bound > radius * (1.0 + _SHORTCUT_SLACK):
            return True
    # Exact test against the cells whose squares may come within the radius.
    radius_squared = radius * radius
    for a in range(_first_cell(x, radius, x0, resolution), _end_cell(x, radius, x0, resolution)):
        dx = _gap(x, x0 + a * resolution, x0 + (a + 1) * resolution)
        if dx >= radius:
            continue
        for b in range(
            _first_cell(y, radius, y0, resolution), _end_cell(y, radius, y0, resolution)
        ):
            if not _blocked_at(blocked, a, b, beyond_blocked):
                continue
            dy = _gap(y, y0 + b * resolution, y0 + (b + 1) * resolution)
            if dx * dx + dy * dy < radius_squared:
                return False
    return True


_position_valid = numba.njit(cache=True)(_position_valid)


# The window of cells is one cell wider on each side than the division says: rounding
# may put a square's computed edge within the radius although the quotient says not.
def _first_cell(x, radius, x0, resolution):
    return math.floor((x - radius - x0) / resolution) - 1


_first_cell = numba.njit(cache=True)(_first_cell)


def _end_cell(x, radius, x0, resolution):
    return math.floor((x + radius - x0) / resolution) + 2


_end_cell = numba.njit(cache=True)(_end_cell)


def _gap(x, low, high):
    """Distance from ``x`` to the interval [low, high] along one axis."""
    if x < low:
        return low - x
    if x > high:
        return x - high
    return 0.0


_gap = numba.njit(cache=True)(_gap)


def _positions_valid(points, blocked, clearance, x0, y0, resolution, radius, beyond_blocked):
    valid = np.empty(points.shape[0], dtype=np.bool_)
    for k in range(points.shape[0]):
        valid[k] = _position_valid(
            points[k, 0], points[k, 1], blocked, clearance, x0, y0, resolution, radius,
            beyond_blocked,
        )  # fmt: skip
    return valid


_positions_valid = numba.njit(cache=True)(_positions_valid)


def _interiors_valid(
    starts, ends, segments, blocked, clearance, x0, y0, resolution, radius, beyond_blocked
):
    valid = np.ones(starts.shape[0], dtype=np.bool_)
    for m in range(starts.shape[0]):
        sx, sy = starts[m, 0], starts[m, 1]
        dx, dy = ends[m, 0] - sx, ends[m, 1] - sy
        for k in range(1, segments):
            t = k / segments
            if not _position_valid(
                sx + dx * t, sy + dy * t, blocked, clearance, x0, y0, resolution, radius,
                beyond_blocked,
            ):  # fmt: skip
                valid[m] = False
                break
    return valid


_interiors_valid = numba.njit(cache=True)(_interiors_valid)
