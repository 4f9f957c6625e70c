"""Mesh worlds: obstacles as a triangle mesh over the floor plane z = 0, checked with FCL."""

from __future__ import annotations

import dataclasses
import math
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from ompl import base as ob

from ..collision import CollisionModel, FclValidityChecker, solid_labels
from ..collision.triangles import TriangleMesh, bounds, plane_section
from ..errors import GridplanInputError
from ..grid.spec import GridSpec
from ..robot import Robot
from .names import world_name
from .stl import StlError, read_stl

if TYPE_CHECKING:
    import trimesh
    from matplotlib.axes import Axes


class MeshWorld:
    """Obstacles as a mesh whose every connected component is a watertight solid.

    ``bounds`` is the mesh's (x, y) footprint, which for a walled room is the outside of
    its walls. Constructing one validates the mesh (triangles present, finite vertices,
    every component closed) and raises GridplanInputError otherwise. ``geometry`` is the
    mesh as given (a ``trimesh.Trimesh``, or plain arrays as read from STL); ``mesh`` is
    it as a ``trimesh.Trimesh``, built on first use from plain arrays (planning never
    needs one).
    """

    def __init__(
        self, mesh: trimesh.Trimesh | TriangleMesh, name: str = "world", source: Path | None = None
    ) -> None:
        where = f"world mesh {source}" if source is not None else f"world mesh {name!r}"
        labels = solid_labels(mesh, where)
        low, high = bounds(mesh)[:, :2]
        self.name = name
        self.geometry = mesh
        self.component_labels = labels  # (faces,) the solid each face belongs to
        self.bounds = ((float(low[0]), float(low[1])), (float(high[0]), float(high[1])))
        self.source = source

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        """The obstacles as a ``trimesh.Trimesh``."""
        import trimesh

        if isinstance(self.geometry, trimesh.Trimesh):
            return self.geometry
        return trimesh.Trimesh(self.geometry.vertices, self.geometry.faces, process=False)

    def validity_checker(
        self, si: ob.SpaceInformation, robot: Robot, safety_margin: float = 0.0
    ) -> FclValidityChecker:
        """The FCL validity checker of ``robot`` (its collision cylinder, grown by
        ``safety_margin`` m) among the mesh's solids, for ``si``."""
        model = CollisionModel(self.geometry, robot, safety_margin, self.component_labels)
        return FclValidityChecker(si, model)

    def outlines(self, height: float) -> np.ndarray:
        """(K, 2, 2) segments (x, y) of the obstacles cut at ``height``."""
        segments, _ = plane_section(self.geometry, height)
        return segments[:, :, :2]

    def obstacle_cells(self, robot: Robot, resolution: float) -> tuple[np.ndarray, GridSpec]:
        """Which cells of the grid over ``bounds`` at ``resolution`` (the grid planners'
        grid) hold an obstacle ``robot`` can meet, as a bool array ``[i, j]``, and the grid.

        A cell is occupied when a vertical cylinder over the robot's height band, as wide
        as the cell's circumscribed circle, at the cell's centre touches the mesh or stands
        inside a solid: every obstacle point within the band lies in an occupied cell, and
        an occupied cell's obstacle is at most 0.21 of a cell (half the diagonal less half
        the side) beyond it. The robot's own radius is not added: these are the obstacles,
        as a map holds them, not the places its centre may not go.
        """
        spec = GridSpec.from_bounds(*self.bounds, resolution)
        cell = dataclasses.replace(robot, radius=spec.resolution / math.sqrt(2))
        model = CollisionModel(self.geometry, cell, 0.0, self.component_labels)
        centres = spec.cell_centres().reshape(-1, 2)
        return ~model.are_valid(centres).reshape(spec.shape), spec

    def draw(self, ax: Axes, robot: Robot) -> None:
        """The obstacles cut at the robot's mid-height."""
        # Imported here: matplotlib costs a planning script 0.3 s it never uses.
        from matplotlib.collections import LineCollection

        height = (robot.ground_clearance + robot.height) / 2
        segments = list(self.outlines(height))
        ax.add_collection(
            LineCollection(segments, colors="0.35", linewidths=0.8, label="obstacles at mid-height")
        )


def load_mesh_world(path: Path) -> MeshWorld:
    """Read a world mesh: STL with numpy alone, other formats (OBJ, PLY, ...) through
    trimesh, imported only for them."""
    if not path.is_file():
        raise GridplanInputError(
            f"world mesh {path} not found; pass the path of an STL or OBJ file"
        )
    if path.suffix.lower() == ".stl":
        try:
            mesh: trimesh.Trimesh | TriangleMesh = read_stl(path)
        except (OSError, StlError) as err:
            raise GridplanInputError(f"world mesh {path} could not be read: {err}") from None
    else:
        mesh = _trimesh_file(path)
    return MeshWorld(mesh, name=world_name(path), source=path)


def _trimesh_file(path: Path) -> trimesh.Trimesh:
    import trimesh

    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as err:  # trimesh raises many types for unreadable files
        raise GridplanInputError(
            f"world mesh {path} could not be read as {path.suffix.lstrip('.').upper()}: "
            f"{_trimesh_fault(err)}"
        ) from None
    if not isinstance(mesh, trimesh.Trimesh):
        raise GridplanInputError(f"world mesh {path} holds no triangles")
    return mesh


def _trimesh_fault(err: Exception) -> str:
    """What is wrong with a file trimesh failed to read, in words: its readers raise
    whatever their parsing hit (an IndexError for a face whose vertex the file lacks, a
    KeyError for a missing PLY property)."""
    said = " ".join(str(err).split()) or type(err).__name__
    if isinstance(err, IndexError):
        return f"a face refers to a vertex the file does not have ({said})"
    if isinstance(err, KeyError):
        return f"it lacks the element or property {said} its format needs"
    return said
