"""Gazebo export of a trajectory: a world with the world the trajectory was planned in (the
lab by default) and the robot at the trajectory's start, and the trajectory's timed
velocity commands as a CSV table.

The folder written holds ``world.sdf``, the world's obstacles as a mesh file, a copy of
the robot's URDF file, and ``commands.csv``. A mesh world's obstacles are its mesh (an STL
file copied as it is, any other format written as STL); an occupancy map's are its
blocked cells extruded into boxes from the floor to a stated height (``occupancy_mesh``),
written as STL. Either is one static model named after the world. The world includes the
URDF by its absolute path (libsdformat resolves an include's relative URI from the
working directory, not from the world's folder) and gives the robot Gazebo's DiffDrive
system, which takes body velocity commands as Twist messages on
``/model/<robot name>/cmd_vel``.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..checks import positive_number
from ..errors import GridplanInputError
from ..resources import default_robot_file
from ..robot import Robot, load_robot
from ..runs.staging import staged_folder
from ..trajectory.samples import write_columns
from ..world import (
    MeshWorld,
    OccupancyWorld,
    World,
    first_off_floor,
    floor_text,
    load_world,
    occupancy_mesh,
)
from ..world.occupancy import EXTRUSION_HEIGHT
from ..world.sdf import included_model, plugin, sdf_world, static_mesh_model

WORLD_FILE = "world.sdf"
COMMANDS_FILE = "commands.csv"
# Trajectory.to_csv's columns that the export reads, and the columns of commands.csv.
POSE_COLUMNS = ("x", "y", "theta")
COMMAND_COLUMNS = ("t", "v", "omega", "wheel_left", "wheel_right")
# The header lines of Trajectory.to_csv that must match the robot the world spawns.
DRIVE_FIELDS = ("wheel_radius", "wheel_separation")
# The DiffDrive system under its Gazebo Fortress (libsdformat 12) names.
DIFF_DRIVE = ("ignition-gazebo-diff-drive-system", "ignition::gazebo::systems::DiffDrive")


@dataclass(frozen=True)
class TrajectoryTable:
    """A trajectory CSV file as Trajectory.to_csv writes it: the ``# name,value`` header
    lines and one array per column."""

    path: Path
    header: dict[str, float]
    columns: dict[str, np.ndarray]


@dataclass(frozen=True)
class GazeboExport:
    """The files of one export, and how the world's obstacles became ``mesh``: ``walls``
    is the extrusion height of an occupancy map's blocked cells (None for a mesh world)."""

    folder: Path
    world: Path
    commands: Path
    robot: Path
    mesh: Path
    world_name: str
    walls: float | None


def export_gazebo(
    trajectory_csv: str | Path,
    out: str | Path,
    robot_file: str | Path | None = None,
    force: bool = False,
    world: World | None = None,
    wall_height: float = EXTRUSION_HEIGHT,
) -> GazeboExport:
    """Write the Gazebo world and the velocity commands of ``trajectory_csv`` (a file of
    Trajectory.to_csv) into the folder ``out``, all or nothing. ``world`` is the world
    the trajectory was planned in (default: the shipped lab; an occupancy map's blocked
    cells become walls ``wall_height`` m high) and ``robot_file`` the URDF it was planned
    for (default: the shipped TurtleBot2); an existing ``out`` is replaced only with
    ``force``. A trajectory that leaves the world's floor is refused."""
    robot_file = Path(robot_file) if robot_file is not None else default_robot_file()
    robot = load_robot(robot_file)
    world = world if world is not None else load_world()
    table = read_trajectory_csv(trajectory_csv)
    _check_same_drive(table, robot)
    _check_on_floor(table, world)
    walls = (
        positive_number(wall_height, "wall height (m)")
        if isinstance(world, OccupancyWorld)
        else None
    )
    out = Path(out)
    robot_copy, mesh_file = robot_file.name, _mesh_file_name(world)
    with staged_folder(out, force, "choose another --out or pass --force") as staging:
        shutil.copyfile(robot_file, staging / robot_copy)
        _write_world_mesh(world, walls, staging / mesh_file)
        sdf = gazebo_world(table, robot, str(out.resolve() / robot_copy), mesh_file, world.name)
        (staging / WORLD_FILE).write_text(sdf)
        _write_commands(table, robot, staging / COMMANDS_FILE)
    return GazeboExport(
        folder=out,
        world=out / WORLD_FILE,
        commands=out / COMMANDS_FILE,
        robot=out / robot_copy,
        mesh=out / mesh_file,
        world_name=world.name,
        walls=walls,
    )


def _mesh_file_name(world: World) -> str:
    """An STL world file keeps its name; any other world is written as ``<name>.stl``."""
    source = world.source
    if isinstance(world, MeshWorld) and source is not None and source.suffix.lower() == ".stl":
        return source.name
    return f"{world.name}.stl"


def _write_world_mesh(world: World, walls: float | None, path: Path) -> None:
    """The world's obstacles as the mesh file ``path``: an STL world file copied, any other
    mesh written as STL, an occupancy map's blocked cells extruded ``walls`` m high."""
    if isinstance(world, OccupancyWorld):
        assert walls is not None
        occupancy_mesh(world, walls).export(path, file_type="stl")
    elif not isinstance(world, MeshWorld):
        raise GridplanInputError(
            f"world {world.name!r} is neither a mesh nor an occupancy map: it has no "
            "obstacles to export"
        )
    elif world.source is not None and path.name == world.source.name:
        shutil.copyfile(world.source, path)
    else:
        world.mesh.export(path, file_type="stl")


def _check_on_floor(table: TrajectoryTable, world: World) -> None:
    """A trajectory planned in another world would put the robot off this one's floor."""
    x, y = table.columns["x"], table.columns["y"]
    k = first_off_floor(world, x, y)
    if k is not None:
        raise GridplanInputError(
            f"trajectory file {table.path} leaves the floor of world {world.name!r} "
            f"({floor_text(world)}) at t = {table.columns['t'][k]:g} s, ({x[k]:g}, {y[k]:g}); "
            "pass the world it was planned in with --world"
        )


def gazebo_world(
    table: TrajectoryTable, robot: Robot, robot_uri: str, mesh_uri: str, world_name: str
) -> str:
    """SDF text of the world ``world_name`` (its obstacles the mesh at ``mesh_uri``) with
    the robot (URDF at ``robot_uri``) standing at the trajectory's first pose and driven by
    Gazebo's DiffDrive system."""
    x, y, theta = (float(table.columns[name][0]) for name in POSE_COLUMNS)
    left, right = robot.wheel_joints
    drive = plugin(
        *DIFF_DRIVE,
        {
            "left_joint": left,
            "right_joint": right,
            "wheel_separation": robot.wheel_separation,
            "wheel_radius": robot.wheel_radius,
        },
    )
    models = [
        static_mesh_model(world_name, mesh_uri),
        included_model(robot_uri, robot.name, (x, y, 0.0, 0.0, 0.0, theta), [drive]),
    ]
    return sdf_world(world_name, models, "gridplan export-gazebo")


def read_trajectory_csv(path: str | Path) -> TrajectoryTable:
    """Read a file written by Trajectory.to_csv, checking that it has the columns the
    export needs, finite numbers and times that start at 0 and increase."""
    path = Path(path)

    def fail(problem: str) -> GridplanInputError:
        return GridplanInputError(f"trajectory file {path}: {problem}")

    if not path.is_file():
        raise GridplanInputError(
            f"trajectory file {path} not found; write one with Trajectory.to_csv(path)"
        )
    try:
        lines = path.read_text().splitlines()
    except (OSError, UnicodeDecodeError) as err:
        raise fail(f"cannot be read ({err})") from None
    comments = [line[1:].strip() for line in lines if line.startswith("#")]
    rows = [line for line in lines if line.strip() and not line.startswith("#")]
    header = {}
    for comment in comments:
        name, _, text = comment.partition(",")
        try:
            header[name] = float(text)
        except ValueError:
            raise fail(f"header line '# {comment}' is not 'name,number'") from None
    if not rows:
        raise fail("has no column names; write it with Trajectory.to_csv(path)")
    names = rows[0].split(",")
    missing = [name for name in (*COMMAND_COLUMNS, *POSE_COLUMNS) if name not in names]
    if missing:
        raise fail(f"lacks the column(s) {', '.join(missing)}; write it with Trajectory.to_csv")
    try:
        values = np.loadtxt(rows[1:], delimiter=",", ndmin=2)
    except ValueError as err:
        raise fail(f"has a row that is not {len(names)} numbers ({err})") from None
    if values.shape[0] == 0:
        raise fail("has no samples")
    if values.shape[1] != len(names):
        raise fail(f"has rows of {values.shape[1]} numbers under {len(names)} column names")
    if not np.isfinite(values).all():
        raise fail("holds a number that is not finite")
    columns = {name: values[:, i] for i, name in enumerate(names)}
    t = columns["t"]
    if t[0] != 0 or np.any(np.diff(t) <= 0):
        raise fail("times (column t) must start at 0 and increase from row to row")
    return TrajectoryTable(path=path, header=header, columns=columns)


def _check_same_drive(table: TrajectoryTable, robot: Robot) -> None:
    """The wheel speeds in the table are only right for a robot with the same wheels."""
    for name in DRIVE_FIELDS:
        if name not in table.header:
            raise GridplanInputError(
                f"trajectory file {table.path} lacks the '# {name},...' line that "
                "Trajectory.to_csv writes"
            )
        planned, here = table.header[name], getattr(robot, name)
        if not math.isclose(planned, here, rel_tol=1e-9):
            raise GridplanInputError(
                f"trajectory file {table.path} was planned for {name} {planned:g} m, but "
                f"robot file {robot.source} has {here:g} m; pass the robot file it was "
                "planned with"
            )


def _write_commands(table: TrajectoryTable, robot: Robot, path: Path) -> None:
    with path.open("w") as out:
        out.write(
            f"# Velocity commands of {table.path.name}: each row holds from its t (s) until "
            "the next row's.\n"
            "# v (m/s) and omega (rad/s): the body's forward and yaw speeds, Gazebo Twist "
            f"linear.x and angular.z on /model/{robot.name}/cmd_vel.\n"
            f"# wheel_left, wheel_right (rad/s): joint speeds of {' and '.join(robot.wheel_joints)}"
            " (positive drives forward).\n"
        )
        write_columns(out, COMMAND_COLUMNS, table.columns)
