"""ROS bags as worlds: the last ``nav_msgs/OccupancyGrid`` on a topic of a ROS 2 or ROS 1 bag.

A bag is a rosbag2 folder (``metadata.yaml`` beside its storage file), that storage file
alone (``.mcap`` or ``.db3``), or a ROS 1 ``.bag``; rosbags reads all of them without a
ROS install. The world is the last message on the topic (``/map`` unless told), in log
time, placed by its ``info``: resolution, origin (a rotated origin is refused, as for a
map_server YAML; an unset, all-zero orientation counts as none, as Nav2 ignores it) and
the header's frame.

Values become cells by the map_server maps' rule (``ros_map.occupancy_cells``): -1
unknown, 100 occupied, 0 to 99 free. A costmap published as an OccupancyGrid (Nav2's or
move_base's ``.../costmap``) has 100 for lethal cells (an obstacle in the cell), 99 for
inscribed ones (within the costmap robot's inscribed radius of one) and 1 to 98 for
inflation: read by the same rule, only the lethal cells block, because the validity test
keeps this robot's own radius (and safety margin) off them; blocking the inscribed cells
too would inflate the obstacles twice.

The resolution is a float32 in the message: it is taken as the shortest decimal that
rounds to that float32 (``meant_float32``), the value the map's author wrote, so that a
map read from a bag is the same world as its YAML and image.
"""

from __future__ import annotations

import math
import struct
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import GridplanInputError
from .names import world_name
from .occupancy import OccupancyWorld
from .ros_map import MAX_MAP_CELLS, occupancy_cells

# A rosbag2 storage file alone, or a ROS 1 bag; a rosbag2 folder is recognised as a folder.
BAG_SUFFIXES = (".mcap", ".db3", ".bag")
DEFAULT_MAP_TOPIC = "/map"
OCCUPANCY_GRID = "nav_msgs/msg/OccupancyGrid"
INSTALL_HINT = "pip install 'gridplan-ompl[ros]'"
COSTMAP_RULE = (
    "100 lethal blocked, 99 inscribed and 1-98 inflation free (the robot's own radius is "
    "kept off lethal cells)"
)
# An origin whose quaternion's x, y, z are at most this (relative to w) is not rotated.
_ROTATION_TOLERANCE = 1e-9


def is_ros_bag(path: Path) -> bool:
    """Is ``path`` a bag: a folder (a rosbag2 bag) or a file with a bag's suffix?"""
    return path.is_dir() or path.suffix.lower() in BAG_SUFFIXES


def require_rosbags(what: str) -> None:
    """GridplanInputError saying how to install rosbags when it is missing; ``what`` is
    what needs it."""
    try:
        import rosbags  # noqa: F401
    except ImportError:
        raise GridplanInputError(
            f"{what} needs the rosbags library, which is not installed: {INSTALL_HINT}"
        ) from None


def load_ros_bag(
    path: Path, map_topic: str | None = None, allow_unknown: bool = False
) -> OccupancyWorld:
    """The last OccupancyGrid on ``map_topic`` (default ``/map``) of the bag at ``path``,
    as an OccupancyWorld in the message's frame. Unknown cells (and everything beyond the
    grid) are blocked unless ``allow_unknown``. GridplanInputError naming the bag and the
    fault for a bag that cannot be read, lacks the topic, or holds a map that cannot be
    planned on."""
    topic = DEFAULT_MAP_TOPIC if map_topic is None else map_topic
    where = f"ROS bag {path}"
    message = read_last_message(path, topic)
    info = message.info
    width, height = int(info.width), int(info.height)
    if width < 1 or height < 1:
        raise GridplanInputError(f"{where}: the map on {topic} is empty ({width} x {height})")
    if width * height > MAX_MAP_CELLS:
        raise GridplanInputError(
            f"{where}: the map on {topic} has {width * height:,} cells, more than the "
            f"{MAX_MAP_CELLS:,} a map may have"
        )
    if len(message.data) != width * height:
        raise GridplanInputError(
            f"{where}: the map on {topic} holds {len(message.data)} values for "
            f"{width} x {height} cells"
        )
    resolution = meant_float32(info.resolution)
    if not (math.isfinite(resolution) and resolution > 0):
        raise GridplanInputError(
            f"{where}: the map on {topic} has resolution {resolution!r}; it must be > 0"
        )
    position, orientation = info.origin.position, info.origin.orientation
    if not (math.isfinite(position.x) and math.isfinite(position.y)):
        raise GridplanInputError(f"{where}: the map on {topic} has a non-finite origin")
    _check_not_rotated(orientation, f"{where}: the map on {topic}")
    # data runs along x first, rows from the origin's side: data[j * width + i].
    values = np.asarray(message.data, dtype=np.int8).reshape(height, width)
    costmap = "costmap" in topic.rsplit("/", 1)[-1]
    frame = message.header.frame_id or "map"
    return OccupancyWorld(
        occupancy_cells(values).T,
        (float(position.x), float(position.y)),
        resolution,
        allow_unknown=allow_unknown,
        name=_bag_name(path),
        source=path,
        kind="ROS bag",
        frame=frame,
        note=f"costmap {topic} in frame {frame}: {COSTMAP_RULE}"
        if costmap
        else f"map {topic} in frame {frame}",
    )


def read_last_message(path: Path, topic: str) -> Any:
    """The last OccupancyGrid on ``topic`` in the bag at ``path``, deserialised."""
    where = f"ROS bag {path}"
    require_rosbags(f"reading the {where}")
    from rosbags.highlevel import AnyReader, AnyReaderError
    from rosbags.typesys import Stores, get_typestore

    if not path.exists():
        raise GridplanInputError(f"{where} not found; pass a rosbag2 folder, .mcap, .db3 or .bag")
    message = None
    try:
        # Bags recorded before Iron carry no type definitions: the standard ones serve.
        with AnyReader([path], default_typestore=get_typestore(Stores.LATEST)) as reader:
            grids = sorted({c.topic for c in reader.connections if c.msgtype == OCCUPANCY_GRID})
            types = {c.msgtype for c in reader.connections if c.topic == topic}
            if types == {OCCUPANCY_GRID}:
                found = [c for c in reader.connections if c.topic == topic]
                last = None
                for connection, _, raw in reader.messages(connections=found):
                    last = (raw, connection.msgtype)
                message = reader.deserialize(*last) if last is not None else None
    except (AnyReaderError, FileNotFoundError) as err:
        raise GridplanInputError(f"{where} could not be read: {_one_line(err)}") from None
    except (ValueError, IndexError, KeyError, struct.error) as err:
        # Bytes that do not decode as their type: a damaged storage file.
        raise GridplanInputError(
            f"{where}: a message on {topic} could not be decoded: {_one_line(err)}"
        ) from None
    if not types:
        choice = (
            f"its OccupancyGrid topics: {', '.join(grids)} (choose one with --map-topic)"
            if grids
            else "it holds no OccupancyGrid topic"
        )
        raise GridplanInputError(f"{where} has no topic {topic}; {choice}")
    if types != {OCCUPANCY_GRID}:
        other = sorted(types - {OCCUPANCY_GRID})[0]
        raise GridplanInputError(f"{where}: topic {topic} holds {other}, not {OCCUPANCY_GRID}")
    if message is None:
        raise GridplanInputError(f"{where}: topic {topic} holds no message")
    return message


def meant_float32(value: float) -> float:
    """The shortest decimal that rounds to the same float32 as ``value``, as a float.

    A float32 field (an OccupancyGrid's resolution) reads back widened: 0.05 is stored
    as 0.05000000074505806. Every decimal of up to 6 significant digits (float32's
    guaranteed precision) is the shortest one that rounds to its float32, so this
    recovers what was written; most of 7 digits too, not all (8590059000 comes back
    as 8590058000)."""
    return float(np.format_float_scientific(np.float32(value), unique=True))


def _check_not_rotated(orientation: Any, where: str) -> None:
    x, y, z, w = (float(orientation.x), float(orientation.y), float(orientation.z), orientation.w)
    tilt = max(abs(x), abs(y), abs(z))
    if not (math.isfinite(tilt) and math.isfinite(w)) or tilt > _ROTATION_TOLERANCE * abs(w):
        yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        raise GridplanInputError(
            f"{where} has a rotated origin (quaternion x {x:g}, y {y:g}, z {z:g}, w {w:g}; "
            f"yaw {yaw:g} rad), which is not supported; publish the map axis-aligned"
        )


def _bag_name(path: Path) -> str:
    """A rosbag2 folder's name; a bag file is named as any world file is (``world_name``)."""
    return path.name if path.is_dir() else world_name(path)


def _one_line(err: BaseException) -> str:
    return " ".join(str(err).split()) or type(err).__name__
