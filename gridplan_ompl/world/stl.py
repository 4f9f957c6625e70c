"""Reading STL files (binary and ASCII) into plain arrays, as trimesh reads them.

The lab ships as STL; reading it with numpy alone keeps trimesh (half a second of
imports) off the planning path. The result equals what ``trimesh.load(path,
force="mesh")`` gives: vertices merged where they agree to 1e-8 m (kept in the order of
their first appearance), each ASCII solid merged on its own and the solids concatenated
in file order, faces in file order.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..collision.triangles import MeshArrays

_HEADER_BYTES = 80
_FACET = np.dtype([("normal", "<f4", (3,)), ("vertices", "<f4", (3, 3)), ("attributes", "<u2")])
# Vertices that round to the same multiple of this are one vertex (trimesh's tol.merge).
_MERGE_DIGITS = 8
_SOLID = re.compile(rb"solid(.*?)endsolid", re.DOTALL)


class StlError(ValueError):
    """The file is not a readable STL file."""


def read_stl(path: Path) -> MeshArrays:
    """The triangles of a binary or ASCII STL file; StlError if it is neither."""
    data = path.read_bytes()
    corners = _binary_corners(data)
    solids = [corners] if corners is not None else _ascii_solids(data)
    if not solids:
        raise StlError("neither a binary STL file nor ASCII STL text")
    vertices, faces, offset = [np.zeros((0, 3))], [np.zeros((0, 3), dtype=np.int64)], 0
    for solid in solids:
        merged, inverse = _merged_vertices(solid.reshape(-1, 3))
        vertices.append(merged)
        faces.append(inverse.reshape(-1, 3) + offset)
        offset += len(merged)
    return MeshArrays(
        vertices=np.concatenate(vertices).astype(np.float64),
        faces=np.concatenate(faces).astype(np.int64),
    )


def _binary_corners(data: bytes) -> np.ndarray | None:
    """(F, 3, 3) corners of a binary STL file, or None unless the triangle count in its
    header matches its length (ASCII text almost never does)."""
    if len(data) < _HEADER_BYTES + 4:
        return None
    count = int(np.frombuffer(data, dtype="<u4", count=1, offset=_HEADER_BYTES)[0])
    body = data[_HEADER_BYTES + 4 :]
    if len(body) != count * _FACET.itemsize:
        return None
    facets = np.frombuffer(body, dtype=_FACET)
    return facets["vertices"].astype(np.float64)


def _ascii_solids(data: bytes) -> list[np.ndarray]:
    """The corners of each ``solid ... endsolid`` block of ASCII STL text that has any."""
    solids = []
    for block in _SOLID.finditer(data.lower()):
        numbers = [line.split(b"\n", 1)[0] for line in block.group(1).split(b"vertex")[1:]]
        try:
            values = np.array(b" ".join(numbers).split(), dtype=np.float64)
        except ValueError as err:
            raise StlError(f"unreadable vertex coordinates ({err})") from None
        if len(values) < 9:
            continue
        if len(values) % 9 != 0:
            raise StlError("a facet without three vertices of three coordinates")
        solids.append(values.reshape(-1, 3, 3))
    return solids


def _merged_vertices(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(unique points in order of first appearance, index of each point among them)."""
    keys = np.ascontiguousarray((points * 10**_MERGE_DIGITS).round().astype(np.int64))
    rows = keys.view(np.dtype((np.void, keys.dtype.itemsize * 3))).ravel()
    _, first, inverse = np.unique(rows, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return points[first[order]], rank[inverse.ravel()]
