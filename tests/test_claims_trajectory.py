"""The trajectory stage's claims against references computed here from the sampled pose.

- ``Trajectory.check()`` reports the peak of each limited quantity: recomputed from
  finite differences of x, y and theta alone (never from the trajectory's own speed
  and acceleration fields), and the fields themselves match those differences.
- Time-optimality: at almost every instant some limit is within a few percent of its
  bound (a parameterisation that aims lower, or wastes time anywhere, fails), and a
  rest-to-rest line or turn takes no longer than the analytic bang-bang optimum allows.
- The figure, the exports, the input messages and the corner blends do what their
  docstrings say (tests that mutation testing asked for).
"""

from __future__ import annotations

import dataclasses
import json
import math
import types

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ompl import base as ob
from ompl import geometric as og

from gridplan_ompl import (
    GridplanInputError,
    JumpAStar,
    Robot,
    Trajectory,
    load_robot,
    make_setup,
    time_parameterize,
)
from gridplan_ompl.trajectory.geometry import CHECK_SPACING, Blend

from .spaces import disc_si, free_si

# Sampling step of the finite differences; check() samples 1 ms apart too.
STEP = 1e-3
# A limit is active when the quantity is within 5% of its bound ...
ACTIVE = 0.95
# ... and some limit must be active at this share of the samples at least. TOPP-RA holds
# path acceleration constant between gridpoints, so near each switch from accelerating to
# braking (a few ms per corner) no limit is quite reached.
ALMOST_EVERY = 0.93

CORNERS = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [4.0, 2.5], [3.0, 4.0], [0.5, 3.0]])


def spiral(turning: int) -> np.ndarray:
    """Two laps of a 12-gon of radius 0.3 m, counter-clockwise (+1) or clockwise (-1): in
    smooth mode, blends all the way, with one wheel always faster than the other."""
    angles = turning * np.linspace(0.0, 4 * math.pi, 25)
    return 0.3 * np.column_stack((np.cos(angles), np.sin(angles)))


def pose_derivatives(trajectory: Trajectory, robot: Robot) -> dict[str, np.ndarray]:
    """Speeds and wheel accelerations by central differences of the sampled pose alone."""
    samples = trajectory.sample(STEP)
    t = samples.t
    vx, vy = np.gradient(samples.x, t), np.gradient(samples.y, t)
    v = vx * np.cos(samples.theta) + vy * np.sin(samples.theta)
    omega = np.gradient(samples.theta, t)
    half = robot.wheel_separation / 2
    left = (v - half * omega) / robot.wheel_radius
    right = (v + half * omega) / robot.wheel_radius
    return {
        "v": v,
        "omega": omega,
        "wheel_left": left,
        "wheel_right": right,
        "wheel_left_acceleration": np.gradient(left, t),
        "wheel_right_acceleration": np.gradient(right, t),
    }


def limit_ratios(derivatives: dict[str, np.ndarray], robot: Robot) -> dict[str, np.ndarray]:
    """Each limited quantity over its bound, per sample, keyed like check()."""
    d = derivatives
    return {
        "wheel_speed": np.maximum(np.abs(d["wheel_left"]), np.abs(d["wheel_right"]))
        / robot.max_wheel_speed,
        "wheel_acceleration": np.maximum(
            np.abs(d["wheel_left_acceleration"]), np.abs(d["wheel_right_acceleration"])
        )
        / robot.max_wheel_acceleration,
        "linear_speed": np.abs(d["v"]) / robot.max_linear_speed,
        "yaw_rate": np.abs(d["omega"]) / robot.max_angular_speed,
    }


def active_share(trajectory: Trajectory, robot: Robot) -> float:
    """Share of the samples at which some limit is active."""
    ratios = limit_ratios(pose_derivatives(trajectory, robot), robot)
    return float(np.mean(np.max(list(ratios.values()), axis=0) >= ACTIVE))


@pytest.fixture(scope="module")
def robot() -> Robot:
    return load_robot()


def synthetic_trajectory(name: str, robot: Robot) -> Trajectory:
    si = free_si()
    reversal = np.array([[0.0, 0.0], [1.0, 0.0], [0.2, 0.0], [0.2, 1.0]])
    # The TurtleBot's linear-speed limit equals its wheel-speed limit times the wheel
    # radius; this robot has every limit distinct, so each binds somewhere of its own.
    slow = dataclasses.replace(robot, max_linear_speed=0.5, max_angular_speed=2.0)
    make = {
        "corners/exact": lambda: time_parameterize(CORNERS, robot, mode="exact"),
        "corners/smooth": lambda: time_parameterize(CORNERS, robot, si=si),
        "corners/smooth/turn first": lambda: time_parameterize(
            CORNERS, robot, si=si, start_heading=2.5
        ),
        "reversal/smooth": lambda: time_parameterize(reversal, robot, si=si, tolerance=0.2),
        "left spiral/smooth": lambda: time_parameterize(spiral(+1), robot, si=si),
        "right spiral/smooth": lambda: time_parameterize(spiral(-1), robot, si=si),
        "right spiral/exact": lambda: time_parameterize(spiral(-1), robot, mode="exact"),
        "slow robot corners/exact": lambda: time_parameterize(CORNERS, slow, mode="exact"),
        "slow robot corners/smooth": lambda: time_parameterize(CORNERS, slow, si=si),
        "slow robot right spiral/smooth": lambda: time_parameterize(spiral(-1), slow, si=si),
    }
    return make[name]()


def lab_trajectories(robot: Robot) -> dict[str, Trajectory]:
    trajectories = {}
    for case in ("case2", "case3"):
        ss = make_setup(scenario=case)
        si = ss.getSpaceInformation()
        ss.setPlanner(JumpAStar(si))
        assert ss.solve(10.0).getStatus() == ob.PlannerStatus.EXACT_SOLUTION
        raw = ss.getSolutionPath()
        simplified = og.PathGeometric(raw)
        og.PathSimplifier(si).simplifyMax(simplified)
        for label, path in (("grid path", raw), ("simplified", simplified)):
            for mode in ("exact", "smooth"):
                name = f"{case} {label}/{mode}"
                trajectories[name] = time_parameterize(path, robot, mode=mode, si=si)
    return trajectories


@pytest.fixture(scope="module")
def lab(robot) -> dict[str, Trajectory]:
    return lab_trajectories(robot)


@pytest.fixture
def trajectory(request, name, robot) -> Trajectory:
    """The trajectory ``name``: a synthetic one built for the test (cheap, and so each test
    runs the code it checks), or one of the lab's, planned once for the module."""
    if name in LAB:
        return request.getfixturevalue("lab")[name]
    return synthetic_trajectory(name, robot)


SYNTHETIC = (
    *("corners/exact", "corners/smooth", "corners/smooth/turn first", "reversal/smooth"),
    *("left spiral/smooth", "right spiral/smooth", "right spiral/exact"),
    *("slow robot corners/exact", "slow robot corners/smooth", "slow robot right spiral/smooth"),
)
LAB = tuple(
    f"{case} {label}/{mode}"
    for case in ("case2", "case3")
    for label in ("grid path", "simplified")
    for mode in ("exact", "smooth")
)
NAMES = SYNTHETIC + LAB


# --- check() ----------------------------------------------------------------------------


@pytest.mark.parametrize("name", NAMES)
def test_check_reports_the_peak_of_each_limit_recomputed_from_the_pose(name, trajectory):
    robot = trajectory.robot
    peaks = {
        key: float(ratio.max())
        for key, ratio in limit_ratios(pose_derivatives(trajectory, robot), robot).items()
    }
    reported = trajectory.check()
    assert set(reported) == set(peaks)
    # A finite difference averages over its step: a peak lasting an instant (where the
    # acceleration jumps on a clothoid) reads up to a few tenths of a percent lower.
    for key, peak in peaks.items():
        assert reported[key] == pytest.approx(peak, rel=5e-3), (name, key)


@pytest.mark.parametrize("name", NAMES)
def test_speed_and_acceleration_fields_match_differences_of_the_pose(name, trajectory):
    robot = trajectory.robot
    samples = trajectory.sample(STEP)
    scale = {
        "v": robot.max_linear_speed,
        "omega": robot.max_angular_speed,
        "wheel_left": robot.max_wheel_speed,
        "wheel_right": robot.max_wheel_speed,
        "wheel_left_acceleration": robot.max_wheel_acceleration,
        "wheel_right_acceleration": robot.max_wheel_acceleration,
    }
    for field, derivative in pose_derivatives(trajectory, robot).items():
        error = np.abs(getattr(samples, field) - derivative) / scale[field]
        if not field.endswith("acceleration"):
            assert error.max() < 5e-3, (name, field)
            continue
        # The acceleration jumps where TOPP-RA's path acceleration switches, at gridpoints
        # (every few mm on a blend); the two samples either side of a jump see its average.
        assert np.median(error) < 1e-4, (name, field)
        assert np.mean(error < 1e-2) > 0.9, (name, field)


# --- time-optimality --------------------------------------------------------------------


@pytest.mark.parametrize("name", NAMES)
def test_some_limit_is_active_at_almost_every_instant(name, trajectory):
    assert active_share(trajectory, trajectory.robot) >= ALMOST_EVERY, name


# Polylines whose points are at least 25 cm apart. On a shorter drive the one grid interval
# (2 cm) in which TOPP-RA switches from accelerating to braking, at constant path
# acceleration, is a tenth of the motion or more, and no limit is active during it (a
# 10 cm drive: 12% of its time). That costs at most 2% of the duration, which
# test_a_straight_drive_takes_the_bang_bang_time pins for such drives.
points = st.tuples(st.floats(0.0, 3.0), st.floats(0.0, 3.0))
polylines = st.lists(points, min_size=2, max_size=6).filter(
    lambda p: np.linalg.norm(np.diff(np.array(p), axis=0), axis=1).min() >= 0.25
)


@settings(
    max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(path=polylines, tolerance=st.floats(1e-3, 0.3), heading=st.none() | st.floats(-4, 4))
def test_some_limit_is_active_at_almost_every_instant_on_random_polylines(
    robot, path, tolerance, heading
):
    si = free_si()
    for mode in ("exact", "smooth"):
        trajectory = time_parameterize(
            path, robot, mode=mode, si=si, tolerance=tolerance, start_heading=heading
        )
        assert active_share(trajectory, robot) >= ALMOST_EVERY, mode


def bang_bang_time(distance: float, speed: float, acceleration: float) -> float:
    """Least rest-to-rest time over ``distance`` with a speed and an acceleration bound."""
    if distance * acceleration <= speed**2:  # never reaches the speed bound
        return 2 * math.sqrt(distance / acceleration)
    return distance / speed + speed / acceleration


# The optimum under the robot's own limits bounds the duration from below; aiming a few
# percent inside the limits (as the parameterisation does) costs at most that much time.
WITHIN_OPTIMUM = 1.04


@pytest.mark.parametrize("length", [0.05, 0.1, 0.15, 0.4, 3.0])
def test_a_straight_drive_takes_the_bang_bang_time(robot, length):
    r = robot.wheel_radius
    speed = min(robot.max_linear_speed, robot.max_wheel_speed * r)
    optimum = bang_bang_time(length, speed, robot.max_wheel_acceleration * r)
    trajectory = time_parameterize([[1.0, 1.0], [1.0 + length, 1.0]], robot, mode="exact")
    assert optimum <= trajectory.duration <= WITHIN_OPTIMUM * optimum


@pytest.mark.parametrize("angle", [0.3, math.pi / 2, math.pi])
def test_a_turn_in_place_takes_the_bang_bang_time(robot, angle):
    r, b = robot.wheel_radius, robot.wheel_separation
    rate = min(robot.max_angular_speed, 2 * r * robot.max_wheel_speed / b)
    optimum = bang_bang_time(angle, rate, 2 * r * robot.max_wheel_acceleration / b)
    drive = time_parameterize([[0.0, 0.0], [0.01, 0.0]], robot, mode="exact")
    trajectory = time_parameterize(
        [[0.0, 0.0], [0.01, 0.0]], robot, mode="exact", start_heading=angle
    )
    turn = trajectory.duration - drive.duration
    assert optimum <= turn <= WITHIN_OPTIMUM * optimum


@pytest.mark.parametrize(
    ("path", "heading", "distance_and_limits"),
    [
        ([[0.0, 0.0], [1.0, 0.0]], None, "drive"),
        ([[0.0, 0.0], [3.0, 0.0]], None, "drive"),
        ([[0.0, 0.0], [1e-3, 0.0]], math.pi / 2, "turn"),
        ([[0.0, 0.0], [1e-3, 0.0]], math.pi, "turn"),
    ],
)
def test_a_drive_or_turn_reaching_full_speed_is_optimal_for_the_limits_it_aims_at(
    robot, path, heading, distance_and_limits
):
    """Scaled by how close the motion comes to the acceleration limit (the parameterisation
    aims the same fraction inside every limit), the bang-bang optimum is met to 0.1%."""
    trajectory = time_parameterize(path, robot, mode="exact", start_heading=heading)
    aim = trajectory.check()["wheel_acceleration"]
    r, b = robot.wheel_radius, robot.wheel_separation
    if distance_and_limits == "drive":
        distance, duration = path[1][0], trajectory.duration
        speed = min(robot.max_linear_speed, robot.max_wheel_speed * r)
        acceleration = robot.max_wheel_acceleration * r
    else:
        distance = heading
        drive = time_parameterize(path, robot, mode="exact")
        duration = trajectory.duration - drive.duration
        speed = min(robot.max_angular_speed, 2 * r * robot.max_wheel_speed / b)
        acceleration = 2 * r * robot.max_wheel_acceleration / b
    assert 0.9 < aim <= 1.0
    optimum = bang_bang_time(distance, aim * speed, aim * acceleration)
    assert optimum * (1 - 1e-9) <= duration <= 1.001 * optimum


# --- plot -------------------------------------------------------------------------------


def test_plot_shows_the_path_on_the_floor_plan_and_the_speeds_with_their_limits(robot):
    trajectory = time_parameterize(CORNERS, robot, si=free_si())
    outlines = [
        np.array([[1.0, 1.0], [1.5, 1.0], [1.5, 1.5]]),
        np.array([[3.0, 3.0], [3.2, 3.4], [2.8, 3.3]]),
    ]
    figure = trajectory.plot(outlines)
    floor, body, wheels = figure.axes
    samples = trajectory.sample(0.01)
    # The floor plan fills the left column; body speeds above wheel speeds on the right.
    assert floor.get_subplotspec().get_gridspec().get_geometry() == (2, 2)
    spans = [(a.get_subplotspec().rowspan, a.get_subplotspec().colspan) for a in figure.axes]
    assert spans == [
        (range(0, 2), range(0, 1)),
        (range(0, 1), range(1, 2)),
        (range(1, 2), range(1, 2)),
    ]

    lines = {line.get_label(): line for line in floor.get_lines()}
    np.testing.assert_array_equal(lines["path"].get_xydata(), trajectory.polyline)
    np.testing.assert_array_equal(
        lines["trajectory"].get_xydata(), np.column_stack((samples.x, samples.y))
    )
    for outline, patch in zip(outlines, floor.patches, strict=True):
        np.testing.assert_allclose(patch.get_xy()[: len(outline)], outline)
    assert floor.get_title() == f"duration {trajectory.duration:.2f} s"
    assert floor.get_aspect() == 1.0
    assert floor.get_legend() is not None

    def curves_and_limits(axes):
        curves = {
            line.get_label(): line.get_xydata()
            for line in axes.get_lines()
            if len(line.get_xdata()) > 2
        }
        limits = sorted(
            float(line.get_ydata()[0]) for line in axes.get_lines() if len(line.get_xdata()) == 2
        )
        return curves, limits

    curves, limits = curves_and_limits(body)
    np.testing.assert_array_equal(curves["v [m/s]"], np.column_stack((samples.t, samples.v)))
    np.testing.assert_array_equal(
        curves["omega [rad/s]"], np.column_stack((samples.t, samples.omega))
    )
    v, w = robot.max_linear_speed, robot.max_angular_speed
    assert limits == sorted([v, -v, w, -w])
    curves, limits = curves_and_limits(wheels)
    np.testing.assert_array_equal(curves["left"], np.column_stack((samples.t, samples.wheel_left)))
    np.testing.assert_array_equal(
        curves["right"], np.column_stack((samples.t, samples.wheel_right))
    )
    assert limits == [-robot.max_wheel_speed, robot.max_wheel_speed]
    assert body.get_legend() is not None and wheels.get_legend() is not None
    assert wheels.get_shared_x_axes().joined(wheels, body)
    assert [a.get_xlabel() for a in figure.axes] == ["x [m]", "", "t [s]"]
    assert [a.get_ylabel() for a in figure.axes] == ["y [m]", "body speed", "wheel speed [rad/s]"]


@pytest.mark.parametrize(
    ("outline", "problem"),
    [
        (np.zeros((3, 3)), "has shape (3, 3)"),
        (np.array([[0.0, 0.0], [1.0, np.nan], [1.0, 1.0]]), "has shape (3, 2)"),
        ([[0.0, 0.0], [1.0, "a"], [1.0, 1.0]], "is not an array of numbers"),
        ([[0.0, 0.0], [1.0]], "is not an array of numbers"),
    ],
)
def test_plot_refuses_a_bad_outline_in_one_line(robot, outline, problem):
    trajectory = time_parameterize(CORNERS, robot, mode="exact")
    message = f"floor_plan[1] {problem}; each outline must be a finite (K, 2) array of x, y"
    with pytest.raises(GridplanInputError) as error:
        trajectory.plot([np.zeros((2, 2)), outline])
    assert str(error.value) == message


# --- exports ----------------------------------------------------------------------------


def test_csv_and_json_default_to_samples_10_ms_apart(robot, tmp_path):
    trajectory = time_parameterize(CORNERS, robot, mode="exact")
    samples = trajectory.sample(0.01)
    trajectory.to_csv(tmp_path / "t.csv", notes={"seed": 7})
    lines = (tmp_path / "t.csv").read_text().splitlines()
    assert "# seed,7" in lines
    rows = [line for line in lines if line[0] != "#"]
    table = np.loadtxt(rows[1:], delimiter=",")
    # Each number to the precision it carries: times to the microsecond, positions to
    # 0.1 mm, headings to 1e-4 rad; no 17-digit doubles.
    np.testing.assert_allclose(table[:, 0], samples.t, rtol=0, atol=5e-7)
    np.testing.assert_allclose(table[:, 1], samples.x, rtol=0, atol=5e-5)
    np.testing.assert_allclose(table[:, 3], samples.theta, rtol=0, atol=5e-5)
    first = rows[2].split(",")
    assert [len(v.partition(".")[2]) for v in first[:4]] == [6, 4, 4, 4]
    assert max(len(v) for row in rows[1:] for v in row.split(",")) <= 12
    trajectory.to_json(tmp_path / "t.json")
    document = json.loads((tmp_path / "t.json").read_text())
    assert document["dt"] == 0.01
    np.testing.assert_allclose(document["samples"]["t"], samples.t, rtol=0, atol=5e-7)
    assert all(len(repr(t).partition(".")[2]) <= 6 for t in document["samples"]["t"])
    trajectory.to_json(tmp_path / "t.json", dt=0.2)
    assert json.loads((tmp_path / "t.json").read_text())["dt"] == 0.2


# --- inputs -----------------------------------------------------------------------------


def test_smooth_mode_refuses_an_si_that_is_not_one_or_has_no_checker(robot):
    with pytest.raises(GridplanInputError) as error:
        time_parameterize(CORNERS, robot, si=object())
    assert str(error.value) == (
        "si must be an ompl.base.SpaceInformation, got object; pass si=ss.getSpaceInformation()"
    )
    with pytest.raises(GridplanInputError) as error:
        time_parameterize(CORNERS, robot, si=ob.SpaceInformation(ob.RealVectorStateSpace(2)))
    assert str(error.value) == (
        "si has no state validity checker; call ss.setStateValidityChecker(...) "
        "(or si.setStateValidityChecker) before time_parameterize"
    )


# --- blends and the polyline ------------------------------------------------------


@pytest.mark.parametrize("deflection", [0.3, -1.2, 2.5])
@pytest.mark.parametrize("length", [0.004, 0.08, 1.3])
def test_blend_sections_start_and_end_where_their_curves_do(deflection, length):
    blend = Blend(np.array([1.0, 2.0]), 0.7, deflection, length)
    entry, exit_ = blend.sections()
    assert (entry.kind, exit_.kind) == ("entry", "exit")
    np.testing.assert_allclose(entry.end, exit_.start, atol=1e-12)
    for section in (entry, exit_):
        ends = section.positions(np.array([0.0, section.length]))
        np.testing.assert_allclose(ends, [section.start, section.end], atol=1e-12)
    assert exit_.end_heading == pytest.approx(0.7 + deflection)


@pytest.mark.parametrize("length", [0.004, 0.08, 1.3])
def test_check_points_cover_the_blend_at_most_the_check_spacing_apart(length):
    blend = Blend(np.array([0.0, 0.0]), 0.0, math.pi / 2, length)
    points = blend.check_points()
    entry, exit_ = blend.sections()
    np.testing.assert_allclose(points[0], entry.start, atol=1e-12)
    np.testing.assert_allclose(points[-1], exit_.end, atol=1e-12)
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    assert steps.max() <= CHECK_SPACING + 1e-12
    # Both clothoids are walked from end to end: the chords add up to their arc length.
    assert 0.95 * 2 * length < steps.sum() <= 2 * length


@pytest.mark.parametrize(
    ("path", "leaves_at"),
    [
        # The short middle segment binds: the blend takes half of it before the corner.
        ([[0.0, 0.0], [1.0, 0.0], [1.0, 0.2], [2.0, 0.2]], 0.9),
        # The short first segment binds: the blend takes all of it, from the start.
        ([[0.0, 0.0], [0.1, 0.0], [0.1, 1.0]], 0.0),
    ],
)
def test_a_blend_uses_half_of_each_segment_and_all_of_the_first(robot, path, leaves_at):
    trajectory = time_parameterize(path, robot, si=free_si(5.0), tolerance=0.3)
    samples = trajectory.sample(1e-3)
    off_axis = np.flatnonzero(np.abs(samples.y) > 1e-7)[0]
    assert samples.x[off_axis] == pytest.approx(leaves_at, abs=2e-3)


def test_a_turn_across_the_half_circle_heading_is_taken_the_short_way(robot):
    # Headings 170 deg then -170 deg: a 20 deg left turn, not 340 deg to the right.
    first, second = math.radians(170), math.radians(-170)
    corner = np.array([math.cos(first), math.sin(first)])
    path = [[0.0, 0.0], corner, corner + np.array([math.cos(second), math.sin(second)])]
    trajectory = time_parameterize(path, robot, mode="exact", start_heading=-math.pi)
    theta = trajectory.sample(1e-3).theta
    assert np.abs(np.diff(theta)).sum() == pytest.approx(math.radians(10 + 20), abs=1e-6)


def test_points_a_micrometre_apart_are_one_point(robot):
    trajectory = time_parameterize([[0.0, 0.0], [0.0, 1e-6]], robot, mode="exact")
    assert trajectory.duration == 0.0


def test_a_blend_that_collides_is_retried_at_half_its_corner_distance(robot):
    path = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    tolerance = 0.05
    # A disc on the bisector across the full blend's closest approach to the corner, clear
    # of the blend that passes at half that distance.
    inward = np.array([-1.0, 1.0]) / math.sqrt(2)
    disc = (*(path[1] + tolerance * inward), 0.02)
    trajectory = time_parameterize(path, robot, si=disc_si([disc]), tolerance=tolerance)
    closest = np.linalg.norm(
        np.column_stack((trajectory.sample(1e-3).x, trajectory.sample(1e-3).y)) - path[1], axis=1
    ).min()
    assert closest == pytest.approx(tolerance / 2, abs=2e-4)


def test_samples_are_exactly_dt_apart_with_the_last_at_the_duration(robot):
    trajectory = time_parameterize([[0.0, 0.0], [0.05, 0.0]], robot, mode="exact")
    assert 0 < trajectory.duration < 1.0
    for dt in (0.01, 0.003, trajectory.duration / 4, 2.0):
        t = trajectory.sample(dt).t
        steps = math.floor(trajectory.duration / dt + 1e-9)
        # k dt for every k while it is within the duration, then the duration itself.
        np.testing.assert_array_equal(t[: steps + 1][:-1], np.arange(steps) * dt)
        assert t[0] == 0.0 and t[-1] == trajectory.duration
        assert 0 < t[-1] - t[-2] <= dt + 1e-12
        assert len(t) in (steps + 1, steps + 2)
    with pytest.raises(GridplanInputError) as error:
        trajectory.sample(0.0)
    assert str(error.value) == "dt (the sampling step in s) must be a finite number > 0, got 0.0"


def test_bad_input_messages_say_what_to_pass(robot):
    cases = [
        ({"path": CORNERS, "mode": "fast"}, "mode is 'fast'; use one of 'smooth', 'exact'"),
        (
            {"path": CORNERS},
            "smooth mode needs si to re-check blended corners; "
            "pass si=ss.getSpaceInformation() or use mode='exact'",
        ),
        (
            {"path": np.zeros((0, 2)), "mode": "exact"},
            "path has no points; pass at least the start point",
        ),
        (
            {"path": [[0.0, 0.0], [1.0, math.nan]], "mode": "exact"},
            "path point 1 is (1.0, nan); coordinates must be finite",
        ),
    ]
    for arguments, message in cases:
        with pytest.raises(GridplanInputError) as error:
            time_parameterize(robot=robot, **arguments)
        assert str(error.value) == message
    # A robot-like object missing a limit is refused like a robot with a bad one.
    fields = {name: getattr(robot, name) for name in dataclasses.asdict(robot)}
    del fields["max_wheel_speed"]
    with pytest.raises(GridplanInputError) as error:
        time_parameterize(CORNERS, types.SimpleNamespace(**fields), mode="exact")
    assert str(error.value) == (
        "robot.max_wheel_speed must be a finite number > 0, got None; "
        "fix it in the robot file or pass a positive value to dataclasses.replace"
    )


def test_a_path_as_an_object_array_or_a_list_gives_the_same_trajectory(robot):
    floats = time_parameterize(CORNERS, robot, mode="exact")
    for path in (CORNERS.astype(object), CORNERS.tolist()):
        assert time_parameterize(path, robot, mode="exact").duration == floats.duration


def test_start_heading_defaults_to_the_first_segment_or_zero_for_one_point(robot):
    assert time_parameterize([[0.0, 0.0], [0.0, 1.0]], robot, mode="exact").start_heading == (
        pytest.approx(math.pi / 2)
    )
    single = time_parameterize([[1.0, 2.0]], robot, mode="exact")
    assert single.start_heading == 0.0 and single.at(0.0).theta == 0.0
