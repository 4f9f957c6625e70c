"""Dimensioned solids (boxes, prisms, tables on legs) as watertight trimesh meshes."""

from __future__ import annotations

import numpy as np
import trimesh

# Abutting solids overlap by this much instead of sharing faces: a shared vertex would
# fuse two solids into one non-manifold component when the mesh is reloaded.
OVERLAP = 0.001


def box(x: tuple[float, float], y: tuple[float, float], z: tuple[float, float]) -> trimesh.Trimesh:
    """Axis-aligned box spanning the given (min, max) intervals in metres."""
    return trimesh.creation.box(bounds=[[x[0], y[0], z[0]], [x[1], y[1], z[1]]])


def hexagonal_prism(
    centre: tuple[float, float], circumradius: float, height: float
) -> trimesh.Trimesh:
    """Solid hexagonal prism standing on the floor, two corners on the x axis."""
    prism = trimesh.creation.cylinder(radius=circumradius, height=height, sections=6)
    prism.apply_translation([centre[0], centre[1], height / 2])
    return prism


def table_on_legs(
    centre: tuple[float, float],
    size: tuple[float, float],
    top: tuple[float, float],
    leg_width: float = 0.06,
    leg_inset: float = 0.03,
) -> list[trimesh.Trimesh]:
    """A table top between heights ``top`` on four square legs at its corners."""
    cx, cy = centre
    half_x, half_y = size[0] / 2, size[1] / 2
    parts = [box((cx - half_x, cx + half_x), (cy - half_y, cy + half_y), top)]
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            outer_x = cx + sx * (half_x - leg_inset)
            outer_y = cy + sy * (half_y - leg_inset)
            leg_x = (min(outer_x, outer_x - sx * leg_width), max(outer_x, outer_x - sx * leg_width))
            leg_y = (min(outer_y, outer_y - sy * leg_width), max(outer_y, outer_y - sy * leg_width))
            parts.append(box(leg_x, leg_y, (0.0, top[0] + OVERLAP)))
    return parts


def wall_with_openings(
    axis: str,
    span: tuple[float, float],
    thickness: tuple[float, float],
    height: float,
    openings: list[tuple[float, float, float, float]],
) -> list[trimesh.Trimesh]:
    """A straight wall along ``axis`` ("x" or "y") with rectangular openings.

    ``span`` is the wall's extent along its axis, ``thickness`` its extent across it;
    each opening is ``(start, end, bottom, top)``: a door when ``bottom`` is 0, a window
    otherwise. Pieces overlap by OVERLAP so that none share a vertex.
    """
    openings = sorted(openings)
    pieces: list[tuple[tuple[float, float], tuple[float, float]]] = []
    edges = [span[0]] + [e for o in openings for e in (o[0], o[1])] + [span[1]]
    for start, end in zip(edges[0::2], edges[1::2], strict=True):
        pieces.append(((start, end), (0.0, height)))
    for start, end, bottom, top in openings:
        around = (start - OVERLAP, end + OVERLAP)
        if bottom > 0:
            pieces.append((around, (0.0, bottom)))
        if top < height:
            pieces.append((around, (top, height)))

    def place(along: tuple[float, float], z: tuple[float, float]) -> trimesh.Trimesh:
        return box(along, thickness, z) if axis == "x" else box(thickness, along, z)

    return [place(along, z) for along, z in pieces if along[1] > along[0]]


def assert_disjoint_vertices(parts: list[trimesh.Trimesh]) -> None:
    """Fail if two parts share a vertex position (they would fuse into one component)."""
    owners: dict[tuple[float, ...], int] = {}
    for index, part in enumerate(parts):
        for vertex in np.round(part.vertices, 9):
            owner = owners.setdefault(tuple(vertex), index)
            if owner != index:
                raise AssertionError(f"parts {owner} and {index} share vertex {vertex}")
