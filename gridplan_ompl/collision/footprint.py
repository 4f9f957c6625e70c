"""Exact clearance of a vertical robot cylinder from a mesh's surfaces, as 2D geometry.

A cylinder of radius R standing at (x, y) over heights [z0, z1] touches a triangle exactly
when the part of the triangle between those heights, projected onto the floor (a convex
polygon), comes within R of (x, y). So the distance from (x, y) to the union of those
polygons, minus R, is how far the cylinder may move sideways without touching a surface,
and its sign is FCL's collision answer.

``Footprint`` holds two sets of such polygons: the triangles clipped to the band widened
by a tolerance at both ends (``outer``: farther than R + tolerance from all of them, the
cylinder is surely free) and clipped to the band narrowed by it (``inner``: nearer than
R - tolerance to one of them, it surely touches), so that a surface grazing the band's
ends never decides a query FCL might answer the other way. Polygons are stored as their
convex hulls; a vertical face projects to a segment, and collinear overlapping segments
(the two triangles of a wall face) are merged (moving endpoints by at most ~1e-9 m).
A bucket index finds the polygons near a point; ``surface_radii`` answers many points in
one compiled loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from .triangles import TriangleMesh, bounds, triangles

# Most vertices of a triangle clipped by two parallel planes.
_MAX_VERTICES = 5
# Lines closer than this (direction in radians, offset in metres) count as one.
_SAME_LINE = 1e-9


@dataclass(frozen=True)
class PolygonSet:
    """Convex floor polygons (``count`` 1: a point, 2: a segment) with a bucket index."""

    vertices: np.ndarray  # (P, 5, 2)
    counts: np.ndarray  # (P,) int
    boxes: np.ndarray  # (P, 4) x_min, y_min, x_max, y_max
    bucket_start: np.ndarray  # (buckets + 1,) CSR offsets into bucket_items
    bucket_items: np.ndarray  # polygon indices


@dataclass(frozen=True)
class Footprint:
    """Bucket (a, b) covers x in origin[0] + [a, a + 1) * size, likewise y, and lists
    every polygon whose bounding box, widened by ``reach``, meets it."""

    outer: PolygonSet
    inner: PolygonSet
    origin: np.ndarray  # (2,)
    size: float
    shape: tuple[int, int]  # buckets along x, along y
    reach: float


def build_footprint(
    mesh: TriangleMesh, band: tuple[float, float], tolerance: float, reach: float
) -> Footprint:
    """The footprint of ``mesh`` in ``band``; distances beyond ``reach`` need not be exact."""
    corners = triangles(mesh)
    extent = bounds(mesh)
    size = max(reach / 2, 0.05)
    origin = extent[0, :2] - reach - size
    top = extent[1, :2] + reach + size
    nx, ny = (int(n) for n in np.ceil((top - origin) / size))
    shape = (nx, ny)

    def polygon_set(z_low: float, z_high: float) -> PolygonSet:
        polygons = _floor_polygons(corners, z_low, z_high)
        return _indexed(polygons, origin, size, shape, reach)

    return Footprint(
        outer=polygon_set(band[0] - tolerance, band[1] + tolerance),
        inner=polygon_set(band[0] + tolerance, band[1] - tolerance),
        origin=origin,
        size=float(size),
        shape=shape,
        reach=float(reach),
    )


def _floor_polygons(triangles: np.ndarray, z_low: float, z_high: float) -> list[np.ndarray]:
    """Convex hulls of the floor projections of each triangle's part within the heights,
    collinear overlapping segments merged."""
    if z_low > z_high:
        return []
    z = triangles[:, :, 2]
    triangles = triangles[(z.max(axis=1) >= z_low) & (z.min(axis=1) <= z_high)]
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    vertical = np.abs(normals[:, 2]) <= 1e-12 * np.linalg.norm(normals, axis=1)
    polygons = []
    for triangle in triangles[~vertical]:
        part = _clip(_clip(list(triangle), z_low, keep_above=True), z_high, keep_above=False)
        if part:
            polygons.append(_hull(np.array(part)[:, :2]))
    segments = _vertical_segments(triangles[vertical], normals[vertical], z_low, z_high)
    point = (segments[:, 0] == segments[:, 1]).all(axis=1)
    polygons += [segment[:1] for segment in segments[point]]
    return polygons + _merged(segments[~point])


def _vertical_segments(
    triangles: np.ndarray, normals: np.ndarray, z_low: float, z_high: float
) -> np.ndarray:
    """(K, 2, 2) floor projections of vertical triangles' parts within the heights.

    The part is convex with its corners among the triangle's vertices within the heights
    and its edges' crossings of the two planes; on the floor it lies on one line, between
    the extreme corners along it.
    """
    starts, ends = triangles, np.roll(triangles, -1, axis=1)
    candidates, inside = (
        [triangles],
        [(triangles[:, :, 2] >= z_low) & (triangles[:, :, 2] <= z_high)],
    )
    for height in (z_low, z_high):
        z0, z1 = starts[:, :, 2], ends[:, :, 2]
        crosses = (np.minimum(z0, z1) < height) & (height < np.maximum(z0, z1))
        with np.errstate(divide="ignore", invalid="ignore"):
            fraction = np.where(crosses, (height - z0) / (z1 - z0), 0.0)
        candidates.append(starts + fraction[:, :, None] * (ends - starts))
        inside.append(crosses)
    points = np.concatenate(candidates, axis=1)[:, :, :2]
    valid = np.concatenate(inside, axis=1)
    direction = np.stack([-normals[:, 1], normals[:, 0]], axis=1)
    along = np.einsum("kpi,ki->kp", points, direction)
    keep = valid.any(axis=1)
    first = np.where(valid, along, np.inf).argmin(axis=1)
    last = np.where(valid, along, -np.inf).argmax(axis=1)
    rows = np.arange(len(points))
    return np.stack([points[rows, first], points[rows, last]], axis=1)[keep]


def _clip(polygon: list[np.ndarray], height: float, keep_above: bool) -> list[np.ndarray]:
    """Sutherland-Hodgman: the part of a convex 3D polygon on one side of z = height."""

    def kept(point: np.ndarray) -> bool:
        return point[2] >= height if keep_above else point[2] <= height

    clipped = []
    for k, current in enumerate(polygon):
        previous = polygon[k - 1]
        if kept(current) != kept(previous):
            fraction = (height - previous[2]) / (current[2] - previous[2])
            clipped.append(previous + fraction * (current - previous))
        if kept(current):
            clipped.append(current)
    return clipped


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (monotone chain, collinear points dropped): (k, 2), k = 1, 2 or more."""
    order = sorted(set(map(tuple, points.tolist())))
    if len(order) <= 2:
        return np.array(order)

    def half(chain_points: list) -> list:
        chain: list = []
        for p in chain_points:
            while len(chain) >= 2:
                (ax, ay), (bx, by) = chain[-2], chain[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > 1e-15:
                    break
                chain.pop()
            chain.append(p)
        return chain

    # Three or more distinct points: each chain holds at least the first and last.
    return np.array(half(order)[:-1] + half(order[::-1])[:-1])


def _merged(segments: np.ndarray) -> list[np.ndarray]:
    """The (K, 2, 2) segments, collinear overlapping (or touching) ones joined."""
    if len(segments) == 0:
        return []
    direction = segments[:, 1] - segments[:, 0]
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    flip = (direction[:, 0] < 0) | ((direction[:, 0] == 0) & (direction[:, 1] < 0))
    direction[flip] *= -1
    angle = np.arctan2(direction[:, 1], direction[:, 0])
    offset = direction[:, 0] * segments[:, 0, 1] - direction[:, 1] * segments[:, 0, 0]
    keys = np.round(np.stack([angle, offset], axis=1) / _SAME_LINE)
    _, line = np.unique(keys, axis=0, return_inverse=True)
    merged = []
    for members in (np.flatnonzero(line == k) for k in range(line.max() + 1)):
        base, unit = segments[members[0], 0], direction[members[0]]
        spans = np.sort((segments[members] - base) @ unit, axis=1)
        spans = spans[np.argsort(spans[:, 0])]
        low, high = spans[0]
        for start, end in spans[1:].tolist():
            if start > high + _SAME_LINE:
                merged.append(np.array([base + low * unit, base + high * unit]))
                low, high = start, end
            else:
                high = max(high, end)
        merged.append(np.array([base + low * unit, base + high * unit]))
    return merged


def _indexed(
    polygons: list[np.ndarray],
    origin: np.ndarray,
    size: float,
    shape: tuple[int, int],
    reach: float,
) -> PolygonSet:
    vertices = np.zeros((len(polygons), _MAX_VERTICES, 2))
    counts = np.array([len(p) for p in polygons], dtype=np.int64)
    for k, polygon in enumerate(polygons):
        vertices[k, : len(polygon)] = polygon
    # Unused vertex slots repeat the first vertex, so min and max ignore them.
    vertices = np.where(
        np.arange(_MAX_VERTICES)[None, :, None] < counts[:, None, None], vertices, vertices[:, :1]
    )
    boxes = np.concatenate([vertices.min(axis=1), vertices.max(axis=1)], axis=1)
    # Every (bucket, polygon) pair whose bucket meets the polygon's box widened by reach.
    limit = np.array(shape) - 1
    low = np.clip(np.floor((boxes[:, :2] - reach - origin) / size).astype(np.int64), 0, limit)
    high = np.clip(np.floor((boxes[:, 2:] + reach - origin) / size).astype(np.int64), 0, limit)
    span = high - low + 1
    pairs = span[:, 0] * span[:, 1]
    polygon = np.repeat(np.arange(len(polygons)), pairs)
    within = np.arange(pairs.sum()) - np.repeat(np.cumsum(pairs) - pairs, pairs)
    a = low[polygon, 0] + within // span[polygon, 1]
    b = low[polygon, 1] + within % span[polygon, 1]
    bucket = a * shape[1] + b
    order = np.argsort(bucket, kind="stable")
    sizes = np.bincount(bucket, minlength=shape[0] * shape[1])
    return PolygonSet(
        vertices=vertices,
        counts=counts,
        boxes=boxes,
        bucket_start=np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64),
        bucket_items=polygon[order].astype(np.int64),
    )


@numba.njit(cache=True)
def _segment_distance2(ax, ay, bx, by, x, y):
    ex, ey = bx - ax, by - ay
    dx, dy = x - ax, y - ay
    length2 = ex * ex + ey * ey
    t = 0.0
    if length2 > 0.0:
        t = min(max((dx * ex + dy * ey) / length2, 0.0), 1.0)
    qx, qy = dx - t * ex, dy - t * ey
    return qx * qx + qy * qy


@numba.njit(cache=True)
def _nearest2(vertices, counts, boxes, bucket_start, bucket_items, bucket, x, y, cap2, stop2):
    """Least squared distance from (x, y) to the polygons of ``bucket``, at most ``cap2``;
    returns as soon as one is nearer than ``stop2``."""
    best2 = cap2
    for item in range(bucket_start[bucket], bucket_start[bucket + 1]):
        p = bucket_items[item]
        gap_x = max(boxes[p, 0] - x, x - boxes[p, 2], 0.0)
        gap_y = max(boxes[p, 1] - y, y - boxes[p, 3], 0.0)
        if gap_x * gap_x + gap_y * gap_y >= best2:
            continue
        count = counts[p]
        if count <= 2:
            last = count - 1
            ax, ay = vertices[p, 0, 0], vertices[p, 0, 1]
            bx, by = vertices[p, last, 0], vertices[p, last, 1]
            best2 = min(best2, _segment_distance2(ax, ay, bx, by, x, y))
        else:
            inside = True
            for e in range(count):
                nxt = e + 1 if e + 1 < count else 0
                ax, ay = vertices[p, e, 0], vertices[p, e, 1]
                bx, by = vertices[p, nxt, 0], vertices[p, nxt, 1]
                best2 = min(best2, _segment_distance2(ax, ay, bx, by, x, y))
                # The hull runs counter-clockwise: inside means left of every edge.
                if (bx - ax) * (y - ay) - (by - ay) * (x - ax) < 0.0:
                    inside = False
            if inside:
                best2 = 0.0
        if best2 < stop2:
            return best2
    return best2


@numba.njit(cache=True)
def _surface_radii(
    points, radius, tolerance, outer_vertices, outer_counts, outer_boxes, outer_start,
    outer_items, inner_vertices, inner_counts, inner_boxes, inner_start, inner_items,
    origin, size, shape, reach,
):  # fmt: skip
    out = np.empty(len(points))
    free2 = (radius + tolerance) ** 2
    touch2 = max(radius - tolerance, 0.0) ** 2
    for k in range(len(points)):
        x, y = points[k, 0], points[k, 1]
        if not (math.isfinite(x) and math.isfinite(y)):
            out[k] = -math.inf
            continue
        a = math.floor((x - origin[0]) / size)
        b = math.floor((y - origin[1]) / size)
        if not (0 <= a < shape[0] and 0 <= b < shape[1]):
            out[k] = reach - radius - tolerance
            continue
        bucket = a * shape[1] + b
        outer2 = _nearest2(
            outer_vertices, outer_counts, outer_boxes, outer_start, outer_items, bucket,
            x, y, reach * reach, free2,
        )  # fmt: skip
        if outer2 > free2:
            out[k] = math.sqrt(outer2) - radius - tolerance
            continue
        inner2 = _nearest2(
            inner_vertices, inner_counts, inner_boxes, inner_start, inner_items, bucket,
            x, y, touch2, touch2,
        )  # fmt: skip
        out[k] = -math.inf if inner2 < touch2 else math.nan
    return out


def surface_radii(
    footprint: Footprint, points: np.ndarray, radius: float, tolerance: float
) -> np.ndarray:
    """For each (x, y) row: how far a cylinder of ``radius`` there may move sideways and
    stay more than ``tolerance`` clear of every surface (at most ``reach - radius -
    tolerance``); -inf where it surely touches one (or the point is not finite), NaN
    where the answer lies within the tolerance (FCL decides those)."""
    f = footprint

    def arrays(
        polygons: PolygonSet,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        return (
            polygons.vertices, polygons.counts, polygons.boxes,
            polygons.bucket_start, polygons.bucket_items,
        )  # fmt: skip

    return _surface_radii(
        np.ascontiguousarray(points, dtype=float), radius, tolerance, *arrays(f.outer),
        *arrays(f.inner), f.origin, f.size, f.shape, f.reach,
    )  # fmt: skip
