"""A plan, and the physics run that drove it, as a rosbag2 bag for ros2 bag play, RViz and
Foxglove.

The bag is a folder with ``metadata.yaml`` and one storage file (MCAP or sqlite3), as
``ros2 bag record`` writes it (rosbag2 format version 8, Jazzy's). Its topics, in Nav2's
frames (``map``, or the frame of a map read from a bag; ``odom``; ``base_footprint``):

- ``/map`` (nav_msgs/OccupancyGrid, once, transient-local QoS as map_server offers it):
  the world as cells, 100 occupied, -1 unknown, 0 free. A map world's own cells; a mesh
  world's obstacle cells on the planning grid (``MeshWorld.obstacle_cells``).
- ``/plan`` (nav_msgs/Path, once): the planner's path, each pose heading to the next
  waypoint (the last keeps the heading of the segment into it).
- ``/cmd_vel`` (geometry_msgs/Twist, or TwistStamped in ``base_footprint``): the timed
  trajectory's forward speed and yaw rate at its samples, ``SAMPLE_STEP`` apart.
- from a physics run, ``/odom`` (nav_msgs/Odometry, ``odom`` -> ``base_footprint``) and
  ``/tf`` (the map frame -> ``odom`` and ``odom`` -> ``base_footprint``) at each control
  instant. ``odom`` is where the robot started, as wheel odometry starts at zero; the
  simulated localisation is perfect, so map -> ``odom`` stays that start pose.

Every stamp is its message's log time: ``/map`` and ``/plan`` at the start, trajectory
sample t and control instant t at start + t, the start being the wall clock when written.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ..constants import BAG_STORAGES
from ..errors import GridplanInputError
from ..world import MeshWorld, OccupancyWorld, World
from ..world.occupancy import OCCUPIED, UNKNOWN
from ..world.ros_bag import require_rosbags
from ..world.ros_map import GRID_FREE, GRID_OCCUPIED, GRID_UNKNOWN

if TYPE_CHECKING:
    from ..robot import Robot
    from ..simulation.run import ExecutedRun
    from ..trajectory import Trajectory

MAP_FRAME, ODOM_FRAME, BASE_FRAME = "map", "odom", "base_footprint"
OCCUPANCY_GRID = "nav_msgs/msg/OccupancyGrid"
PATH = "nav_msgs/msg/Path"
TWIST, TWIST_STAMPED = "geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped"
ODOMETRY = "nav_msgs/msg/Odometry"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
# Jazzy's metadata (QoS as numbers), which Humble, Jazzy and later all read.
BAG_VERSION: Literal[8] = 8


@dataclass(frozen=True)
class BagRun:
    """What a bag records: the ``world`` planned in (its ``/map``: a map world's own
    cells, a mesh world's obstacle cells at the planning grid's ``resolution``), the
    ``robot``, the planner's ``path`` (K, 2), the timed ``trajectory`` along it and the
    physics run ``executed`` (None: no ``/odom`` and ``/tf``)."""

    world: World
    robot: Robot
    resolution: float
    path: np.ndarray
    trajectory: Trajectory
    executed: ExecutedRun | None = None


def write_bag(
    folder: Path,
    name: str,
    run: BagRun,
    *,
    storage: str = BAG_STORAGES[0],
    stamped: bool = False,
    start_ns: int | None = None,
) -> dict[str, int]:
    """Write the bag of ``run`` into the empty ``folder`` (its storage file named
    ``name``, the bag's final folder name) and return the message count per topic.
    ``stamped`` writes ``/cmd_vel`` as TwistStamped; ``start_ns`` is the first stamp
    (default: now)."""
    require_rosbags("writing a ROS bag")
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    from ..trajectory.trajectory import SAMPLE_STEP

    start = time.time_ns() if start_ns is None else start_ns
    world = run.world
    frame = world.frame if isinstance(world, OccupancyWorld) else MAP_FRAME
    if frame in (ODOM_FRAME, BASE_FRAME):
        raise GridplanInputError(
            f"the map of world {world.name!r} is in frame {frame}, which the bag's "
            f"{ODOM_FRAME} -> {BASE_FRAME} tree uses; give a map in a fixed frame (map)"
        )
    messages = _Messages(get_typestore(Stores.ROS2_JAZZY))
    values, origin, cell = map_values(world, run.robot, run.resolution)
    samples = run.trajectory.sample(SAMPLE_STEP)
    stamps = (start + np.round(samples.t * 1e9).astype(np.int64)).tolist()
    topics: dict[str, tuple[str, list[tuple[int, Any]]]] = {
        "/map": (
            OCCUPANCY_GRID,
            [(start, messages.occupancy_grid(values, origin, cell, frame, start))],
        ),
        "/plan": (PATH, [(start, messages.path(run.path, frame, start))]),
        "/cmd_vel": (
            TWIST_STAMPED if stamped else TWIST,
            [
                (stamp, messages.twist(v, omega, stamp if stamped else None))
                for stamp, v, omega in zip(stamps, samples.v, samples.omega, strict=True)
            ],
        ),
    }
    if run.executed is not None:
        odometry, transforms = messages.run(run.executed, frame, start)
        topics["/odom"] = (ODOMETRY, odometry)
        topics["/tf"] = (TF_MESSAGE, transforms)
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    inside = folder / name
    with Writer(inside, version=BAG_VERSION, storage_plugin=plugin) as writer:
        for topic, (msgtype, stamped_messages) in topics.items():
            connection = writer.add_connection(
                topic,
                msgtype,
                typestore=messages.store,
                offered_qos_profiles=[_qos(latched=topic == "/map")],
            )
            for stamp, message in stamped_messages:
                writer.write(connection, stamp, messages.store.serialize_cdr(message, msgtype))
    # rosbags made a folder of its own; its files name each other relatively.
    for file in inside.iterdir():
        file.rename(folder / file.name)
    inside.rmdir()
    return {topic: len(stamped_messages) for topic, (_, stamped_messages) in topics.items()}


def map_values(
    world: World, robot: Robot, resolution: float
) -> tuple[np.ndarray, tuple[float, float], float]:
    """The world as OccupancyGrid values ``[i, j]`` (100 occupied, -1 unknown, 0 free),
    the lower-left corner of cell (0, 0) and the cell size: a map world's own cells, a
    mesh world's obstacle cells at ``resolution``."""
    if isinstance(world, OccupancyWorld):
        values = np.full(world.cells.shape, GRID_FREE, dtype=np.int8)
        values[world.cells == OCCUPIED] = GRID_OCCUPIED
        values[world.cells == UNKNOWN] = GRID_UNKNOWN
        return values, world.grid.origin, world.resolution
    if not isinstance(world, MeshWorld):
        raise GridplanInputError(f"world {world.name!r} has no cells to write as /map")
    occupied, spec = world.obstacle_cells(robot, resolution)
    values = np.where(occupied, GRID_OCCUPIED, GRID_FREE).astype(np.int8)
    return values, (float(spec.low[0]), float(spec.low[1])), spec.resolution


def _qos(latched: bool) -> Any:
    """The QoS ``ros2 bag record`` stores for a publisher: reliable, and transient local
    for a latched one (map_server's /map), else volatile. History and depth are not
    discovered (unknown, 0), durations infinite."""
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )

    infinite = QosTime(9223372036, 854775807)
    durability = QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE
    return Qos(
        QosHistory.UNKNOWN, 0, QosReliability.RELIABLE, durability, infinite, infinite,
        QosLiveliness.AUTOMATIC, infinite, False,
    )  # fmt: skip


class _Messages:
    """Builds the messages from the typestore's classes (every field by keyword)."""

    def __init__(self, store: Any) -> None:
        self.store = store
        self.types = store.types

    def header(self, stamp: int, frame: str) -> Any:
        seconds, nanoseconds = divmod(stamp, 1_000_000_000)
        time_ = self.types["builtin_interfaces/msg/Time"](sec=seconds, nanosec=nanoseconds)
        return self.types["std_msgs/msg/Header"](stamp=time_, frame_id=frame)

    def pose(self, x: float, y: float, heading: float) -> Any:
        T = self.types
        return T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=0.0),
            orientation=self.quaternion(heading),
        )

    def quaternion(self, heading: float) -> Any:
        return self.types["geometry_msgs/msg/Quaternion"](
            x=0.0, y=0.0, z=math.sin(heading / 2), w=math.cos(heading / 2)
        )

    def vector(self, x: float, y: float, z: float) -> Any:
        return self.types["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=float(z))

    def occupancy_grid(
        self, values: np.ndarray, origin: tuple[float, float], cell: float, frame: str, stamp: int
    ) -> Any:
        T = self.types
        width, height = values.shape
        info = T["nav_msgs/msg/MapMetaData"](
            map_load_time=self.header(stamp, frame).stamp,
            resolution=cell,
            width=width,
            height=height,
            origin=self.pose(origin[0], origin[1], 0.0),
        )
        # data runs along x first, from the origin's row: data[j * width + i].
        data = np.ascontiguousarray(values.T).ravel()
        return T[OCCUPANCY_GRID](header=self.header(stamp, frame), info=info, data=data)

    def path(self, points: np.ndarray, frame: str, stamp: int) -> Any:
        steps = np.diff(points, axis=0)
        headings = np.arctan2(steps[:, 1], steps[:, 0]).tolist()
        headings.append(headings[-1] if headings else 0.0)
        poses = [
            self.types["geometry_msgs/msg/PoseStamped"](
                header=self.header(stamp, frame), pose=self.pose(x, y, heading)
            )
            for (x, y), heading in zip(points.tolist(), headings, strict=True)
        ]
        return self.types[PATH](header=self.header(stamp, frame), poses=poses)

    def twist(self, v: float, omega: float, stamp: int | None) -> Any:
        twist = self.types[TWIST](linear=self.vector(v, 0, 0), angular=self.vector(0, 0, omega))
        if stamp is None:
            return twist
        return self.types[TWIST_STAMPED](header=self.header(stamp, BASE_FRAME), twist=twist)

    def run(self, executed: ExecutedRun, frame: str, start: int) -> tuple[list, list]:
        """``/odom`` and ``/tf`` at each control instant, odom placed at the first pose."""
        T = self.types
        x0, y0, heading0 = executed.x[0], executed.y[0], executed.theta[0]
        cos0, sin0 = math.cos(heading0), math.sin(heading0)
        dx, dy = executed.x - x0, executed.y - y0
        odom_x, odom_y = cos0 * dx + sin0 * dy, -sin0 * dx + cos0 * dy
        odom_heading = executed.theta - heading0
        stamps = start + np.round(executed.t * 1e9).astype(np.int64)
        covariance = np.zeros(36)
        start_transform = T["geometry_msgs/msg/Transform"](
            translation=self.vector(x0, y0, 0), rotation=self.quaternion(heading0)
        )
        odometry, transforms = [], []
        for k, stamp in enumerate(stamps.tolist()):
            pose = self.pose(odom_x[k], odom_y[k], odom_heading[k])
            twist = T[TWIST](
                linear=self.vector(executed.v[k], 0, 0),
                angular=self.vector(0, 0, executed.omega[k]),
            )
            odometry.append(
                (
                    stamp,
                    T[ODOMETRY](
                        header=self.header(stamp, ODOM_FRAME),
                        child_frame_id=BASE_FRAME,
                        pose=T["geometry_msgs/msg/PoseWithCovariance"](
                            pose=pose, covariance=covariance
                        ),
                        twist=T["geometry_msgs/msg/TwistWithCovariance"](
                            twist=twist, covariance=covariance
                        ),
                    ),
                )
            )
            base = T["geometry_msgs/msg/Transform"](
                translation=self.vector(odom_x[k], odom_y[k], 0),
                rotation=self.quaternion(odom_heading[k]),
            )
            transforms.append(
                (
                    stamp,
                    T[TF_MESSAGE](
                        transforms=[
                            T["geometry_msgs/msg/TransformStamped"](
                                header=self.header(stamp, frame),
                                child_frame_id=ODOM_FRAME,
                                transform=start_transform,
                            ),
                            T["geometry_msgs/msg/TransformStamped"](
                                header=self.header(stamp, ODOM_FRAME),
                                child_frame_id=BASE_FRAME,
                                transform=base,
                            ),
                        ]
                    ),
                )
            )
        return odometry, transforms
