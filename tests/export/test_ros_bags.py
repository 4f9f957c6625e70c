"""ROS bags in and out: worlds read from bags that rosbags' own writers made (ROS 2 MCAP and
sqlite3, ROS 1) and from a ROS 1 recording made by someone else; the bags ``plan --bag``
and ``simulate --bag`` write, read back with rosbags' reader."""

from __future__ import annotations

import math
import re
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st
from rosbags.highlevel import AnyReader
from rosbags.interfaces import QosDurability
from rosbags.rosbag1 import Writer as Ros1Writer
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from gridplan_ompl import load_robot
from gridplan_ompl.cli import main
from gridplan_ompl.collision import CollisionModel
from gridplan_ompl.runs.queries import QuerySolver
from gridplan_ompl.trajectory.samples import DECIMALS
from gridplan_ompl.world import OCCUPIED, UNKNOWN, load_world, read_map_yaml
from gridplan_ompl.world.ros_bag import INSTALL_HINT, meant_float32
from gridplan_ompl.world.ros_map import map_server_values, read_map_image

from ..support.data import DATA, DEPOT
from ..support.maps import (
    blocked_squares,
    path_clearance,
    pixel_centre,
    write_corridor_map,
    write_room_stl,
)

DEPOT_START, DEPOT_GOAL = (2.0, 2.0), (28.0, 13.0)
COSTMAP_BAG = DATA / "ros-bags" / "turtlebot3-costmaps" / "base_cmaps.bag"
GLOBAL_COSTMAP = "/move_base/global_costmap/costmap"
GRID = "nav_msgs/msg/OccupancyGrid"
ROS2 = get_typestore(Stores.ROS2_HUMBLE)
ROS1 = get_typestore(Stores.ROS1_NOETIC)
NOT_ROTATED = (0.0, 0.0, 0.0, 1.0)


def grid_message(
    store, data, width, height, origin=(0.0, 0.0), orientation=NOT_ROTATED, resolution=0.05
):
    """An OccupancyGrid as map_server publishes it (frame map)."""
    T = store.types
    header_type = T["std_msgs/msg/Header"]
    stamp = T["builtin_interfaces/msg/Time"](sec=12, nanosec=0)
    header = (
        header_type(seq=0, stamp=stamp, frame_id="map")
        if "seq" in header_type.__dataclass_fields__
        else header_type(stamp=stamp, frame_id="map")
    )
    x, y, z, w = orientation
    info = T["nav_msgs/msg/MapMetaData"](
        map_load_time=stamp,
        resolution=resolution,
        width=width,
        height=height,
        origin=T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=origin[0], y=origin[1], z=0.0),
            orientation=T["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w),
        ),
    )
    return T[GRID](header=header, info=info, data=np.asarray(data, dtype=np.int8))


def depot_values() -> tuple[np.ndarray, int, int]:
    """The depot as map_server publishes it: the image's values, bottom row first."""
    metadata = read_map_yaml(DEPOT)
    values = map_server_values(read_map_image(metadata.image, DEPOT), metadata)
    height, width = values.shape
    return values[::-1].ravel(), width, height


def write_ros2(path: Path, messages, storage=StoragePlugin.MCAP, version=9) -> Path:
    """A rosbag2 bag of (topic, type, message) in that order, 1 s apart, with rosbags' Writer."""
    with Writer(path, version=version, storage_plugin=storage) as writer:
        connections = {}
        for k, (topic, msgtype, message) in enumerate(messages):
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=ROS2)
            writer.write(connections[topic], (k + 1) * 10**9, ROS2.serialize_cdr(message, msgtype))
    return path


def write_ros1(path: Path, messages) -> Path:
    with Ros1Writer(path) as writer:
        connections = {}
        for k, (topic, msgtype, message) in enumerate(messages):
            if topic not in connections:
                connections[topic] = writer.add_connection(
                    topic, msgtype, typestore=ROS1, latching=1
                )
            writer.write(connections[topic], (k + 1) * 10**9, ROS1.serialize_ros1(message, msgtype))
    return path


@pytest.fixture(scope="module")
def bags(tmp_path_factory) -> dict[str, Path]:
    """The depot on /map in every form a user may pass, after an earlier, empty map."""
    folder = tmp_path_factory.mktemp("bags")
    data, width, height = depot_values()
    earlier = np.zeros(12, dtype=np.int8)
    for store, name in ((ROS2, "ros2"), (ROS1, "ros1")):
        messages = [
            ("/map", GRID, grid_message(store, earlier, 4, 3)),
            ("/map", GRID, grid_message(store, data, width, height)),
        ]
        if name == "ros1":
            write_ros1(folder / "depot.bag", messages)
        else:
            write_ros2(folder / "mcap", messages)
            write_ros2(folder / "sqlite", messages, StoragePlugin.SQLITE3, version=8)
    forms = {
        "rosbag2 folder (MCAP)": folder / "mcap",
        "rosbag2 folder (sqlite3)": folder / "sqlite",
        "ROS 1 bag": folder / "depot.bag",
    }
    # The storage files alone, moved out of their folders.
    for source, suffix in (
        (folder / "mcap" / "mcap.mcap", ".mcap"),
        (folder / "sqlite" / "sqlite.db3", ".db3"),
    ):
        alone = folder / f"alone{suffix}"
        shutil.copy(source, alone)
        forms[f"bare {suffix}"] = alone
    return forms


@pytest.fixture(scope="module")
def depot():
    return load_world(DEPOT)


@pytest.mark.parametrize(
    "form",
    ["rosbag2 folder (MCAP)", "rosbag2 folder (sqlite3)", "ROS 1 bag", "bare .mcap", "bare .db3"],
)
def test_a_bag_of_the_depot_is_its_yaml_world_cell_for_cell(bags, depot, form):
    world = load_world(bags[form])
    assert world.cells.shape == depot.cells.shape == (604, 307)
    np.testing.assert_array_equal(world.cells, depot.cells)
    # The float32 0.05 comes back as the decimal that was written, not 0.05000000074505806.
    assert world.resolution == depot.resolution == 0.05
    assert world.grid.origin == depot.grid.origin and world.bounds == depot.bounds
    assert world.frame == "map" and "map /map in frame map" in world.describe()


def test_a_bag_of_the_depot_plans_the_yaml_worlds_path(bags, depot):
    robot = load_robot()
    lengths = []
    for world in (depot, load_world(bags["ROS 1 bag"])):
        solver = QuerySolver(world, robot, "JumpAStar", world.resolution, 10.0)
        result = solver.solve(DEPOT_START, DEPOT_GOAL)
        assert result.solved
        lengths.append(result.length)
    assert lengths[0] > 28.0
    assert lengths[1] == pytest.approx(lengths[0], abs=1e-9)


@given(
    digits=st.integers(min_value=1, max_value=999_999),
    exponent=st.integers(min_value=-12, max_value=6),
)
def test_the_decimal_written_survives_a_float32(digits, exponent):
    written = float(f"{digits}e{exponent}")
    widened = float(np.float32(written))
    assert meant_float32(widened) == written


def test_the_costmap_recorded_by_someone_else_blocks_its_lethal_cells(tmp_path):
    with AnyReader([COSTMAP_BAG]) as reader:
        connection = next(c for c in reader.connections if c.topic == GLOBAL_COSTMAP)
        _, _, raw = next(reader.messages(connections=[connection]))
        message = reader.deserialize(raw, connection.msgtype)
    values = np.asarray(message.data).reshape(message.info.height, message.info.width).T
    world = load_world(COSTMAP_BAG, map_topic=GLOBAL_COSTMAP)
    np.testing.assert_array_equal(world.cells == OCCUPIED, values == 100)
    assert (values == 99).sum() > 3000 and not (world.cells == UNKNOWN).any()
    assert world.grid.origin == (-10.0, -10.0) and world.resolution == 0.05
    assert world.name == "base_cmaps" and world.frame == "map"
    described = world.describe()
    assert "384 x 384 cells of 0.05 m, 3280 occupied" in described
    assert f"costmap {GLOBAL_COSTMAP} in frame map: 100 lethal blocked, 99 inscribed" in described
    local = load_world(COSTMAP_BAG, map_topic="/move_base/local_costmap/costmap")
    assert local.frame == "odom" and local.grid.shape == (60, 60)


def test_a_bag_file_of_a_generic_name_is_named_after_its_folder(tmp_path):
    (tmp_path / "house").mkdir()
    shutil.copy(COSTMAP_BAG, tmp_path / "house" / "map.bag")
    assert load_world(tmp_path / "house" / "map.bag", map_topic=GLOBAL_COSTMAP).name == "house"


def test_show_plan_and_export_gazebo_on_the_recorded_bag_take_one_command_each(tmp_path, capsys):
    world_options = ["--world", str(COSTMAP_BAG), "--map-topic", GLOBAL_COSTMAP]
    assert main(["show", *world_options, "--out", str(tmp_path / "house.png")]) == 0
    shown = capsys.readouterr().out
    assert "scenarios  2 of 2 from" in shown and (tmp_path / "house.png").stat().st_size > 0
    out = tmp_path / "plan"
    assert main(["plan", *world_options, "--case", "kitchen_to_bedroom", "--out", str(out)]) == 0
    world = load_world(COSTMAP_BAG, map_topic=GLOBAL_COSTMAP)
    assert world.describe() in capsys.readouterr().out
    path = np.loadtxt(out / "path.csv", delimiter=",", skiprows=1)
    scenarios = yaml.safe_load((COSTMAP_BAG.parent / "scenarios.yaml").read_text())
    np.testing.assert_allclose(path[0], scenarios["kitchen_to_bedroom"]["start"])
    np.testing.assert_allclose(path[-1], scenarios["kitchen_to_bedroom"]["goal"])
    radius = load_robot().radius
    low, high = blocked_squares(world.grid.blocked, world.grid.origin, world.resolution)
    assert path_clearance(path, low, high, radius) >= radius
    gazebo = tmp_path / "gazebo"
    export = ["export-gazebo", "--trajectory", str(out / "trajectory.csv"), "--out", str(gazebo)]
    assert main([*export, "--world", str(COSTMAP_BAG)]) == 2  # the bag has no /map
    assert "(choose one with --map-topic)" in capsys.readouterr().err and not gazebo.exists()
    assert main([*export, *world_options]) == 0
    exported = capsys.readouterr().out
    assert "world 'base_cmaps' (the blocked cells extruded to walls 2 m high)" in exported
    assert (gazebo / "base_cmaps.stl").stat().st_size > 0


def _truncated(source: Path, target: Path) -> Path:
    if source.is_dir():
        shutil.copytree(source, target)
        storage = next(p for p in target.iterdir() if p.suffix in (".mcap", ".db3"))
    else:
        shutil.copy(source, target)
        storage = target
    storage.write_bytes(storage.read_bytes()[: storage.stat().st_size // 2])
    return target


@pytest.fixture(scope="module")
def faulty(bags, tmp_path_factory) -> dict[str, tuple[list[str], str]]:
    """Bags that are no world, each with the fault its one-line error must name."""
    folder = tmp_path_factory.mktemp("faulty")
    data, width, height = depot_values()
    twist = ROS2.types["geometry_msgs/msg/Twist"]
    vector = ROS2.types["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
    turned = (0.0, 0.0, math.sin(0.25), math.cos(0.25))
    no_map = write_ros2(
        folder / "no_map",
        [("/cmd_vel", "geometry_msgs/msg/Twist", twist(linear=vector, angular=vector))],
    )
    wrong_type = write_ros2(
        folder / "wrong_type",
        [("/map", "geometry_msgs/msg/Twist", twist(linear=vector, angular=vector))],
    )
    rotated = write_ros2(
        folder / "rotated",
        [("/map", GRID, grid_message(ROS2, data, width, height, orientation=turned))],
    )
    short = write_ros2(
        folder / "short", [("/map", GRID, grid_message(ROS2, data[:-1], width, height))]
    )
    flat = write_ros2(
        folder / "flat", [("/map", GRID, grid_message(ROS2, data, width, height, resolution=0.0))]
    )
    huge = write_ros2(folder / "huge", [("/map", GRID, grid_message(ROS2, data, 10_000, 6_000))])
    with Writer(folder / "silent", version=9) as writer:
        writer.add_connection("/map", GRID, typestore=ROS2)
    (folder / "empty_folder").mkdir()
    (folder / "notes.txt").write_text("no bag\n")
    cut = {
        name: str(_truncated(bags[form], folder / target))
        for name, form, target in (
            ("mcap", "bare .mcap", "cut.mcap"),
            ("folder", "rosbag2 folder (MCAP)", "cut_folder"),
            ("db3", "bare .db3", "cut.db3"),
            ("ros1", "ROS 1 bag", "cut.bag"),
        )
    }
    ros1 = str(bags["ROS 1 bag"])
    unreadable = "could not be read"
    return {
        "no /map": ([str(no_map)], "has no topic /map; it holds no OccupancyGrid topic"),
        "topic of another type": (
            [str(wrong_type)],
            "topic /map holds geometry_msgs/msg/Twist, not nav_msgs/msg/OccupancyGrid",
        ),
        "rotated origin": ([str(rotated)], "has a rotated origin .*yaw 0.5 rad"),
        "too few values": (
            [str(short)],
            f"holds {width * height - 1} values for {width} x {height} cells",
        ),
        "zero resolution": ([str(flat)], "has resolution 0.0; it must be > 0"),
        "too many cells": ([str(huge)], "has 60,000,000 cells, more than the 50,000,000"),
        "no message": ([str(folder / "silent")], "topic /map holds no message"),
        "truncated .mcap": ([cut["mcap"]], f"{unreadable}: File end magic is invalid"),
        "truncated folder": ([cut["folder"]], unreadable),
        "truncated .db3": ([cut["db3"]], f"{unreadable}: .*malformed"),
        "truncated ROS 1 bag": ([cut["ros1"]], unreadable),
        "folder without metadata": ([str(folder / "empty_folder")], f"{unreadable}: .*metadata"),
        "missing bag": ([str(folder / "absent.mcap")], "not found"),
        "another topic missing": (
            [ros1, "--map-topic", "/costmap"],
            "has no topic /costmap; its OccupancyGrid topics: /map",
        ),
        "map topic on a YAML world": ([str(DEPOT), "--map-topic", "/map"], "ROS bag only"),
        "unknown kind": ([str(folder / "notes.txt")], r"a ROS bag \(a rosbag2 folder, .mcap"),
    }


@pytest.mark.parametrize(
    "fault",
    ["no /map", "topic of another type", "rotated origin", "too few values", "zero resolution",
     "too many cells", "no message", "truncated .mcap",
     "truncated folder", "truncated .db3", "truncated ROS 1 bag", "folder without metadata",
     "missing bag", "another topic missing", "map topic on a YAML world", "unknown kind"],
)  # fmt: skip
def test_a_bag_that_is_no_world_is_one_line_naming_it(faulty, fault, tmp_path, capsys):
    (world, *options), message = faulty[fault]
    out = tmp_path / "plan"
    status = main(
        ["plan", "--world", world, *options, "--start=2,2", "--goal=3,3", "--out", str(out)]
    )
    error = capsys.readouterr().err
    assert status == 2, error
    assert error.count("\n") == 1 and "Traceback" not in error, error
    assert world in error and re.search(message, error), error
    assert not out.exists()


def test_without_rosbags_a_bag_says_how_to_install_it(bags, tmp_path, capsys, monkeypatch):
    # As on a machine without the ros extra: importing rosbags fails.
    monkeypatch.setitem(sys.modules, "rosbags", None)
    monkeypatch.chdir(tmp_path)
    for argv in (
        ["show", "--world", str(bags["rosbag2 folder (MCAP)"]), "--out", "x.png"],
        ["plan", "--world", str(DEPOT), "--start=2,2", "--goal=3,3", "--bag", "bag"],
        ["simulate", "--case", "case2", "--bag", "bag"],
    ):
        assert main(argv) == 2
        error = capsys.readouterr().err
        assert error.count("\n") == 1 and "needs the rosbags library" in error, error
        assert INSTALL_HINT in error
    assert list(tmp_path.iterdir()) == []


def read_bag(path: Path) -> tuple[dict[str, list], dict[str, object]]:
    """Every message of a bag by topic as (log time, message), and its connections by topic."""
    messages: dict[str, list] = {}
    with AnyReader([path]) as reader:
        connections = {c.topic: c for c in reader.connections}
        for connection, stamp, raw in reader.messages():
            message = reader.deserialize(raw, connection.msgtype)
            messages.setdefault(connection.topic, []).append((stamp, message))
    return messages, connections


def _stamp(header) -> int:
    return header.stamp.sec * 10**9 + header.stamp.nanosec


def _yaw(q) -> float:
    assert q.x == q.y == 0.0
    return 2 * math.atan2(q.z, q.w)


def _as_written(name: str) -> float:
    """How far a value of the quantity ``name`` in our CSVs may lie from the one the bag
    carries: half a unit in the last of the decimals they write it with."""
    return 0.5 * 10.0 ** -DECIMALS[name] + 1e-12


def _table(path: Path) -> dict[str, np.ndarray]:
    lines = [line for line in path.read_text().splitlines() if not line.startswith("#")]
    values = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    return dict(zip(lines[0].split(","), values.T, strict=True))


@pytest.fixture(scope="module")
def written(bags, room, tmp_path_factory) -> Path:
    """``plan --bag`` on the depot read from a bag, as MCAP with Twist, on the corridor
    map as sqlite3 with TwistStamped, and ``simulate --bag`` in the room."""
    folder = tmp_path_factory.mktemp("written")
    start, goal = (f"--{name}={x!r},{y!r}" for name, (x, y) in
                   (("start", pixel_centre(10, 40)), ("goal", pixel_centre(70, 40))))  # fmt: skip
    depot = ["plan", "--world", str(bags["rosbag2 folder (MCAP)"])]
    runs = [
        [*depot, f"--start={DEPOT_START[0]},{DEPOT_START[1]}",
         f"--goal={DEPOT_GOAL[0]},{DEPOT_GOAL[1]}",
         "--out", str(folder / "plan"), "--bag", str(folder / "plan_bag")],
        ["plan", "--world", str(write_corridor_map(folder)), start, goal,
         "--out", str(folder / "stamped"), "--bag", str(folder / "stamped_bag"),
         "--bag-storage", "sqlite3", "--cmd-vel-stamped"],
        ["simulate", "--world", str(room), "--start", "0.6,0.6", "--goal", "3.4,2.4",
         "--out", str(folder / "sim"), "--bag", str(folder / "sim_bag")],
    ]  # fmt: skip
    for argv in runs:
        assert main(argv) == 0
    return folder


@pytest.fixture(scope="module")
def room(tmp_path_factory) -> Path:
    """The room of ``write_room_stl``: walls and a low box."""
    return write_room_stl(tmp_path_factory.mktemp("room") / "room.stl")


def test_a_written_bag_is_a_rosbag2_folder_with_its_topics_and_qos(written):
    for name, storage, cmd_vel in (
        ("plan_bag", "mcap", "geometry_msgs/msg/Twist"),
        ("stamped_bag", "sqlite3", "geometry_msgs/msg/TwistStamped"),
    ):
        bag = written / name
        suffix = {"mcap": ".mcap", "sqlite3": ".db3"}[storage]
        assert sorted(p.name for p in bag.iterdir()) == sorted(["metadata.yaml", f"{name}{suffix}"])
        info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        assert info["storage_identifier"] == storage and info["version"] == 8
        assert info["relative_file_paths"] == [f"{name}{suffix}"]
        _, connections = read_bag(bag)
        types = {topic: c.msgtype for topic, c in connections.items()}
        assert types == {"/map": GRID, "/plan": "nav_msgs/msg/Path", "/cmd_vel": cmd_vel}
        durability = {
            topic: [q.durability for q in c.ext.offered_qos_profiles]
            for topic, c in connections.items()
        }
        assert durability["/map"] == [QosDurability.TRANSIENT_LOCAL]
        assert durability["/plan"] == durability["/cmd_vel"] == [QosDurability.VOLATILE]
    _, connections = read_bag(written / "sim_bag")
    assert {topic: c.msgtype for topic, c in connections.items()} == {
        "/map": GRID, "/plan": "nav_msgs/msg/Path", "/cmd_vel": "geometry_msgs/msg/Twist",
        "/odom": "nav_msgs/msg/Odometry", "/tf": "tf2_msgs/msg/TFMessage",
    }  # fmt: skip


def test_the_plan_bag_holds_the_map_the_path_and_the_trajectory(written, depot):
    messages, _ = read_bag(written / "plan_bag")
    assert {topic: len(m) for topic, m in messages.items()} == {
        "/map": 1, "/plan": 1, "/cmd_vel": len(_table(written / "plan" / "trajectory.csv")["t"]),
    }  # fmt: skip
    (start, grid), (plan_time, plan) = messages["/map"][0], messages["/plan"][0]
    assert _stamp(grid.header) == _stamp(plan.header) == start == plan_time
    assert grid.header.frame_id == plan.header.frame_id == "map"
    values = np.asarray(grid.data).reshape(grid.info.height, grid.info.width).T
    expected = np.where(depot.cells == OCCUPIED, 100, np.where(depot.cells == UNKNOWN, -1, 0))
    np.testing.assert_array_equal(values, expected)
    assert (grid.info.origin.position.x, grid.info.origin.position.y) == depot.grid.origin
    # Read back as a world, the bag's map is the world it was planned in.
    again = load_world(written / "plan_bag")
    np.testing.assert_array_equal(again.cells, depot.cells)
    assert again.resolution == depot.resolution

    path = np.loadtxt(written / "plan" / "path.csv", delimiter=",", skiprows=1)
    poses = [pose.pose for pose in plan.poses]
    np.testing.assert_allclose(
        [(p.position.x, p.position.y) for p in poses], path, rtol=0, atol=1e-12
    )
    headings = np.arctan2(*np.diff(path, axis=0)[:, ::-1].T)
    np.testing.assert_allclose([_yaw(p.orientation) for p in poses[:-1]], headings, atol=1e-12)
    assert _yaw(poses[-1].orientation) == pytest.approx(headings[-1], abs=1e-12)
    assert all(_stamp(pose.header) == start for pose in plan.poses)

    trajectory = _table(written / "plan" / "trajectory.csv")
    stamps = np.array([stamp for stamp, _ in messages["/cmd_vel"]])
    assert stamps[0] == start and (np.diff(stamps) > 0).all()
    np.testing.assert_allclose(
        (stamps - start) / 1e9, trajectory["t"], rtol=0, atol=_as_written("t")
    )
    twists = [twist for _, twist in messages["/cmd_vel"]]
    np.testing.assert_allclose(
        [t.linear.x for t in twists], trajectory["v"], rtol=0, atol=_as_written("v")
    )
    np.testing.assert_allclose(
        [t.angular.z for t in twists], trajectory["omega"], rtol=0, atol=_as_written("omega")
    )
    assert max(trajectory["v"]) > 0.1 and all(t.linear.y == t.angular.x == 0 for t in twists)


def test_stamped_cmd_vel_carries_its_log_time_in_base_footprint(written):
    messages, _ = read_bag(written / "stamped_bag")
    trajectory = _table(written / "stamped" / "trajectory.csv")
    assert len(messages["/cmd_vel"]) == len(trajectory["t"])
    start = messages["/map"][0][0]
    for (stamp, twist), t, v in zip(
        messages["/cmd_vel"], trajectory["t"], trajectory["v"], strict=True
    ):
        assert _stamp(twist.header) == stamp and twist.header.frame_id == "base_footprint"
        assert (stamp - start) / 1e9 == pytest.approx(t, abs=_as_written("t"))
        assert twist.twist.linear.x == pytest.approx(v, abs=_as_written("v"))


def test_the_physics_run_is_odometry_and_tf_in_nav2_frames(written):
    messages, _ = read_bag(written / "sim_bag")
    executed = _table(written / "sim" / "executed.csv")
    odometry, transforms = messages["/odom"], messages["/tf"]
    assert len(odometry) == len(transforms) == len(executed["t"])
    start = messages["/map"][0][0]
    stamps = np.array([stamp for stamp, _ in odometry])
    assert (np.diff(stamps) > 0).all() and stamps[0] == start
    assert [stamp for stamp, _ in transforms] == stamps.tolist()
    np.testing.assert_allclose((stamps - start) / 1e9, executed["t"], rtol=0, atol=_as_written("t"))
    x0, y0, heading0 = executed["x"][0], executed["y"][0], executed["theta"][0]
    for k, ((stamp, odom), (_, tf)) in enumerate(zip(odometry, transforms, strict=True)):
        assert _stamp(odom.header) == stamp and odom.header.frame_id == "odom"
        assert odom.child_frame_id == "base_footprint"
        to_odom, to_base = tf.transforms
        assert (to_odom.header.frame_id, to_odom.child_frame_id) == ("map", "odom")
        assert (to_base.header.frame_id, to_base.child_frame_id) == ("odom", "base_footprint")
        assert _stamp(to_odom.header) == _stamp(to_base.header) == stamp
        # map -> odom is the start pose; composed with odom -> base_footprint, the pose run.
        a, b = to_odom.transform, to_base.transform
        assert (a.translation.x, a.translation.y, _yaw(a.rotation)) == pytest.approx(
            (x0, y0, heading0), abs=_as_written("x")
        )
        turn = _yaw(a.rotation)
        x = a.translation.x + math.cos(turn) * b.translation.x - math.sin(turn) * b.translation.y
        y = a.translation.y + math.sin(turn) * b.translation.x + math.cos(turn) * b.translation.y
        assert (x, y) == pytest.approx((executed["x"][k], executed["y"][k]), abs=_as_written("x"))
        heading = turn + _yaw(b.rotation)
        assert math.remainder(heading - executed["theta"][k], math.tau) == pytest.approx(
            0, abs=_as_written("theta")
        )
        pose = odom.pose.pose
        assert (pose.position.x, pose.position.y) == (b.translation.x, b.translation.y)
        assert odom.twist.twist.linear.x == pytest.approx(executed["v"][k], abs=_as_written("v"))
        assert odom.twist.twist.angular.z == pytest.approx(
            executed["omega"][k], abs=_as_written("omega")
        )
    first = odometry[0][1].pose.pose
    assert (first.position.x, first.position.y, _yaw(first.orientation)) == (0.0, 0.0, 0.0)


def test_a_mesh_worlds_map_holds_every_obstacle_and_no_place_the_robot_could_stand(
    written, room, turtlebot
):
    world = load_world(room)
    messages, _ = read_bag(written / "sim_bag")
    grid = messages["/map"][0][1]
    assert grid.info.resolution == pytest.approx(0.05, rel=1e-7)
    occupied = (np.asarray(grid.data).reshape(grid.info.height, grid.info.width) == 100).T
    origin = np.array([grid.info.origin.position.x, grid.info.origin.position.y])
    assert tuple(origin) == world.bounds[0]
    # Every obstacle the robot's body meets (its outline at mid-height) is in an occupied
    # cell: one of the (closed) cells its point lies in, on a cell edge or corner.
    height = (turtlebot.ground_clearance + turtlebot.height) / 2
    segments = world.outlines(height)
    fractions = np.linspace(0, 1, 21)[:, None, None]
    points = (segments[:, 0] + fractions * (segments[:, 1] - segments[:, 0])).reshape(-1, 2)
    # The grid stops short of a bound that is no whole number of cells (the lab's is
    # 9.1000004 m): outline points beyond its last cell cannot be in one.
    top = origin + np.array(occupied.shape) * 0.05
    points = points[(points <= top).all(axis=1)]
    assert len(points) > 0.9 * len(segments) * len(fractions)
    held = np.zeros(len(points), dtype=bool)
    for nudge in ((-1e-7, -1e-7), (-1e-7, 1e-7), (1e-7, -1e-7), (1e-7, 1e-7)):
        cells = np.floor((points + nudge - origin) / 0.05).astype(int)
        inside = (cells >= 0).all(axis=1) & (cells < occupied.shape).all(axis=1)
        held[inside] |= occupied[tuple(cells[inside].T)]
    assert held.all()
    # An occupied cell's centre is a place the robot's centre may not occupy.
    spec_centres = origin + (np.argwhere(occupied) + 0.5) * 0.05
    model = CollisionModel(world.geometry, turtlebot, 0.0, world.component_labels)
    assert not model.are_valid(spec_centres).any()
    # The walls (0.1 m of 4 m and 3 m) and the box (0.8 m x 1 m): about a quarter.
    assert 0.15 < occupied.mean() < 0.3


def test_an_existing_bag_is_kept_without_force_and_a_bag_inside_out_refused(tmp_path, capsys):
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "keep.txt").write_text("mine")
    (x0, y0), (x1, y1) = pixel_centre(10, 40), pixel_centre(20, 40)
    plan = ["plan", "--world", str(write_corridor_map(tmp_path)), f"--start={x0},{y0}",
            f"--goal={x1},{y1}", "--out", str(tmp_path / "plan")]  # fmt: skip
    for argv, message in (
        (["--bag", str(bag)], "folder .*bag already exists; choose another --bag or pass --force"),
        (["--bag", str(tmp_path / "plan" / "bag")], "lies inside --out"),
    ):
        assert main([*plan, *argv]) == 2
        error = capsys.readouterr().err
        assert re.search(message, error) and error.count("\n") == 1, error
    assert (bag / "keep.txt").read_text() == "mine" and not (tmp_path / "plan").exists()
    assert main([*plan, "--bag", str(bag), "--force"]) == 0
    assert sorted(p.name for p in bag.iterdir()) == ["bag.mcap", "metadata.yaml"]


def test_an_unset_orientation_counts_as_none(tmp_path):
    cells = np.array([0, 100, -1, 0, 0, 0], dtype=np.int8)  # 3 x 2, bottom row first
    unset = grid_message(ROS2, cells, 3, 2, origin=(1.5, -2.0), orientation=(0, 0, 0, 0))
    world = load_world(write_ros2(tmp_path / "unset", [("/map", GRID, unset)]))
    assert world.grid.origin == (1.5, -2.0) and world.cells.shape == (3, 2)
    assert world.cells[1, 0] == OCCUPIED and world.cells[2, 0] == UNKNOWN
    assert (world.cells[:, 1] == 0).all()
