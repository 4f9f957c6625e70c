"""The trajectory's limits and time-optimality, against references computed here from the
sampled pose.

- ``Trajectory.check()`` reports the peak of each limited quantity: recomputed from
  finite differences of x, y and theta alone (never from the trajectory's own speed
  and acceleration fields), and the fields themselves match those differences.
- Time-optimality: at almost every instant some limit is within a few percent of its
  bound (a parameterisation that aims lower, or wastes time anywhere, fails), and a
  rest-to-rest line or turn takes no longer than the analytic bang-bang optimum allows.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ompl import base as ob
from ompl import geometric as og

from gridplan_ompl import (
    JumpAStar,
    Robot,
    Trajectory,
    make_setup,
    time_parameterize,
)

from ..support.spaces import free_si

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
