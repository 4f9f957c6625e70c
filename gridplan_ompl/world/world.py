"""What every kind of world offers the planners, and ``load_world`` for any world file.

A world is where the robot plans: a floor area (``bounds``) and obstacles. Each kind of
world knows how to decide validity for a robot standing in it (``validity_checker``) and
how to draw its obstacles. ``make_setup``, the study and the command line use only this
interface, so any world file they are given plans the same way.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

import numpy as np
from ompl import base as ob

from ..errors import GridplanInputError
from ..resources import default_world_file
from ..robot import Robot
from .mesh import MeshWorld, load_mesh_world
from .movingai import load_movingai_map
from .occupancy import OccupancyWorld
from .ros_bag import BAG_SUFFIXES, is_ros_bag, load_ros_bag
from .ros_map import load_ros_map

if TYPE_CHECKING:
    from matplotlib.axes import Axes

Bounds = tuple[tuple[float, float], tuple[float, float]]

# trimesh reads these (and more); each becomes a MeshWorld.
MESH_SUFFIXES = (".stl", ".obj", ".ply", ".off", ".glb", ".gltf", ".dae")
# A ROS map_server map is its YAML file; a MovingAI map its .map file.
ROS_MAP_SUFFIXES = (".yaml", ".yml")
MOVINGAI_SUFFIX = ".map"
# The grid planners' cell size on worlds without cells of their own: the paper's 5 cm.
DEFAULT_RESOLUTION = 0.05


class World(Protocol):
    """A world the robot plans in. ``bounds`` is ``((x_min, y_min), (x_max, y_max))`` in
    metres: the floor area states are sampled from; ``source`` is the file it came from."""

    name: str
    bounds: Bounds
    source: Path | None

    def validity_checker(
        self, si: ob.SpaceInformation, robot: Robot, safety_margin: float = 0.0
    ) -> ob.StateValidityChecker:
        """An OMPL checker: is ``robot`` at (x, y), its radius inflated by
        ``safety_margin``, free of the obstacles?"""
        ...

    def draw(self, ax: Axes, robot: Robot) -> None:
        """Draw the obstacles ``robot`` can meet onto ``ax``, in metres."""
        ...


def load_world(
    path: str | Path | None = None, allow_unknown: bool = False, map_topic: str | None = None
) -> World:
    """Read a world file (default: the shipped ACE lab); its kind follows from its suffix.

    A triangle mesh (STL, OBJ, PLY, ...) is a MeshWorld; a ROS map_server ``.yaml``, a
    MovingAI ``.map`` and a ROS bag (a rosbag2 folder, ``.mcap``, ``.db3`` or ROS 1
    ``.bag``: its OccupancyGrid on ``map_topic``, default ``/map``) are OccupancyWorlds.
    ``allow_unknown`` lets the robot onto a ROS map's unknown cells (MovingAI maps have
    none; meshes no cells).
    """
    path = Path(path) if path is not None else default_world_file()
    suffix = path.suffix.lower()
    if is_ros_bag(path):
        return load_ros_bag(path, map_topic, allow_unknown=allow_unknown)
    if map_topic is not None:
        raise GridplanInputError(
            f"a map topic ({map_topic}) applies to a ROS bag only; world file {path} is not one"
        )
    if suffix in MESH_SUFFIXES:
        return load_mesh_world(path)
    if suffix in ROS_MAP_SUFFIXES:
        return load_ros_map(path, allow_unknown=allow_unknown)
    if suffix == MOVINGAI_SUFFIX:
        return load_movingai_map(path)
    raise GridplanInputError(
        f"world file {path} has an unknown kind ({path.suffix or 'no suffix'}); give a "
        f"triangle mesh ({', '.join(MESH_SUFFIXES)}), a ROS map_server map "
        f"({', '.join(ROS_MAP_SUFFIXES)}), a MovingAI map ({MOVINGAI_SUFFIX}) or a ROS bag "
        f"(a rosbag2 folder, {', '.join(BAG_SUFFIXES)})"
    )


def first_off_floor(world: World, x: np.ndarray, y: np.ndarray) -> int | None:
    """The index of the first point (x[k], y[k]) off the world's floor, None if none is."""
    (x_low, y_low), (x_high, y_high) = world.bounds
    outside = (x < x_low) | (x > x_high) | (y < y_low) | (y > y_high)
    return int(np.argmax(outside)) if outside.any() else None


def floor_text(world: World) -> str:
    """The world's floor in words: ``x in [0, 14.5], y in [0, 9.1] m``."""
    (x_low, y_low), (x_high, y_high) = world.bounds
    return f"x in [{x_low:g}, {x_high:g}], y in [{y_low:g}, {y_high:g}] m"


def default_resolution(world: World) -> float:
    """The grid planners' natural cell size on ``world``: a map's own cells, else 5 cm."""
    return world.resolution if isinstance(world, OccupancyWorld) else DEFAULT_RESOLUTION


def world_digest(world: World) -> str:
    """A short digest of what the robot meets in ``world``: a mesh's triangles; a map's
    cells, where they lie and their size, and whether its unknown cells and its robot
    (a point or a disk) block. Worlds whose digests are equal plan alike."""
    if isinstance(world, OccupancyWorld):
        parts = [
            world.cells,
            np.array(world.bounds),
            np.array([world.resolution]),
            np.array([world.allow_unknown, world.point_robot]),
        ]
    elif isinstance(world, MeshWorld):
        parts = [np.asarray(world.geometry.vertices), np.asarray(world.geometry.faces)]
    else:
        raise TypeError(f"no digest of a {type(world).__name__}")
    digest = hashlib.sha256()
    for part in parts:
        digest.update(np.ascontiguousarray(part).tobytes())
    return digest.hexdigest()[:16]
