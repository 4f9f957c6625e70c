"""Mesh worlds: obstacles as a triangle mesh over the floor plane z = 0, checked with FCL."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import trimesh
from ompl import base as ob

from ..collision import CollisionModel, FclValidityChecker, solid_labels
from ..errors import GridplanInputError
from ..robot import Robot

if TYPE_CHECKING:
    from matplotlib.axes import Axes


class MeshWorld:
    """Obstacles as a mesh whose every connected component is a watertight solid.

    ``bounds`` is the mesh's (x, y) footprint, which for a walled room is the outside of
    its walls. Constructing one validates the mesh (triangles present, finite vertices,
    every component closed) and raises GridplanInputError otherwise.
    """

    def __init__(
        self, mesh: trimesh.Trimesh, name: str = "world", source: Path | None = None
    ) -> None:
        where = f"world mesh {source}" if source is not None else f"world mesh {name!r}"
        labels = solid_labels(mesh, where)
        low, high = mesh.bounds[0, :2], mesh.bounds[1, :2]
        self.name = name
        self.mesh = mesh
        self.component_labels = labels  # (faces,) the solid each face belongs to
        self.bounds = ((float(low[0]), float(low[1])), (float(high[0]), float(high[1])))
        self.source = source

    def validity_checker(
        self, si: ob.SpaceInformation, robot: Robot, safety_margin: float = 0.0
    ) -> FclValidityChecker:
        model = CollisionModel(self.mesh, robot, safety_margin, self.component_labels)
        return FclValidityChecker(si, model)

    def outlines(self, height: float) -> np.ndarray:
        """(K, 2, 2) segments (x, y) of the obstacles cut at ``height``."""
        segments = trimesh.intersections.mesh_plane(
            self.mesh, plane_normal=[0, 0, 1], plane_origin=[0, 0, height]
        )
        return np.asarray(segments).reshape(-1, 2, 3)[:, :, :2]

    def draw(self, ax: Axes, robot: Robot) -> None:
        """The obstacles cut at the robot's mid-height."""
        # Imported here: matplotlib costs a planning script 0.3 s it never uses.
        from matplotlib.collections import LineCollection

        height = (robot.ground_clearance + robot.height) / 2
        segments = list(self.outlines(height))
        ax.add_collection(LineCollection(segments, colors="0.35", linewidths=0.8))


def load_mesh_world(path: Path) -> MeshWorld:
    """Read a world mesh (STL, OBJ, PLY, ... through trimesh)."""
    if not path.is_file():
        raise GridplanInputError(
            f"world mesh {path} not found; pass the path of an STL or OBJ file"
        )
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as err:  # trimesh raises many types for unreadable files
        raise GridplanInputError(f"world mesh {path} could not be read: {err}") from None
    if not isinstance(mesh, trimesh.Trimesh):
        raise GridplanInputError(f"world mesh {path} holds no triangles")
    return MeshWorld(mesh, name=path.stem, source=path)
