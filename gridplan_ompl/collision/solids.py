"""The solids of an obstacle mesh: its connected components, each checked to be watertight."""

from __future__ import annotations

import numpy as np

from ..errors import GridplanInputError
from .triangles import TriangleMesh


def solid_labels(mesh: TriangleMesh, where: str = "world mesh") -> np.ndarray:
    """(faces,) the solid each face belongs to; GridplanInputError unless the mesh has
    triangles, finite vertices, and every connected component is closed.

    Validity needs closed solids to tell inside from outside; ``where`` names the mesh in
    the error message. Two faces are connected when they share an edge that no other
    face has; solids are numbered in the order of their first face (trimesh's
    ``face_adjacency`` and ``connected_component_labels``).
    """
    faces = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3)
    if len(faces) == 0:
        raise GridplanInputError(f"{where} holds no triangles")
    if not np.all(np.isfinite(mesh.vertices)):
        raise GridplanInputError(f"{where} has non-finite vertex coordinates")
    edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    edge_face = np.repeat(np.arange(len(faces)), 3)
    _, edge_id, edge_count = np.unique(edges, axis=0, return_inverse=True, return_counts=True)
    edge_id = edge_id.ravel()
    shared = np.flatnonzero(edge_count[edge_id] == 2)
    shared = shared[np.argsort(edge_id[shared], kind="stable")]
    labels = _component_labels(edge_face[shared].reshape(-1, 2), len(faces))
    # Closed (trimesh's is_watertight): every edge of a component lies on exactly two of
    # its faces. Faces sharing an edge are adjacent, so both are in the same component.
    rows, counts = np.unique(
        np.column_stack([labels[edge_face], edges]), axis=0, return_counts=True
    )
    leaky = np.unique(rows[counts != 2, 0]).tolist()
    if leaky:
        raise GridplanInputError(
            f"{where}: {len(leaky)} of {labels.max() + 1} components are not watertight "
            "(validity needs closed solids to tell inside from outside); close the mesh, "
            "e.g. with trimesh's fill_holes() or a mesh repair tool"
        )
    return labels


def _component_labels(pairs: np.ndarray, count: int) -> np.ndarray:
    """Connected components of ``count`` nodes joined by ``pairs``, numbered in the order
    of their lowest node (as scipy's ``connected_components`` numbers them)."""
    root = np.arange(count)
    first, second = pairs.T
    while True:
        a, b = root[first], root[second]
        apart = a != b
        if not apart.any():
            break
        # Hang the higher of two roots under the lower one, then point every node at
        # its root: roots stay the lowest node of what they hold.
        np.minimum.at(root, np.maximum(a[apart], b[apart]), np.minimum(a[apart], b[apart]))
        while True:
            up = root[root]
            if np.array_equal(up, root):
                break
            root = up
    return np.unique(root, return_inverse=True)[1].ravel()
