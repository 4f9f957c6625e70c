"""Triangle meshes as plain arrays, and their sections by horizontal planes.

The collision model reads only a mesh's vertices and faces, so a world loaded from STL
(``world/stl.py``) never needs trimesh; a ``trimesh.Trimesh`` has the same attributes and
works as well. ``plane_section`` is trimesh's ``intersections.mesh_plane`` for a
horizontal plane, computed with the same steps, so its segments equal trimesh's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

# Vertices closer than this to a plane lie on it (trimesh's tol.merge).
ON_PLANE = 1e-8


class TriangleMesh(Protocol):
    """What the collision model reads from a mesh (a ``trimesh.Trimesh`` is one)."""

    @property
    def vertices(self) -> np.ndarray:
        """(V, 3) float vertex positions."""
        ...

    @property
    def faces(self) -> np.ndarray:
        """(F, 3) int vertex indices of each triangle."""
        ...


@dataclass(frozen=True)
class MeshArrays:
    """A triangle mesh as two arrays."""

    vertices: np.ndarray  # (V, 3) float64
    faces: np.ndarray  # (F, 3) int64


def triangles(mesh: TriangleMesh) -> np.ndarray:
    """(F, 3, 3) the corners of each face."""
    return np.asarray(mesh.vertices, dtype=float)[np.asarray(mesh.faces)]


def bounds(mesh: TriangleMesh) -> np.ndarray:
    """(2, 3) the lowest and highest coordinates of the faces' corners."""
    corners = triangles(mesh).reshape(-1, 3)
    return np.stack([corners.min(axis=0), corners.max(axis=0)])


def plane_section(mesh: TriangleMesh, height: float) -> tuple[np.ndarray, np.ndarray]:
    """The mesh cut by the plane z = ``height``: (K, 2, 3) segments and the (K,) face each
    comes from.

    A face crosses the plane with one corner on one side and two on the other, or with
    one corner on the plane between the other two, or it has an edge on the plane and
    its third corner above (faces in the plane, and edges whose third corner is below,
    give nothing, so that a boundary in the plane is counted once).
    """
    vertices = np.asarray(mesh.vertices, dtype=float)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    above = vertices[:, 2] - height
    signs = np.zeros(len(vertices), dtype=np.int8)
    signs[above < -ON_PLANE] = -1
    signs[above > ON_PLANE] = 1
    signs = signs[faces]
    ordered = np.sort(signs, axis=1)
    low, high = ordered[:, 0], ordered[:, 2]
    middle = ordered[:, 1]
    basic = (low == -1) & (high == 1) & (middle != 0)
    one_vertex = (low == -1) & (middle == 0) & (high == 1)
    one_edge = (low == 0) & (middle == 0) & (high == 1)

    # Basic: both edges from the corner alone on its side.
    sign, face = signs[basic], faces[basic]
    alone = sign == np.where((sign == 1).sum(axis=1) == 1, 1, -1)[:, None]
    edges = np.column_stack(
        [
            face[alone],
            face[np.roll(alone, 1, axis=1)],
            face[alone],
            face[np.roll(alone, 2, axis=1)],
        ]
    ).reshape(-1, 2)
    basic_lines = _crossings(vertices, edges, height).reshape(-1, 2, 3)

    # One vertex on the plane: that vertex and the crossing of the opposite edge.
    sign, face = signs[one_vertex], faces[one_vertex]
    on = face[sign == 0]
    through = face[sign != 0].reshape(-1, 2)
    vertex_lines = np.stack([vertices[on], _crossings(vertices, through, height)], axis=1)

    # One edge on the plane.
    sign, face = signs[one_edge], faces[one_edge]
    edge_lines = vertices[face[sign == 0].reshape(-1, 2)]

    lines = np.concatenate([basic_lines, vertex_lines, edge_lines]).reshape(-1, 2, 3)
    index = np.concatenate([np.flatnonzero(c) for c in (basic, one_vertex, one_edge)])
    return lines, index


def _crossings(vertices: np.ndarray, edges: np.ndarray, height: float) -> np.ndarray:
    """Where each edge (pairs of vertex indices) crosses z = ``height``, computed as
    trimesh's ``plane_lines`` does (along the unit direction), so the points are equal."""
    start = vertices[edges[:, 0]]
    step = vertices[edges[:, 1]] - start
    length = np.sqrt(np.dot(step * step, [1.0, 1.0, 1.0]))
    direction = step * (1.0 / length).reshape(-1, 1)
    along = (height - start[:, 2]) / direction[:, 2]
    return start + along.reshape(-1, 1) * direction
