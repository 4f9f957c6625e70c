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

A motion is checked as OMPL's discrete motion validator checks it, state by state at
fractions k / segments, but without visiting every state: the distance from a point to
a blocked square is convex along a segment, so a segment's state nearest a square is one
of the two around the segment's point nearest it, and only a square that comes within
the radius of the segment can make a state invalid. So for each blocked square the
segment's swept disc reaches, a motion asks the disk test about those few states (the
same test, the same floating-point states), or decides at once where the square lies
deep inside the swept disc. ``free_radii`` gives each valid position the distance it may
move and stay valid (the distance to the nearest blocked square less the radius), which
certifies most grid moves without a motion check at all.
"""

from __future__ import annotations

import hashlib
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
        """The grid's size in cells, (columns along x, rows along y)."""
        return self.blocked.shape

    @property
    def bounds(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """``((x_min, y_min), (x_max, y_max))`` of the grid's cells, in metres."""
        (x0, y0), r = self.origin, self.resolution
        return ((x0, y0), (x0 + self.shape[0] * r, y0 + self.shape[1] * r))


class OccupancyDiskModel:
    """The disk test of one radius on one grid: ``is_valid``, and the batch queries of
    ``batch_validity``: ``are_valid``, ``free_radii`` and ``interior_motions_valid``."""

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
        """Does the robot's disk at (x, y) (m) overlap no blocked cell (touching allowed)?"""
        return bool(_position_valid(float(x), float(y), *self._args))

    def content_digest(self) -> bytes:
        """A digest of all the answers depend on: the blocked cells, where the grid lies,
        what lies beyond it and the radius."""
        grid = self.grid
        digest = hashlib.sha256(b"occupancy")
        digest.update(np.array(grid.shape, dtype=np.int64).tobytes())
        digest.update(np.packbits(grid.blocked).tobytes())
        digest.update(np.array([*grid.origin, grid.resolution, self.radius]).tobytes())
        digest.update(bytes([grid.beyond_blocked]))
        return digest.digest()

    def are_valid(self, points: np.ndarray) -> np.ndarray:
        """``is_valid`` of each row of an (N, 2) array, as an (N,) bool array."""
        points = np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
        return _positions_valid(points, *self._args)

    def clearance(self, x: float, y: float) -> float:
        """The distance from the robot's disk to the nearest blocked square; 0 where
        invalid."""
        return float(self.clearances(np.array([[x, y]]))[0])

    def clearances(self, points: np.ndarray, up_to: float = math.inf) -> np.ndarray:
        """``clearance`` of each row of an (N, 2) array, exact where below ``up_to`` (and at
        least ``up_to`` elsewhere: far from every blocked square, finding the nearest one
        exactly takes time that a caller who needs no more than ``up_to`` spares)."""
        points = np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
        return _clearances(points, float(up_to), *self._args)

    def free_radii(self, points: np.ndarray) -> np.ndarray:
        """For each row of an (N, 2) array: -inf where invalid, else a distance r >= 0 such
        that every position closer than r is valid too; (N,) float."""
        points = np.ascontiguousarray(points, dtype=float).reshape(-1, 2)
        return _free_radii(points, *self._args)

    def interior_motions_valid(
        self, starts: np.ndarray, ends: np.ndarray, segments: int
    ) -> np.ndarray:
        """Are the states at fractions k / segments (0 < k < segments) of each straight
        motion between valid positions valid? The states are interpolated as OMPL's
        RealVectorStateSpace does, and the answers are those of asking ``is_valid`` about
        each of them (the module's docstring says how fewer are asked)."""
        starts = np.ascontiguousarray(starts, dtype=float).reshape(-1, 2)
        ends = np.ascontiguousarray(ends, dtype=float).reshape(-1, 2)
        return _interiors_valid(starts, ends, int(segments), *self._args)


class OccupancyValidityChecker(ModelValidityChecker):
    """OMPL checker of the disk test, with the batch queries of ``batch_validity``."""

    model: OccupancyDiskModel

    def __init__(self, si: ob.SpaceInformation, model: OccupancyDiskModel) -> None:
        super().__init__(si, model)


def _clearance_cells(grid: OccupancyGrid) -> np.ndarray:
    """(nx, ny) distance in cells from each cell's centre to the nearest blocked cell's
    centre, cells beyond the grid included (inf where nothing is blocked), as float32
    rounded down (4 bytes a cell; the shortcuts that read it need a lower bound)."""
    padded = np.pad(grid.blocked, 1, constant_values=grid.beyond_blocked)
    if not padded.any():
        return np.full(grid.shape, np.inf, dtype=np.float32)
    return _distance_transform(padded)


# Squared distances stand for "no blocked cell" with this: far above any on a grid.
_FAR = 1e20


@numba.njit(cache=True)
def _distance_transform(padded):
    """The exact Euclidean distance transform of ``padded`` (True: blocked) inside its
    one-cell border, by Felzenszwalb and Huttenlocher's separable lower envelope of
    parabolas ("Distance transforms of sampled functions", 2012): columns first, into
    int32 squared distances, then rows, written as float32 rounded down. About 9 bytes a
    cell, where scipy's transform takes some 40."""
    nx, ny = padded.shape
    squared = np.empty((nx, ny), dtype=np.int32)
    column = np.empty(nx)
    out_column = np.empty(nx)
    hull = np.empty(max(nx, ny), dtype=np.int64)
    bounds = np.empty(max(nx, ny) + 1)
    for j in range(ny):
        for i in range(nx):
            column[i] = 0.0 if padded[i, j] else _FAR
        _envelope(column, nx, out_column, hull, bounds)
        for i in range(nx):
            value = out_column[i]
            squared[i, j] = 2**31 - 1 if value >= _FAR else np.int32(value)
    out = np.empty((nx - 2, ny - 2), dtype=np.float32)
    row = np.empty(ny)
    out_row = np.empty(ny)
    for i in range(1, nx - 1):
        for j in range(ny):
            row[j] = _FAR if squared[i, j] == 2**31 - 1 else float(squared[i, j])
        _envelope(row, ny, out_row, hull, bounds)
        for j in range(1, ny - 1):
            exact = math.sqrt(out_row[j])
            value = np.float32(exact)
            if value > exact:
                value = np.nextafter(value, np.float32(0.0))
            out[i - 1, j - 1] = value
    return out


@numba.njit(cache=True)
def _envelope(f, n, d, hull, bounds):
    """d[q] = min over p of (q - p)^2 + f[p], for q < n (f >= 0, _FAR for none)."""
    k = 0
    hull[0] = 0
    bounds[0] = -np.inf
    bounds[1] = np.inf
    for q in range(1, n):
        p = hull[k]
        s = ((f[q] + q * q) - (f[p] + p * p)) / (2.0 * (q - p))
        while s <= bounds[k]:
            k -= 1
            p = hull[k]
            s = ((f[q] + q * q) - (f[p] + p * p)) / (2.0 * (q - p))
        k += 1
        hull[k] = q
        bounds[k] = s
        bounds[k + 1] = np.inf
    k = 0
    for q in range(n):
        while bounds[k + 1] < q:
            k += 1
        p = hull[k]
        d[q] = (q - p) * (q - p) + f[p]


@numba.njit(cache=True)
def _blocked_at(blocked, i, j, beyond_blocked):
    if 0 <= i < blocked.shape[0] and 0 <= j < blocked.shape[1]:
        return blocked[i, j]
    return beyond_blocked


@numba.njit(cache=True)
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


# The window of cells is one cell wider on each side than the division says: rounding
# may put a square's computed edge within the radius although the quotient says not.
@numba.njit(cache=True)
def _first_cell(x, radius, x0, resolution):
    return math.floor((x - radius - x0) / resolution) - 1


@numba.njit(cache=True)
def _end_cell(x, radius, x0, resolution):
    return math.floor((x + radius - x0) / resolution) + 2


@numba.njit(cache=True)
def _gap(x, low, high):
    """Distance from ``x`` to the interval [low, high] along one axis."""
    if x < low:
        return low - x
    if x > high:
        return x - high
    return 0.0


@numba.njit(cache=True)
def _positions_valid(points, blocked, clearance, x0, y0, resolution, radius, beyond_blocked):
    valid = np.empty(points.shape[0], dtype=np.bool_)
    for k in range(points.shape[0]):
        valid[k] = _position_valid(
            points[k, 0], points[k, 1], blocked, clearance, x0, y0, resolution, radius,
            beyond_blocked,
        )  # fmt: skip
    return valid


# A motion whose swept box is wider than this many cells is checked state by state.
_MOST_CELLS_SWEPT = 64


@numba.njit(cache=True)
def _interiors_valid(
    starts, ends, segments, blocked, clearance, x0, y0, resolution, radius, beyond_blocked
):
    valid = np.ones(starts.shape[0], dtype=np.bool_)
    for m in range(starts.shape[0]):
        valid[m] = _interior_valid(
            starts[m, 0], starts[m, 1], ends[m, 0], ends[m, 1], segments, blocked, clearance,
            x0, y0, resolution, radius, beyond_blocked,
        )  # fmt: skip
    return valid


@numba.njit(cache=True)
def _interior_valid(
    sx, sy, ex, ey, segments, blocked, clearance, x0, y0, resolution, radius, beyond_blocked
):
    """Are the states at k / segments (0 < k < segments) of the motion valid? For each
    blocked square within reach, only the states around the motion's point nearest it
    are asked (see the module's docstring)."""
    if segments < 2:
        return True
    dx, dy = ex - sx, ey - sy
    reach = radius + resolution
    a0 = math.floor((min(sx, ex) - reach - x0) / resolution) - 1
    a1 = math.floor((max(sx, ex) + reach - x0) / resolution) + 2
    b0 = math.floor((min(sy, ey) - reach - y0) / resolution) - 1
    b1 = math.floor((max(sy, ey) + reach - y0) / resolution) + 2
    if a1 - a0 > _MOST_CELLS_SWEPT or b1 - b0 > _MOST_CELLS_SWEPT or dx == dy == 0.0:
        return _states_valid(
            sx, sy, dx, dy, 1, segments, segments, blocked, clearance, x0, y0, resolution,
            radius, beyond_blocked,
        )  # fmt: skip
    # States this far apart along the motion: one lies within half of it of any point.
    spacing = math.sqrt(dx * dx + dy * dy) / segments
    for a in range(a0, a1):
        for b in range(b0, b1):
            if not _blocked_at(blocked, a, b, beyond_blocked):
                continue
            qx0, qy0 = x0 + a * resolution, y0 + b * resolution
            qx1, qy1 = qx0 + resolution, qy0 + resolution
            t, distance, first, last = _nearest_to_square(sx, sy, dx, dy, qx0, qy0, qx1, qy1)
            if radius > 0.0:
                if distance >= radius * (1.0 + _SHORTCUT_SLACK):
                    continue
                if distance + spacing / 2 < radius * (1.0 - _SHORTCUT_SLACK):
                    return False
                if not _states_around(
                    t, sx, sy, dx, dy, segments, blocked, clearance, x0, y0, resolution,
                    radius, beyond_blocked,
                ):  # fmt: skip
                    return False
            elif first <= last:  # a point robot: the segment meets the closed square
                for centre in (first, t, last):
                    if not _states_around(
                        centre, sx, sy, dx, dy, segments, blocked, clearance, x0, y0,
                        resolution, radius, beyond_blocked,
                    ):  # fmt: skip
                        return False
    return True


@numba.njit(cache=True)
def _states_around(
    t, sx, sy, dx, dy, segments, blocked, clearance, x0, y0, resolution, radius, beyond_blocked
):
    """Are the motion's interior states next to fraction t (two either side) valid?"""
    k = math.floor(t * segments)
    return _states_valid(
        sx, sy, dx, dy, max(1, k - 1), min(segments, k + 3), segments, blocked, clearance,
        x0, y0, resolution, radius, beyond_blocked,
    )  # fmt: skip


@numba.njit(cache=True)
def _states_valid(
    sx, sy, dx, dy, first, end, segments, blocked, clearance, x0, y0, resolution, radius,
    beyond_blocked,
):  # fmt: skip
    """Are the states k = first .. end - 1 of the motion valid, interpolated as OMPL's
    RealVectorStateSpace does?"""
    for k in range(first, end):
        t = k / segments
        if not _position_valid(
            sx + dx * t, sy + dy * t, blocked, clearance, x0, y0, resolution, radius,
            beyond_blocked,
        ):  # fmt: skip
            return False
    return True


@numba.njit(cache=True)
def _nearest_to_square(sx, sy, dx, dy, qx0, qy0, qx1, qy1):
    """(t, distance, first, last) of the segment s + t d, 0 <= t <= 1, and the closed
    square [qx0, qx1] x [qy0, qy1]: where it comes nearest the square and how near, and
    the range of t over which it lies in the square (first > last where it misses it).
    Where it passes through the square, t is the middle of that range."""
    first, last = 0.0, 1.0
    for start, step, low, high in ((sx, dx, qx0, qx1), (sy, dy, qy0, qy1)):
        if step == 0.0:
            if start < low or start > high:
                first, last = 1.0, 0.0
        else:
            enter, leave = (low - start) / step, (high - start) / step
            first = max(first, min(enter, leave))
            last = min(last, max(enter, leave))
    if first <= last:
        return (first + last) / 2, 0.0, first, last
    # Disjoint: the nearest points are an end of the segment or a corner of the square.
    best_t, best = 0.0, _square_distance(sx, sy, qx0, qy0, qx1, qy1)
    at_end = _square_distance(sx + dx, sy + dy, qx0, qy0, qx1, qy1)
    if at_end < best:
        best_t, best = 1.0, at_end
    length_squared = dx * dx + dy * dy
    for cx, cy in ((qx0, qy0), (qx1, qy0), (qx0, qy1), (qx1, qy1)):
        t = min(1.0, max(0.0, ((cx - sx) * dx + (cy - sy) * dy) / length_squared))
        gap = math.hypot(sx + dx * t - cx, sy + dy * t - cy)
        if gap < best:
            best_t, best = t, gap
    return best_t, best, first, last


@numba.njit(cache=True)
def _square_distance(x, y, qx0, qy0, qx1, qy1):
    return math.hypot(_gap(x, qx0, qx1), _gap(y, qy0, qy1))


@numba.njit(cache=True)
def _free_radii(points, blocked, clearance, x0, y0, resolution, radius, beyond_blocked):
    radii = np.empty(points.shape[0])
    for k in range(points.shape[0]):
        radii[k] = _free_radius(
            points[k, 0], points[k, 1], blocked, clearance, x0, y0, resolution, radius,
            beyond_blocked,
        )  # fmt: skip
    return radii


@numba.njit(cache=True)
def _free_radius(x, y, blocked, clearance, x0, y0, resolution, radius, beyond_blocked):
    """-inf where (x, y) is invalid; else how far it may move and stay valid: the
    distance to the nearest blocked square less the radius (a little less, for rounding),
    or a lower bound of it far from every blocked square, or 0 off the grid."""
    if not _position_valid(x, y, blocked, clearance, x0, y0, resolution, radius, beyond_blocked):
        return -np.inf
    nx, ny = blocked.shape
    i = math.floor((x - x0) / resolution)
    j = math.floor((y - y0) / resolution)
    if not (0 <= i < nx and 0 <= j < ny):
        return 0.0
    cells = clearance[i, j]
    # The point lies within half a cell diagonal of its cell's centre, and every blocked
    # square within half a diagonal of its own centre.
    slack = _SHORTCUT_SLACK * (resolution + radius)
    lower_bound = (cells - _SQRT2) * resolution - radius
    if lower_bound > 2.0 * resolution:
        return lower_bound - slack
    # The nearest blocked square's centre is ``cells`` cells from the cell's; one nearer
    # the point is at most 1.5 diagonals farther.
    window = math.ceil(cells) + 3
    nearest = _nearest_blocked(x, y, i, j, window, blocked, x0, y0, resolution, beyond_blocked)
    return max(0.0, nearest - radius - slack)


@numba.njit(cache=True)
def _nearest_blocked(x, y, i, j, window, blocked, x0, y0, resolution, beyond_blocked):
    """The distance from (x, y) to the nearest blocked square among the cells within
    ``window`` cells of cell (i, j) (inf if none is)."""
    nearest = np.inf
    for a in range(i - window, i + window + 1):
        dx = _gap(x, x0 + a * resolution, x0 + (a + 1) * resolution)
        for b in range(j - window, j + window + 1):
            if _blocked_at(blocked, a, b, beyond_blocked):
                dy = _gap(y, y0 + b * resolution, y0 + (b + 1) * resolution)
                nearest = min(nearest, math.sqrt(dx * dx + dy * dy))
    return nearest


@numba.njit(cache=True)
def _clearances(points, up_to, blocked, clearance, x0, y0, resolution, radius, beyond_blocked):
    out = np.empty(points.shape[0])
    for k in range(points.shape[0]):
        x, y = points[k, 0], points[k, 1]
        valid = _position_valid(
            x, y, blocked, clearance, x0, y0, resolution, radius, beyond_blocked
        )
        if not valid:
            out[k] = 0.0
            continue
        i = math.floor((x - x0) / resolution)
        j = math.floor((y - y0) / resolution)
        # The nearest blocked square's centre: ``cells`` from the cell's centre, or beyond
        # the grid (then the window reaches past its ring of cells).
        inside = 0 <= i < blocked.shape[0] and 0 <= j < blocked.shape[1]
        cells = clearance[i, j] if inside else np.inf
        lower_bound = (cells - _SQRT2) * resolution - radius
        if lower_bound >= up_to:
            out[k] = lower_bound
            continue
        reach = min(cells + 3.0, (up_to + radius) / resolution + 3.0)
        # Off the grid, the blocked cells are on it or in its ring beyond.
        window = math.ceil(min(reach, max(blocked.shape) + abs(i) + abs(j) + 3.0))
        nearest = _nearest_blocked(x, y, i, j, window, blocked, x0, y0, resolution, beyond_blocked)
        out[k] = max(0.0, min(nearest - radius, max(up_to, lower_bound)))
    return out
