"""Occupancy-grid worlds (ROS map_server maps, MovingAI maps) and their extrusion to a mesh.

An occupancy world is a grid of free, occupied and unknown cells on the floor. Validity is
the exact disk test of ``collision.occupancy``: the robot's circle against the blocked
cells as squares. Blocked means occupied, and unknown unless unknown cells are allowed;
whatever lies beyond the grid counts as unknown. ``occupancy_mesh`` is the other
representation: the blocked cells extruded into box solids, a mesh for FCL, Gazebo or
MuJoCo, which agrees with the disk test away from a thin band at the robot radius.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from ompl import base as ob

from ..checks import non_negative_number, positive_number
from ..collision import OccupancyDiskModel, OccupancyGrid, OccupancyValidityChecker
from ..errors import GridplanInputError
from ..robot import Robot
from .mesh import MeshWorld

if TYPE_CHECKING:
    import trimesh
    from matplotlib.axes import Axes

# Cell codes of OccupancyWorld.cells.
FREE, OCCUPIED, UNKNOWN = 0, 1, 2
# Drawing colours per code: white, black and map_saver's unknown grey (205 / 255).
_COLOURS = np.array([[1.0, 1.0, 1.0], [0.0, 0.0, 0.0], [205 / 255] * 3])
# Walls extruded from a map stand this high, well above any ground robot's body.
EXTRUSION_HEIGHT = 2.0


class OccupancyWorld:
    """A floor grid of FREE, OCCUPIED and UNKNOWN cells, checked by the exact disk test.

    ``cells`` is indexed ``[i, j]``: cell (i, j) covers ``[x0 + i r, x0 + (i + 1) r] x
    [y0 + j r, y0 + (j + 1) r]`` for ``origin = (x0, y0)`` and ``resolution = r``; the
    floor (``bounds``) is the grid. Unknown cells, and everything beyond the grid, are
    blocked unless ``allow_unknown``. A ``point_robot`` world checks the robot as a point
    (its radius is ignored; a safety margin still inflates it), as grid benchmarks count.
    ``y_down`` worlds are drawn with y growing downwards, as their files are read.
    ``frame`` is the ROS frame the cells are placed in (a bag's map says its own);
    ``note``, when given, ends ``describe``'s line (where in the file the cells come from
    and how its values were read).
    """

    def __init__(
        self,
        cells: np.ndarray,
        origin: tuple[float, float],
        resolution: float,
        *,
        allow_unknown: bool = False,
        point_robot: bool = False,
        y_down: bool = False,
        name: str = "map",
        source: Path | None = None,
        kind: str = "occupancy grid",
        frame: str = "map",
        note: str = "",
    ) -> None:
        cells = np.asarray(cells)
        if cells.ndim != 2 or not np.isin(cells, (FREE, OCCUPIED, UNKNOWN)).all():
            raise GridplanInputError(
                f"{kind} {name!r}: cells must be a 2D array of FREE, OCCUPIED and UNKNOWN codes"
            )
        blocked = (cells == OCCUPIED) | ((cells == UNKNOWN) & (not allow_unknown))
        self.grid = OccupancyGrid(blocked, origin, resolution, beyond_blocked=not allow_unknown)
        self.cells = cells.astype(np.int8)
        self.resolution = self.grid.resolution
        self.allow_unknown = allow_unknown
        self.point_robot = point_robot
        self.y_down = y_down
        self.name = name
        self.source = source
        self.kind = kind
        self.frame = frame
        self.note = note
        self.bounds = self.grid.bounds

    def robot_radius(self, robot: Robot, safety_margin: float = 0.0) -> float:
        """Radius of the disk the validity checker keeps off the blocked cells."""
        margin = non_negative_number(safety_margin, "safety margin (m)")
        return margin if self.point_robot else robot.radius + margin

    def validity_checker(
        self, si: ob.SpaceInformation, robot: Robot, safety_margin: float = 0.0
    ) -> OccupancyValidityChecker:
        """The exact disk checker of ``robot`` (its radius plus ``safety_margin`` m) on the map's
        blocked cells, for ``si``."""
        model = OccupancyDiskModel(self.grid, self.robot_radius(robot, safety_margin))
        return OccupancyValidityChecker(si, model)

    def draw(self, ax: Axes, robot: Robot) -> None:
        """The cells as an image: free white, occupied black, unknown grey, each kind the
        map has labelled for a legend."""
        from matplotlib.patches import Rectangle

        (x0, y0), (x1, y1) = self.bounds
        ax.imshow(
            _COLOURS[self.cells.T],
            origin="lower",
            extent=(x0, x1, y0, y1),
            interpolation="nearest",
            zorder=0,
        )
        present = np.bincount(self.cells.ravel(), minlength=3) > 0
        unknown = f"unknown ({'free' if self.allow_unknown else 'blocked'})"
        for code, label in ((FREE, "free"), (OCCUPIED, "occupied"), (UNKNOWN, unknown)):
            if present[code]:
                # A patch of no size: it draws nothing and stands for the colour in a legend.
                ax.add_patch(
                    Rectangle((x0, y0), 0, 0, facecolor=_COLOURS[code], edgecolor="0.4",
                              linewidth=0.5, label=label)
                )  # fmt: skip
        if self.y_down and not ax.yaxis_inverted():
            ax.invert_yaxis()

    def known_bounds(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """``((x_min, y_min), (x_max, y_max))`` of the cells that are not unknown (the
        whole grid if every cell is unknown): the part of the map worth drawing."""
        known = np.argwhere(self.cells != UNKNOWN)
        if len(known) == 0:
            return self.bounds
        (x0, y0), r = self.grid.origin, self.resolution
        low, high = known.min(axis=0), known.max(axis=0) + 1
        return (
            (float(x0 + low[0] * r), float(y0 + low[1] * r)),
            (float(x0 + high[0] * r), float(y0 + high[1] * r)),
        )

    def describe(self) -> str:
        """One line: kind, name, size, occupied and unknown cells, and the note."""
        nx, ny = self.grid.shape
        counts = np.bincount(self.cells.ravel(), minlength=3)
        line = (
            f"{self.kind} {self.name!r}: {nx} x {ny} cells of {self.resolution:g} m, "
            f"{counts[OCCUPIED]} occupied"
        )
        if counts[UNKNOWN]:
            line += (
                f", {counts[UNKNOWN]} unknown ({'allowed' if self.allow_unknown else 'blocked'})"
            )
        return f"{line}; {self.note}" if self.note else line


def blocked_rectangles(blocked: np.ndarray) -> np.ndarray:
    """(K, 4) rectangles ``i0, i1, j0, j1`` (half-open cell ranges) covering exactly the
    True cells of an ``[i, j]`` array: runs along j, merged across equal runs in i."""
    rectangles = []
    open_runs: dict[tuple[int, int], int] = {}  # (j0, j1) -> first i
    for i in range(blocked.shape[0] + 1):
        runs = set(_runs(blocked[i])) if i < blocked.shape[0] else set()
        for run in [run for run in open_runs if run not in runs]:
            rectangles.append((open_runs.pop(run), i, *run))
        for run in runs:
            open_runs.setdefault(run, i)
    return np.array(sorted(rectangles), dtype=np.int64).reshape(-1, 4)


def _runs(column: np.ndarray) -> list[tuple[int, int]]:
    edges = np.flatnonzero(np.diff(np.concatenate([[0], column.astype(np.int8), [0]])))
    return list(zip(edges[0::2].tolist(), edges[1::2].tolist(), strict=True))


def occupancy_mesh(world: OccupancyWorld, height: float = EXTRUSION_HEIGHT) -> trimesh.Trimesh:
    """The world's blocked cells as box solids from the floor to ``height``: one closed box
    per rectangle of ``blocked_rectangles``, each its own component (boxes may touch).

    Nothing is extruded beyond the grid.
    """
    import trimesh  # only here: planning on an occupancy grid never needs it

    height = positive_number(height, "extrusion height (m)")
    rectangles = blocked_rectangles(world.grid.blocked)
    if len(rectangles) == 0:
        raise GridplanInputError(f"{world.kind} {world.name!r} has no blocked cells to extrude")
    (x0, y0), r = world.grid.origin, world.resolution
    low = np.column_stack(
        [x0 + rectangles[:, 0] * r, y0 + rectangles[:, 2] * r, np.zeros(len(rectangles))]
    )
    high = np.column_stack(
        [x0 + rectangles[:, 1] * r, y0 + rectangles[:, 3] * r, np.full(len(rectangles), height)]
    )
    unit = trimesh.creation.box(bounds=[[0, 0, 0], [1, 1, 1]])
    corners = np.asarray(unit.vertices)
    vertices = low[:, None, :] + corners[None, :, :] * (high - low)[:, None, :]
    faces = (
        np.asarray(unit.faces)[None, :, :]
        + (len(corners) * np.arange(len(rectangles)))[:, None, None]
    )
    return trimesh.Trimesh(vertices.reshape(-1, 3), faces.reshape(-1, 3), process=False)


def occupancy_mesh_world(world: OccupancyWorld, height: float = EXTRUSION_HEIGHT) -> MeshWorld:
    """``occupancy_mesh`` as a MeshWorld (FCL validity), named and sourced as ``world``."""
    return MeshWorld(occupancy_mesh(world, height), name=world.name, source=world.source)
