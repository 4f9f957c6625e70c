"""Gazebo readiness, checked with Gazebo's own parser (libsdformat 12): the lab world, the
TurtleBot2 URDF and an exported case-2 world load with zero errors, and the export's
files and commands match the trajectory they come from.

libsdformat is reached through tests/export/sdformat/sdformat_report.cpp, compiled once per
session with g++ and pkg-config. Where the library is absent the parser tests are skipped
with the reason; under CI (CI=true, where .ci/run installs it) they fail instead.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from ompl import geometric as og
from scipy.spatial.transform import Rotation

from gridplan_ompl import GridplanInputError, JumpAStar, make_setup, time_parameterize
from gridplan_ompl.cli import main
from gridplan_ompl.export.gazebo import export_gazebo
from gridplan_ompl.resources import data_dir, default_robot_file, default_world_file
from gridplan_ompl.runs.queries import QuerySolver
from gridplan_ompl.runs.staging import staged_folder
from gridplan_ompl.world import load_world, occupancy_mesh, write_ace_lab
from gridplan_ompl.world.stl import read_stl

from ..support.maps import pixel_centre, write_corridor_map

REPORT_SOURCE = Path(__file__).parent / "sdformat" / "sdformat_report.cpp"
INSTALL_HINT = "apt-get install libsdformat-dev sdformat-sdf g++ pkg-config"

Report = Callable[[Path], dict]


def _unavailable(reason: str) -> None:
    if os.environ.get("CI") == "true":
        pytest.fail(f"{reason}; .ci/run should have installed it ({INSTALL_HINT})")
    pytest.skip(f"{reason} ({INSTALL_HINT})")


@pytest.fixture(scope="session")
def sdformat(tmp_path_factory) -> Report:
    """A function that loads a file with libsdformat and returns its JSON report."""
    if shutil.which("g++") is None or shutil.which("pkg-config") is None:
        _unavailable("g++ or pkg-config is not installed")
    flags = subprocess.run(
        ["pkg-config", "--cflags", "--libs", "sdformat12"], capture_output=True, text=True
    )
    if flags.returncode != 0:
        _unavailable("libsdformat 12 is not installed (pkg-config finds no sdformat12)")
    program = tmp_path_factory.mktemp("sdformat") / "sdformat_report"
    build = subprocess.run(
        ["g++", "-std=c++17", "-o", str(program), str(REPORT_SOURCE), *flags.stdout.split()],
        capture_output=True,
        text=True,
    )
    assert build.returncode == 0, build.stderr

    def report(path: Path) -> dict:
        run = subprocess.run([str(program), str(path)], capture_output=True, text=True, check=True)
        return json.loads(run.stdout)

    return report


def _meshes(model: dict) -> list[dict]:
    return [
        shape["geometry"]
        for link in model["links"]
        for shape in link["collisions"] + link["visuals"]
        if shape["geometry"]["type"] == "mesh"
    ]


def _resolved(mesh: dict) -> Path:
    """Where Gazebo finds a mesh: a relative URI resolves from the SDF file's folder."""
    return Path(mesh["file"]).parent / mesh["uri"]


def test_libsdformat_loads_the_lab_world_and_its_mesh_is_the_shipped_one(sdformat):
    report = sdformat(data_dir("lab_mesh") / "ace_lab.sdf")
    assert report["errors"] == []
    [world] = report["worlds"]
    assert world["name"] == "ace_lab"
    assert world["lights"] == ["sun"]
    models = {model["name"]: model for model in world["models"]}
    assert set(models) == {"ace_lab", "ground_plane"}
    lab = models["ace_lab"]
    assert lab["static"] is True
    meshes = _meshes(lab)
    assert len(meshes) == 2  # its collision and its visual
    for mesh in meshes:
        assert not Path(mesh["uri"]).is_absolute()
        assert _resolved(mesh).samefile(default_world_file())


def test_committed_lab_world_equals_a_fresh_build(tmp_path):
    _, fresh = write_ace_lab(tmp_path)
    assert (data_dir("lab_mesh") / "ace_lab.sdf").read_text() == fresh.read_text()


def _in_model_frame(link: dict) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, centre of mass, inertia about it) of a reported link, in the model frame."""
    # SDF poses turn about the fixed x, y and z axes in that order (extrinsic roll, pitch, yaw).
    rotation = Rotation.from_euler("xyz", link["pose"][3:]).as_matrix()
    centre = np.array(link["pose"][:3]) + rotation @ np.array(link["centre_of_mass"])
    return link["mass"], centre, rotation @ np.array(link["inertia"]) @ rotation.T


def test_libsdformat_loads_the_robot_with_the_planners_dimensions_and_mass(sdformat, turtlebot):
    report = sdformat(default_robot_file())
    assert report["errors"] == []
    assert report["worlds"] == []
    model = report["model"]
    assert model["name"] == "turtlebot2"
    # Fixed joints merge the body, plate stack and casters into the root link.
    links = {link["name"]: link for link in model["links"]}
    assert set(links) == {"base_footprint", "wheel_left_link", "wheel_right_link"}
    [body] = [
        c["geometry"]
        for c in links["base_footprint"]["collisions"]
        if "lump__base_link" in c["name"]
    ]
    assert body == {
        "type": "cylinder",
        "radius": pytest.approx(turtlebot.radius),
        "length": pytest.approx(turtlebot.height - turtlebot.ground_clearance),
    }
    for side, sign in (("left", 1), ("right", -1)):
        wheel = links[f"wheel_{side}_link"]
        assert wheel["pose"][1] == pytest.approx(sign * turtlebot.wheel_separation / 2)
        assert wheel["collisions"][0]["geometry"]["radius"] == pytest.approx(turtlebot.wheel_radius)
    joints = {joint["name"]: joint for joint in model["joints"]}
    assert set(joints) == set(turtlebot.wheel_joints)
    for joint in joints.values():
        # URDF continuous joints become revolute joints without limits.
        assert joint["type"] == "revolute" and joint["upper"] > 1e15 > -1e15 > joint["lower"]
        np.testing.assert_allclose(joint["axis"], [0, 1, 0], atol=1e-6)
        assert joint["max_velocity"] == pytest.approx(turtlebot.max_wheel_speed)

    # libsdformat's own lumping of the fixed links gives the mass properties we read.
    bodies = [_in_model_frame(link) for link in model["links"]]
    mass = sum(m for m, _, _ in bodies)
    centre = sum(m * c for m, c, _ in bodies) / mass
    inertia = sum(
        own + m * ((c - centre) @ (c - centre) * np.eye(3) - np.outer(c - centre, c - centre))
        for m, c, own in bodies
    )
    assert turtlebot.mass == pytest.approx(mass)
    np.testing.assert_allclose(turtlebot.centre_of_mass, centre, atol=1e-9)
    np.testing.assert_allclose(turtlebot.inertia, inertia, atol=1e-8)


@pytest.fixture(scope="module")
def case2_trajectory(turtlebot):
    ss = make_setup(scenario="case2")
    si = ss.getSpaceInformation()
    ss.setPlanner(JumpAStar(si, resolution=0.05))
    assert ss.solve(5.0)
    path = ss.getSolutionPath()
    og.PathSimplifier(si).simplifyMax(path)
    return time_parameterize(path, turtlebot, mode="smooth", si=si)


@pytest.fixture
def case2_csv(case2_trajectory, tmp_path) -> Path:
    path = tmp_path / "trajectory.csv"
    case2_trajectory.to_csv(path)
    return path


def test_exported_case2_world_parses_and_spawns_the_robot_at_the_start(
    sdformat, case2_trajectory, case2_csv, tmp_path, turtlebot
):
    export = export_gazebo(case2_csv, tmp_path / "gazebo")
    report = sdformat(export.world)
    assert report["errors"] == []
    [world] = report["worlds"]
    models = {model["name"]: model for model in world["models"]}
    assert set(models) == {"ace_lab", "turtlebot2", "ground_plane"}
    for mesh in _meshes(models["ace_lab"]):
        assert _resolved(mesh).samefile(export.mesh)
    assert export.mesh.read_bytes() == default_world_file().read_bytes()
    assert export.robot.read_bytes() == default_robot_file().read_bytes()

    robot = models["turtlebot2"]
    start = case2_trajectory.at(0.0)
    # The pose as trajectory.csv wrote it: to 0.1 mm and 1e-4 rad.
    assert robot["pose"] == pytest.approx([start.x, start.y, 0, 0, 0, start.theta], abs=5e-5)
    assert {link["name"] for link in robot["links"]} >= {"wheel_left_link", "wheel_right_link"}
    [drive] = ET.parse(export.world).getroot().iter("plugin")
    assert float(drive.findtext("wheel_separation")) == turtlebot.wheel_separation
    assert float(drive.findtext("wheel_radius")) == turtlebot.wheel_radius
    assert (drive.findtext("left_joint"), drive.findtext("right_joint")) == turtlebot.wheel_joints


def test_replayed_commands_drive_the_robot_along_the_trajectory(
    case2_trajectory, case2_csv, tmp_path, turtlebot
):
    export = export_gazebo(case2_csv, tmp_path / "gazebo")
    rows = [line for line in export.commands.read_text().splitlines() if line[0] != "#"]
    values = np.loadtxt(rows[1:], delimiter=",", ndmin=2)
    commands = dict(zip(rows[0].split(","), values.T, strict=True))
    t = commands["t"]
    assert t[0] == 0 and t[-1] == pytest.approx(case2_trajectory.duration)
    np.testing.assert_allclose(values[-1, 1:], 0, atol=1e-9)  # at rest at the goal
    # The wheel and body commands are one motion (differential-drive kinematics), each
    # written to its own precision: wheel speeds to 1e-3 rad/s, v and omega to 1e-4.
    r, b = turtlebot.wheel_radius, turtlebot.wheel_separation
    np.testing.assert_allclose(
        r * (commands["wheel_left"] + commands["wheel_right"]) / 2, commands["v"],
        atol=r * 5e-4 + 5e-5 + 1e-12,
    )  # fmt: skip
    np.testing.assert_allclose(
        r * (commands["wheel_right"] - commands["wheel_left"]) / b, commands["omega"],
        atol=2 * r * 5e-4 / b + 5e-5 + 1e-12,
    )  # fmt: skip
    # Holding each command until the next row, a unicycle from the spawn pose follows the
    # trajectory and ends at its goal.
    dt, v, omega = np.diff(t), commands["v"][:-1], commands["omega"][:-1]
    start = case2_trajectory.at(0.0)
    theta = start.theta + np.concatenate([[0.0], np.cumsum(omega * dt)])
    heading = theta[:-1] + omega * dt / 2  # mean heading over each step
    x = start.x + np.concatenate([[0.0], np.cumsum(v * dt * np.cos(heading))])
    y = start.y + np.concatenate([[0.0], np.cumsum(v * dt * np.sin(heading))])
    planned = case2_trajectory.sample(0.01)  # the times Trajectory.to_csv wrote, to 1 us
    np.testing.assert_allclose(planned.t, t, rtol=0, atol=5e-7)
    assert np.hypot(x - planned.x, y - planned.y).max() < 0.02
    assert np.hypot(x[-1] - planned.x[-1], y[-1] - planned.y[-1]) < 0.02


def test_bad_input_is_refused_and_nothing_is_written(case2_csv, tmp_path):
    out = tmp_path / "gazebo"
    text = case2_csv.read_text()
    cases = {
        "missing.csv": (None, "not found"),
        "other_wheels.csv": (
            text.replace("# wheel_radius,0.035", "# wheel_radius,0.05"),
            "planned for wheel_radius 0.05 m",
        ),
        "no_header.csv": (
            text.replace("# wheel_separation,0.23\n", ""),
            "lacks the '# wheel_separation",
        ),
        "no_theta.csv": (text.replace(",theta,", ",heading,"), "lacks the column.*theta"),
        "garbage.csv": (text + "1,2,x\n", "not 10 numbers"),
        "backwards.csv": (text + text.splitlines()[-1] + "\n", "start at 0 and increase"),
    }
    for name, (content, message) in cases.items():
        path = tmp_path / name
        if content is not None:
            path.write_text(content)
        with pytest.raises(GridplanInputError, match=message):
            export_gazebo(path, out)
        assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [case2_csv.name, *(n for n in cases if n != "missing.csv")]
    )


def test_an_existing_folder_is_replaced_only_with_force(case2_csv, tmp_path):
    out = tmp_path / "gazebo"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    with pytest.raises(GridplanInputError, match=r"already exists.*--force"):
        export_gazebo(case2_csv, out)
    assert (out / "keep.txt").read_text() == "mine"
    export = export_gazebo(case2_csv, out, force=True)
    assert sorted(p.name for p in out.iterdir()) == sorted(
        p.name for p in (export.world, export.commands, export.robot, export.mesh)
    )
    assert export.world_name == "ace_lab" and export.walls is None


def test_a_failure_while_writing_leaves_no_partial_folder(tmp_path):
    destination = tmp_path / "out"
    with pytest.raises(RuntimeError), staged_folder(destination, False, "") as staging:
        (staging / "half.txt").write_text("half")
        raise RuntimeError("stopped")
    assert list(tmp_path.iterdir()) == []


def test_cli_exports_and_reports_bad_input_in_one_line(case2_csv, tmp_path, capsys):
    out = tmp_path / "gazebo"
    assert main(["export-gazebo", "--trajectory", str(case2_csv), "--out", str(out)]) == 0
    assert str(out / "world.sdf") in capsys.readouterr().out
    assert (out / "world.sdf").is_file() and (out / "commands.csv").is_file()
    status = main(
        ["export-gazebo", "--trajectory", str(tmp_path / "nope.csv"), "--out", str(tmp_path / "x")]
    )
    error = capsys.readouterr().err
    assert status == 2
    assert error.count("\n") == 1 and "not found" in error and "Traceback" not in error
    assert not (tmp_path / "x").exists()


@pytest.fixture(scope="module")
def corridor_export(tmp_path_factory, turtlebot):
    """A trajectory across the corridor map and the map's world file."""
    folder = tmp_path_factory.mktemp("corridor")
    world_file = write_corridor_map(folder)
    world = load_world(world_file)
    start, goal = pixel_centre(10, 40), pixel_centre(70, 40)
    solver = QuerySolver(world, turtlebot, "JumpAStar", world.resolution, 5.0)
    result = solver.solve(start, goal)
    assert result.solved
    trajectory = time_parameterize(solver.simplified(result.path), turtlebot, si=solver.si)
    trajectory.to_csv(folder / "trajectory.csv")
    return world, folder / "trajectory.csv", trajectory


def test_an_occupancy_map_exports_as_walls_that_libsdformat_loads(
    sdformat, corridor_export, tmp_path, turtlebot
):
    world, csv, trajectory = corridor_export
    export = export_gazebo(csv, tmp_path / "gazebo", world=world, wall_height=1.5)
    assert (export.world_name, export.walls) == ("corridor", 1.5)
    report = sdformat(export.world)
    assert report["errors"] == []
    [gazebo] = report["worlds"]
    assert gazebo["name"] == "corridor"
    models = {model["name"]: model for model in gazebo["models"]}
    assert set(models) == {"corridor", "turtlebot2", "ground_plane"}
    assert models["corridor"]["static"] is True
    for mesh in _meshes(models["corridor"]):
        assert _resolved(mesh).samefile(export.mesh)
    # The walls are the blocked cells as boxes of the stated height, and nothing else.
    walls, boxes = read_stl(export.mesh), occupancy_mesh(world, 1.5)
    np.testing.assert_allclose(
        np.sort(walls.vertices[walls.faces].reshape(-1, 9), axis=0),
        np.sort(np.asarray(boxes.vertices)[np.asarray(boxes.faces)].reshape(-1, 9), axis=0),
        atol=1e-6,
    )
    start = trajectory.at(0.0)
    expected = [start.x, start.y, 0, 0, 0, start.theta]
    assert models["turtlebot2"]["pose"] == pytest.approx(expected, abs=5e-5)


def test_a_mesh_world_in_another_format_exports_as_stl(sdformat, corridor_export, tmp_path):
    world, csv, _ = corridor_export
    obj = tmp_path / "hall" / "world.obj"  # a generic stem: the world is named after its folder
    obj.parent.mkdir()
    occupancy_mesh(world).export(obj)
    mesh_world = load_world(obj)
    export = export_gazebo(csv, tmp_path / "gazebo", world=mesh_world)
    assert export.mesh.name == "hall.stl" and export.walls is None
    assert sdformat(export.world)["errors"] == []
    exported = read_stl(export.mesh)
    assert exported.faces.shape == np.asarray(mesh_world.mesh.faces).shape
    np.testing.assert_allclose(
        np.sort(exported.vertices, axis=0), np.sort(np.asarray(mesh_world.mesh.vertices), axis=0)
    )


def test_a_trajectory_from_another_world_is_refused(case2_csv, corridor_export, tmp_path, capsys):
    world, corridor_csv, _ = corridor_export
    with pytest.raises(GridplanInputError, match=r"leaves the floor of world 'corridor'"):
        export_gazebo(case2_csv, tmp_path / "gazebo", world=world)
    out = tmp_path / "lab"
    status = main(["export-gazebo", "--trajectory", str(corridor_csv), "--out", str(out)])
    error = capsys.readouterr().err
    assert status == 2 and "leaves the floor of world 'ace_lab'" in error
    assert error.count("\n") == 1 and not out.exists()
