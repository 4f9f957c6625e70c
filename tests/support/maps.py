"""Test helpers: map files written by hand, and exact geometry references for occupancy grids.

The references are brute force over every blocked square, independent of the package's
indexing shortcuts: the distance from points to squares, and from a segment to squares.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

# The corridor map (image rows from the top, columns from the left; 5 cm pixels).
CORRIDOR_SIZE = (80, 50)  # width, height in pixels: 4 m x 2.5 m
CORRIDOR_ORIGIN = (-1.0, 0.5)
CORRIDOR_RESOLUTION = 0.05
WALL_COLUMNS = (38, 42)  # the dividing wall, half-open pixel range
UPPER_DOOR_ROWS = (6, 18)  # open in the dividing wall
LOWER_DOOR_ROWS = (30, 44)  # filled with unknown pixels
POCKET = (8, 20, 14, 26)  # column range, row range of a walled-in room (inside free)
# Pixel values as map_saver writes them.
OCCUPIED_PIXEL, FREE_PIXEL, UNKNOWN_PIXEL = 0, 254, 205


def write_pgm(path: Path, pixels: np.ndarray) -> None:
    """An 8-bit binary PGM (P5) of ``pixels`` (rows from the top), written byte by byte."""
    height, width = pixels.shape
    path.write_bytes(f"P5\n{width} {height}\n255\n".encode() + pixels.astype(np.uint8).tobytes())


def read_pgm(path: Path) -> np.ndarray:
    """The pixels of an 8-bit binary PGM with a plain header (rows from the top)."""
    data = path.read_bytes()
    magic, width, height, maxval, rest = data.split(maxsplit=4)
    assert magic == b"P5" and maxval == b"255"
    return np.frombuffer(rest, dtype=np.uint8).reshape(int(height), int(width))


def write_map_yaml(path: Path, image: str, **settings: object) -> Path:
    values = {
        "resolution": CORRIDOR_RESOLUTION,
        "origin": f"[{CORRIDOR_ORIGIN[0]}, {CORRIDOR_ORIGIN[1]}, 0.0]",
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    } | settings
    lines = [f"image: {image}"] + [f"{key}: {value}" for key, value in values.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def corridor_pixels() -> np.ndarray:
    """Two rooms split by a wall with a door near the top, a second door near the bottom
    filled with unknown pixels, and a walled-in room with no way in."""
    width, height = CORRIDOR_SIZE
    pixels = np.full((height, width), FREE_PIXEL, dtype=np.uint8)
    pixels[:2], pixels[-2:], pixels[:, :2], pixels[:, -2:] = (OCCUPIED_PIXEL,) * 4
    pixels[:, slice(*WALL_COLUMNS)] = OCCUPIED_PIXEL
    pixels[slice(*UPPER_DOOR_ROWS), slice(*WALL_COLUMNS)] = FREE_PIXEL
    pixels[slice(*LOWER_DOOR_ROWS), slice(*WALL_COLUMNS)] = UNKNOWN_PIXEL
    c0, c1, r0, r1 = POCKET
    pixels[r0:r1, c0:c1] = OCCUPIED_PIXEL
    pixels[r0 + 2 : r1 - 2, c0 + 2 : c1 - 2] = FREE_PIXEL
    return pixels


def write_corridor_map(folder: Path, **settings: object) -> Path:
    write_pgm(folder / "corridor.pgm", corridor_pixels())
    return write_map_yaml(folder / "corridor.yaml", "corridor.pgm", **settings)


def pixel_centre(column: float, row: float) -> tuple[float, float]:
    """World (x, y) of a corridor-map pixel's centre: row 0 is the top of the map."""
    height = CORRIDOR_SIZE[1]
    return (
        CORRIDOR_ORIGIN[0] + (column + 0.5) * CORRIDOR_RESOLUTION,
        CORRIDOR_ORIGIN[1] + (height - row - 0.5) * CORRIDOR_RESOLUTION,
    )


def blocked_squares(
    blocked: np.ndarray, origin: tuple[float, float], resolution: float, first: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """(K, 2) lower and upper corners of every blocked cell ``[i, j]`` of an array whose
    element [0, 0] is cell (first, first): ``origin + (i, j) * r`` and ``origin + (i + 1,
    j + 1) * r``, the corners as the package defines them."""
    ij = np.argwhere(blocked) + first
    return np.asarray(origin) + ij * resolution, np.asarray(origin) + (ij + 1) * resolution


def squared_distance_to_squares(
    points: np.ndarray, low: np.ndarray, high: np.ndarray
) -> np.ndarray:
    """(N,) squared distance from each point to the nearest square (inf without squares)."""
    if len(low) == 0:
        return np.full(len(points), np.inf)
    gap = np.maximum(np.maximum(low[None] - points[:, None], points[:, None] - high[None]), 0)
    return (gap * gap).sum(axis=2).min(axis=1)


def distance_to_squares(points: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """(N,) distance from each point to the nearest square (inf without squares)."""
    return np.sqrt(squared_distance_to_squares(points, low, high))


def segment_clearance(a: np.ndarray, b: np.ndarray, low: np.ndarray, high: np.ndarray) -> float:
    """Exact distance from the segment ``a``-``b`` to the nearest square.

    Zero when the segment meets a square (Liang-Barsky clipping); otherwise the nearest
    points of two disjoint convex sets include a vertex of one of them: an endpoint of
    the segment or a corner of the square.
    """
    d = b - a
    if not d.any():
        return float(distance_to_squares(a[None], low, high)[0])
    enter, leave = np.zeros(len(low)), np.ones(len(low))
    for axis in range(2):
        if d[axis] == 0:
            outside = (a[axis] < low[:, axis]) | (a[axis] > high[:, axis])
            leave = np.where(outside, -1.0, leave)
            continue
        t0 = (low[:, axis] - a[axis]) / d[axis]
        t1 = (high[:, axis] - a[axis]) / d[axis]
        enter = np.maximum(enter, np.minimum(t0, t1))
        leave = np.minimum(leave, np.maximum(t0, t1))
    if np.any(enter <= leave):
        return 0.0
    corners = np.concatenate(
        [
            low,
            high,
            np.column_stack([low[:, 0], high[:, 1]]),
            np.column_stack([high[:, 0], low[:, 1]]),
        ]
    )
    along = np.clip((corners - a) @ d / (d @ d), 0.0, 1.0)
    to_corners = np.linalg.norm(corners - (a + along[:, None] * d), axis=1).min()
    return float(min(distance_to_squares(np.array([a, b]), low, high).min(), to_corners))


def path_clearance(path: np.ndarray, low: np.ndarray, high: np.ndarray, reach: float) -> float:
    """Exact distance from a polyline to the nearest square, among squares within
    ``reach`` of each segment's bounding box (farther ones cannot be nearer than reach)."""
    nearest = np.inf
    for a, b in itertools.pairwise(path):
        box_low, box_high = np.minimum(a, b) - reach, np.maximum(a, b) + reach
        near = np.all((high >= box_low) & (low <= box_high), axis=1)
        if near.any():
            nearest = min(nearest, segment_clearance(a, b, low[near], high[near]))
    return nearest


def write_room_stl(path: Path) -> Path:
    """A 4 m x 3 m room with a box 0.5 m high in the middle (x 1.6-2.4, y 1-2), as an STL
    file; the walls are kept 1 cm apart, so that each stays its own solid when read back."""
    import trimesh

    from gridplan_ompl.world.primitives import box

    parts = [
        box((0.0, 4.0), (0.0, 0.1), (0.0, 1.0)),
        box((0.0, 4.0), (2.9, 3.0), (0.0, 1.0)),
        box((0.0, 0.1), (0.11, 2.89), (0.0, 1.0)),
        box((3.9, 4.0), (0.11, 2.89), (0.0, 1.0)),
        box((1.6, 2.4), (1.0, 2.0), (0.0, 0.5)),
    ]
    trimesh.util.concatenate(parts).export(path)
    return path
