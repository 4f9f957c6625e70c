"""The MuJoCo model against independent references: the robot's mass properties as
yourdfpy reads them, rolling kinematics, a reference integrator, FCL's verdicts on the lab,
and the convexity rule; and the bad input the simulation refuses."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest
import trimesh

from gridplan_ompl import GridplanInputError, MeshWorld, load_robot, time_parameterize
from gridplan_ompl.simulation import build_model, convex_solids, simulate_trajectory
from gridplan_ompl.simulation.physics import TIMESTEP

# MuJoCo and FCL must agree on every probe farther than this from an obstacle's surface.
SURFACE_BAND = 0.005


@pytest.fixture(scope="module")
def lab_scene(lab_world, turtlebot):
    return build_model(lab_world, turtlebot)


def _mujoco_distance(scene, data, x: float, y: float) -> float:
    """Signed distance (m) from the robot's collision cylinder standing at (x, y) to the
    nearest obstacle geom in the MuJoCo model (negative: overlap), capped at 0.1 m."""
    scene.place(data, x, y, 0.0)
    solids = np.flatnonzero(scene.solid_geoms)
    return min(
        mujoco.mj_geomDistance(scene.model, data, scene.cylinder_geom, int(g), 0.1, None)
        for g in solids
    )


def test_mujoco_reads_the_urdf_with_the_planners_mass_and_wheels(lab_scene, turtlebot):
    model = lab_scene.model
    data = mujoco.MjData(model)
    lab_scene.place(data, 0.0, 0.0, 0.0)
    root = lab_scene.root_body
    assert model.body_subtreemass[root] == pytest.approx(turtlebot.mass, rel=1e-9)
    np.testing.assert_allclose(data.subtree_com[root], turtlebot.centre_of_mass, atol=1e-9)
    # The inertia about the centre of mass, summed from MuJoCo's bodies (parallel axes).
    inertia = np.zeros((3, 3))
    for body in range(1, model.nbody):
        rotation = data.ximat[body].reshape(3, 3)
        offset = data.xipos[body] - data.subtree_com[root]
        mass = model.body_mass[body]
        inertia += rotation @ np.diag(model.body_inertia[body]) @ rotation.T
        inertia += mass * (offset @ offset * np.eye(3) - np.outer(offset, offset))
    np.testing.assert_allclose(inertia, turtlebot.inertia, atol=1e-7)
    left, right = (model.joint(name) for name in turtlebot.wheel_joints)
    wheel_centres = data.xpos[[left.bodyid[0], right.bodyid[0]]]
    assert wheel_centres[0, 1] - wheel_centres[1, 1] == pytest.approx(turtlebot.wheel_separation)
    cylinder = lab_scene.cylinder_geom
    assert model.geom_size[cylinder, 0] == pytest.approx(turtlebot.radius)
    bottom = data.geom_xpos[cylinder, 2] - model.geom_size[cylinder, 1]
    assert bottom == pytest.approx(turtlebot.ground_clearance)


def test_every_lab_solid_is_one_convex_geom(lab_world, lab_scene):
    solids = convex_solids(lab_world)
    assert len(solids) == lab_world.component_labels.max() + 1
    assert sum(len(solid.faces) for solid in solids) == len(lab_world.mesh.faces)
    assert int(lab_scene.solid_geoms.sum()) == len(solids)


def test_a_non_convex_solid_is_refused_with_its_place():
    ring = MeshWorld(trimesh.creation.annulus(r_min=0.5, r_max=1.0, height=0.5), name="ring")
    with pytest.raises(GridplanInputError, match=r"solid 0 .* not convex .*75\.0000%"):
        convex_solids(ring)


def _drive(scene, commands: list[tuple[float, float, float]], integrator=None, timestep=None):
    """Run (duration, left, right) wheel speed commands from rest at the origin; returns
    the final root pose and the left wheel's turned angle."""
    model = scene.model
    if integrator is not None:
        model.opt.integrator, model.opt.timestep = integrator, timestep
    data = mujoco.MjData(model)
    scene.place(data, 2.0, 6.0, 0.0)
    left_dof = model.joint(scene.robot.wheel_joints[0]).dofadr[0]
    turned = 0.0
    for duration, left, right in commands:
        for _ in range(round(duration / model.opt.timestep)):
            data.ctrl[list(scene.wheel_actuators)] = [left, right]
            mujoco.mj_step(model, data)
            turned += data.qvel[left_dof] * model.opt.timestep
    return data.xpos[scene.root_body].copy(), data.xquat[scene.root_body].copy(), turned


def _ramp(robot, seconds: float, step: float = 0.01) -> list[tuple[float, float, float]]:
    """Both wheels from rest to their speed limit at the acceleration limit, then held."""
    commands = []
    for k in range(round(seconds / step)):
        speed = min(robot.max_wheel_acceleration * (k + 0.5) * step, robot.max_wheel_speed)
        commands.append((step, speed, speed))
    return commands


def test_a_full_acceleration_start_rolls_without_slip(lab_world, turtlebot):
    scene = build_model(lab_world, turtlebot)
    position, _, turned = _drive(scene, _ramp(turtlebot, 1.0))
    rolled = turned * turtlebot.wheel_radius
    # The tyres sink about 0.3 mm into the floor, which shortens the rolling radius by 1 %.
    assert (position[0] - 2.0) / rolled == pytest.approx(0.995, abs=0.006)
    assert abs(position[1] - 6.0) < 1e-4


def test_the_simulation_step_agrees_with_a_fine_reference_integrator(lab_world, turtlebot):
    """RK4 at a tenth of the step is the reference for the chosen step and integrator."""
    commands = [*_ramp(turtlebot, 0.8), (0.5, -5.0, 5.0), (0.3, 15.0, 10.0)]
    chosen, _, _ = _drive(build_model(lab_world, turtlebot), commands)
    fine = build_model(lab_world, turtlebot)
    reference, _, _ = _drive(fine, commands, mujoco.mjtIntegrator.mjINT_RK4, TIMESTEP / 10)
    assert np.linalg.norm(chosen[:2] - reference[:2]) < 0.003


def test_an_in_place_turn_turns_at_the_kinematic_rate(lab_world, turtlebot):
    scene = build_model(lab_world, turtlebot)
    speed = 3.0
    _, quaternion, _ = _drive(scene, [(1.0, -speed, speed)])
    heading = 2 * np.arctan2(quaternion[3], quaternion[0])
    # The servo takes about 30 ms to reach the speed (time constant 10 ms).
    expected = 2 * speed * turtlebot.wheel_radius / turtlebot.wheel_separation * (1.0 - 0.01)
    assert heading == pytest.approx(expected, rel=0.02)


def test_mujoco_and_fcl_agree_on_a_grid_of_probes_across_the_lab(lab_scene, lab_model, lab_world):
    data = mujoco.MjData(lab_scene.model)
    (x0, y0), (x1, y1) = lab_world.bounds
    xs = np.arange(x0 + 0.037, x1, 0.1)
    ys = np.arange(y0 + 0.041, y1, 0.1)
    counts = {"free": 0, "blocked": 0, "band": 0}
    disagreements = []
    for x in xs:
        for y in ys:
            distance = _mujoco_distance(lab_scene, data, x, y)
            if abs(distance) < SURFACE_BAND:
                counts["band"] += 1
                continue
            free = distance > 0
            counts["free" if free else "blocked"] += 1
            if free != lab_model.is_valid(x, y):
                disagreements.append((round(x, 3), round(y, 3), distance))
    assert disagreements == []
    assert counts["free"] > 5000 and counts["blocked"] > 3000, counts
    assert counts["band"] < 0.02 * sum(counts.values()), counts


@pytest.mark.parametrize(
    "where, point",
    [
        ("between the island bench and the hexagonal table", (3.4, 3.55)),
        ("under the table top, between two of its legs", (6.5, 5.0)),
    ],
)
def test_points_between_tables_are_free_in_mujoco_as_in_fcl(
    lab_scene, lab_model, lab_world, where, point
):
    data = mujoco.MjData(lab_scene.model)
    assert lab_model.is_valid(*point), where
    assert _mujoco_distance(lab_scene, data, *point) > 0.05, where
    # Were the lab one mesh geom, MuJoCo would collide its hull, which covers the point.
    hull = lab_world.mesh.convex_hull
    centre = np.array([*point, 0.2])
    offsets = np.einsum("fd,fd->f", hull.face_normals, centre - hull.vertices[hull.faces[:, 0]])
    assert (offsets < 0).all(), where


def _trajectory(robot, points):
    return time_parameterize(np.array(points, dtype=float), robot, mode="exact")


def test_a_drive_into_a_bench_is_recorded_as_contact_where_it_hits(lab_world, turtlebot):
    # Straight at the bench along the west wall (x from 0.16 to 0.91 m, y 1.2 to 7.6 m).
    result = simulate_trajectory(
        _trajectory(turtlebot, [(2.0, 6.0), (0.5, 6.0)]), lab_world, turtlebot
    )
    assert result.contacts
    first = result.contacts[0]
    assert first.robot_part == "base_link"
    assert first.obstacle == f"solid{lab_world.component_labels[_face_of_bench(lab_world)]}"
    assert first.position[0] == pytest.approx(0.91, abs=0.005)
    assert first.position[1] == pytest.approx(6.0, abs=0.05)
    assert result.executed.x.min() > 0.91 + turtlebot.radius - 0.01
    assert result.deviation.final_position > 0.3


def _face_of_bench(world) -> int:
    centres = world.mesh.triangles_center
    return int(np.argmin(np.hypot(centres[:, 0] - 0.91, centres[:, 1] - 6.0)))


def test_recorded_speeds_are_the_derivatives_of_the_recorded_poses(lab_world, turtlebot):
    # Free of the lab by 0.5 m or more.
    trajectory = _trajectory(turtlebot, [(2.0, 6.5), (5.0, 6.5), (5.0, 7.5)])
    result = simulate_trajectory(trajectory, lab_world, turtlebot)
    assert result.contacts == []
    executed = result.executed
    dt = np.diff(executed.t)
    along = (
        np.diff(executed.x) * np.cos(executed.theta[:-1])
        + np.diff(executed.y) * np.sin(executed.theta[:-1])
    ) / dt
    middle = (executed.v[1:] + executed.v[:-1]) / 2
    assert np.abs(along - middle).max() < 0.01
    turning = np.diff(executed.theta) / dt
    assert np.abs(turning - (executed.omega[1:] + executed.omega[:-1]) / 2).max() < 0.05
    assert np.abs(executed.omega).max() > 1.0  # the corner is turned in place


def test_bad_input_is_refused(lab_world, turtlebot, tmp_path):
    inside = _trajectory(turtlebot, [(2.0, 6.5), (3.0, 6.5)])
    with pytest.raises(GridplanInputError, match="unknown controller 'pid'"):
        simulate_trajectory(inside, lab_world, turtlebot, "pid")
    leaving = _trajectory(turtlebot, [(13.0, 1.2), (15.5, 1.2)])
    with pytest.raises(
        GridplanInputError, match=r"leaves world 'ace_lab' at t = .* x in \[0, 14\.5\]"
    ):
        simulate_trajectory(leaving, lab_world, turtlebot)

    urdf = ET.parse(turtlebot.source)
    for link in ("wheel_left_link", "wheel_right_link"):
        urdf.find(f"link[@name='{link}']/collision/geometry/cylinder").set("radius", "0.05")
    other_wheels = tmp_path / "big_wheels.urdf"
    urdf.write(other_wheels)
    with pytest.raises(GridplanInputError, match=r"planned for wheel_radius 0\.035 m, but robot"):
        simulate_trajectory(inside, lab_world, load_robot(other_wheels))

    massless = ET.parse(turtlebot.source)
    for link in massless.getroot().iter("link"):
        for inertial in link.findall("inertial"):
            link.remove(inertial)
    massless_file = tmp_path / "massless.urdf"
    massless.write(massless_file)
    with pytest.raises(GridplanInputError, match="no <inertial> on any link"):
        simulate_trajectory(inside, lab_world, load_robot(massless_file))
