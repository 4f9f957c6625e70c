"""time_parameterize on real OMPL paths and checkers, with real toppra: limits, geometry,
corner blending and tightening, bad input, and the Trajectory's exports."""

from __future__ import annotations

import csv
import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from matplotlib.figure import Figure
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from gridplan_ompl.errors import GridplanInputError
from gridplan_ompl.robot import load_robot
from gridplan_ompl.trajectory import (
    Trajectory,
    TrajectorySamples,
    TrajectoryState,
    time_parameterize,
)
from gridplan_ompl.trajectory.samples import DECIMALS

CORNERS = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [4.0, 2.5], [3.0, 4.0], [0.5, 3.0]])
# Dense enough that consecutive samples are < 1 mm apart at full speed.
DENSE = 1e-3


class DiscWorld(ob.StateValidityChecker):
    """Valid outside the discs (x, y, radius): the robot as a point among inflated obstacles."""

    def __init__(self, si, discs):
        super().__init__(si)
        self.discs = np.asarray(discs, dtype=float).reshape(-1, 3)

    def isValid(self, state):
        return bool(self.are_valid(np.array([[state[0], state[1]]]))[0])

    def are_valid(self, points):
        offsets = points[:, None, :] - self.discs[None, :, :2]
        return np.all(np.linalg.norm(offsets, axis=2) > self.discs[None, :, 2], axis=1)


class SlowDiscWorld(ob.StateValidityChecker):
    """The same world with only the per-state interface OMPL itself calls."""

    def __init__(self, si, discs):
        super().__init__(si)
        self.discs = [tuple(d) for d in discs]

    def isValid(self, state):
        return all(math.hypot(state[0] - x, state[1] - y) > r for x, y, r in self.discs)


def make_si(discs=(), checker=DiscWorld, low=-2.0, high=8.0):
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(low)
    bounds.setHigh(high)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(checker(si, discs))
    si.setup()
    return si


def distance_to_polyline(points, polyline):
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    t = np.einsum("psk,sk->ps", points[:, None, :] - a, ab) / np.einsum("sk,sk->s", ab, ab)
    foot = a + np.clip(t, 0, 1)[..., None] * ab
    return np.linalg.norm(points[:, None, :] - foot, axis=2).min(axis=1)


def path_length(polyline):
    return float(np.linalg.norm(np.diff(polyline, axis=0), axis=1).sum())


def xy(samples):
    return np.column_stack((samples.x, samples.y))


def assert_within_limits_and_at_rest(trajectory, first, last):
    ratios = trajectory.check()
    assert set(ratios) == {"wheel_speed", "wheel_acceleration", "linear_speed", "yaw_rate"}
    assert max(ratios.values()) <= 1.0, ratios
    samples = trajectory.sample(0.01)
    np.testing.assert_allclose(xy(samples)[0], first, atol=1e-9)
    np.testing.assert_allclose(xy(samples)[-1], last, atol=1e-9)
    for name in ("v", "omega", "wheel_left", "wheel_right"):
        values = getattr(samples, name)
        assert abs(values[0]) < 1e-9 and abs(values[-1]) < 1e-9, name


@pytest.fixture(scope="module")
def robot():
    return load_robot()


@pytest.fixture
def free_si():
    return make_si()


@pytest.fixture
def exact(robot):
    return time_parameterize(CORNERS, robot, mode="exact")


@pytest.fixture
def smooth(robot, free_si):
    return time_parameterize(CORNERS, robot, si=free_si)


# --- exact mode -------------------------------------------------------------------------


def test_exact_mode_follows_the_polyline_within_the_limits(exact, robot):
    assert_within_limits_and_at_rest(exact, CORNERS[0], CORNERS[-1])
    assert distance_to_polyline(xy(exact.sample(DENSE)), CORNERS).max() < 1e-3
    assert exact.duration >= path_length(CORNERS) / robot.max_linear_speed


def test_exact_mode_stops_at_every_corner(exact):
    samples = exact.sample(DENSE)
    for corner in CORNERS[1:-1]:
        near = np.linalg.norm(xy(samples) - corner, axis=1) < 1e-9
        assert near.any()
        assert np.abs(samples.v[near]).max() < 1e-9


@pytest.mark.parametrize("name", ["exact", "smooth"])
def test_finite_differences_of_wheel_speeds_agree_with_the_accelerations(name, request, robot):
    trajectory = request.getfixturevalue(name)
    samples = trajectory.sample(DENSE)
    dt = np.diff(samples.t)
    for side in ("left", "right"):
        speed = getattr(samples, f"wheel_{side}")
        acceleration = getattr(samples, f"wheel_{side}_acceleration")
        finite_difference = np.diff(speed) / dt
        # A finite difference averages the acceleration over its step: within the limit.
        assert np.abs(finite_difference).max() <= robot.max_wheel_acceleration * (1 + 1e-9)
        # Away from the gridpoints where the acceleration switches, it matches the record.
        mismatch = np.abs(finite_difference - (acceleration[:-1] + acceleration[1:]) / 2)
        assert np.median(mismatch) < 1e-3 * robot.max_wheel_acceleration
        assert np.mean(mismatch < 0.01 * robot.max_wheel_acceleration) > 0.9


# --- smooth mode ------------------------------------------------------------------------


def test_smooth_mode_stays_within_tolerance_and_is_faster(smooth, exact):
    assert_within_limits_and_at_rest(smooth, CORNERS[0], CORNERS[-1])
    deviation = distance_to_polyline(xy(smooth.sample(DENSE)), CORNERS)
    assert deviation.max() <= 0.05 + 1e-9
    assert deviation.max() > 0.01
    assert smooth.duration < exact.duration


def test_smooth_mode_does_not_stop_at_corners(smooth):
    samples = smooth.sample(DENSE)
    inside = (samples.t > 1.0) & (samples.t < smooth.duration - 1.0)
    assert samples.v[inside].min() > 0.05


def corner_distance(trajectory, corner):
    return np.linalg.norm(xy(trajectory.sample(DENSE)) - corner, axis=1).min()


def test_corner_next_to_an_obstacle_is_tightened(robot):
    path = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    tolerance = 0.05
    # Inside the corner, on the full blend's closest approach to the vertex, clear of the path.
    disc = (2.0 - 0.05 / math.sqrt(2), 0.05 / math.sqrt(2), 0.02)
    free = time_parameterize(path, robot, si=make_si(), tolerance=tolerance)
    tight_si = make_si([disc])
    tight = time_parameterize(path, robot, si=tight_si, tolerance=tolerance)

    assert corner_distance(free, path[1]) == pytest.approx(tolerance, abs=1e-3)
    tightened = corner_distance(tight, path[1])
    assert 1e-3 < tightened < 0.6 * tolerance
    assert tight_si.getStateValidityChecker().are_valid(xy(tight.sample(DENSE))).all()
    assert not tight_si.getStateValidityChecker().are_valid(xy(free.sample(DENSE))).all()
    assert free.duration < tight.duration
    assert max(tight.check().values()) <= 1.0


def test_corner_with_no_valid_blend_stops_and_turns(robot):
    path = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    # Discs on the corner's bisector, clear of the path, cover the closest approach to the
    # vertex of every blend down to the tightest allowed (about 6 mm from the vertex).
    inward = np.array([-1.0, 1.0]) / math.sqrt(2)
    discs = [(*(path[1] + r * inward), 0.9 * r / math.sqrt(2)) for r in (0.01, 0.025, 0.06)]
    si = make_si(discs)
    trajectory = time_parameterize(path, robot, si=si)
    samples = trajectory.sample(DENSE)
    assert distance_to_polyline(xy(samples), path).max() < 1e-3
    assert si.getStateValidityChecker().are_valid(xy(samples)).all()
    exact = time_parameterize(path, robot, mode="exact")
    assert trajectory.duration == pytest.approx(exact.duration)


def test_per_state_checker_gives_the_same_trajectory_as_the_batch_one(robot):
    disc = [(2.0 - 0.05 / math.sqrt(2), 0.05 / math.sqrt(2), 0.02)]
    batch = time_parameterize(CORNERS, robot, si=make_si(disc))
    slow = time_parameterize(CORNERS, robot, si=make_si(disc, checker=SlowDiscWorld))
    assert slow.duration == pytest.approx(batch.duration, rel=1e-12)


def planned_path(si, start, goal, simplify):
    ou.setLogLevel(ou.LOG_WARN)
    ss = og.SimpleSetup(si)
    start_state, goal_state = si.allocState(), si.allocState()
    start_state[0], start_state[1] = start
    goal_state[0], goal_state[1] = goal
    ss.setStartAndGoalStates(start_state, goal_state)
    ss.setPlanner(og.RRTConnect(si))
    ss.solve(2.0)
    assert ss.haveExactSolutionPath()
    path = ss.getSolutionPath()
    if simplify:
        og.PathSimplifier(si).simplifyMax(path)
    return path


@pytest.mark.parametrize("simplify", [False, True])
def test_planned_path_among_obstacles(robot, simplify):
    discs = [(2.0, 2.0, 0.8), (4.0, 1.0, 0.6), (4.5, 4.0, 0.7), (1.5, 4.5, 0.5)]
    si = make_si(discs, low=0.0, high=6.0)
    path = planned_path(si, (0.3, 0.3), (5.6, 5.6), simplify)
    states = [path.getState(i) for i in range(path.getStateCount())]
    polyline = np.array([(state[0], state[1]) for state in states])
    checker = si.getStateValidityChecker()
    exact = time_parameterize(path, robot, mode="exact")
    smooth = time_parameterize(path, robot, si=si)
    for trajectory in (exact, smooth):
        assert_within_limits_and_at_rest(trajectory, polyline[0], polyline[-1])
        # OMPL checks motions at a resolution, so its path may clip an obstacle between
        # checks; the trajectory may collide there, on the path, and nowhere else.
        points = xy(trajectory.sample(DENSE))
        invalid = ~checker.are_valid(points)
        assert distance_to_polyline(points[invalid], polyline).max(initial=0.0) < 1e-9
    assert distance_to_polyline(xy(smooth.sample(DENSE)), polyline).max() <= 0.05 + 1e-9
    assert smooth.duration < exact.duration


# --- heading ----------------------------------------------------------------------------


def test_start_heading_turns_in_place_first(robot):
    path = np.array([[0.0, 0.0], [1.0, 0.0]])
    facing = time_parameterize(path, robot, mode="exact")
    turning = time_parameterize(path, robot, mode="exact", start_heading=math.pi / 2)
    assert turning.start_heading == turning.at(0.0).theta == math.pi / 2
    assert turning.duration > facing.duration + (math.pi / 2) / robot.max_angular_speed
    samples = turning.sample(DENSE)
    turning_part = samples.t < turning.duration - facing.duration
    assert np.abs(samples.v[turning_part]).max() < 1e-12
    np.testing.assert_allclose(xy(samples)[turning_part], 0.0, atol=1e-12)
    assert samples.theta[-1] == pytest.approx(0.0, abs=1e-9)
    assert max(turning.check().values()) <= 1.0


def test_start_heading_along_the_first_segment_adds_no_turn(robot):
    path = np.array([[0.0, 0.0], [1.0, 1.0]])
    plain = time_parameterize(path, robot, mode="exact")
    aligned = time_parameterize(path, robot, mode="exact", start_heading=math.pi / 4 + 2 * math.pi)
    assert aligned.duration == pytest.approx(plain.duration)


def test_heading_is_continuous_and_follows_the_direction_of_travel(smooth):
    samples = smooth.sample(DENSE)
    assert np.abs(np.diff(samples.theta)).max() < 0.01
    moving = samples.v > 0.05
    direction = np.arctan2(np.gradient(samples.y), np.gradient(samples.x))
    error = np.angle(np.exp(1j * (direction[moving] - samples.theta[moving])))
    assert np.abs(error).max() < 0.01


# --- edge cases -------------------------------------------------------------------------


@pytest.mark.parametrize("path", [[[1.0, 2.0]], [[1.0, 2.0]] * 4])
@pytest.mark.parametrize("mode", ["exact", "smooth"])
def test_single_point_or_all_repeated_gives_zero_duration(robot, free_si, path, mode):
    trajectory = time_parameterize(path, robot, mode=mode, si=free_si, start_heading=0.3)
    assert trajectory.duration == 0.0
    samples = trajectory.sample(0.01)
    assert samples.t.tolist() == [0.0]
    assert (samples.x[0], samples.y[0], samples.theta[0]) == (1.0, 2.0, 0.3)
    assert trajectory.at(0.0).v == 0.0
    assert trajectory.check() == {
        "wheel_speed": 0.0,
        "wheel_acceleration": 0.0,
        "linear_speed": 0.0,
        "yaw_rate": 0.0,
    }


def test_repeated_and_collinear_points_are_dropped(robot, free_si):
    plain = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0]])
    padded = np.array(
        [[0, 0], [0, 0], [0.5, 0], [1.5, 0], [2, 0], [2, 0], [2, 0.5], [2, 1]], dtype=float
    )
    for mode in ("exact", "smooth"):
        a = time_parameterize(plain, robot, mode=mode, si=free_si)
        b = time_parameterize(padded, robot, mode=mode, si=free_si)
        assert b.duration == pytest.approx(a.duration, rel=1e-9)
        assert max(b.check().values()) <= 1.0


@pytest.mark.parametrize("mode", ["exact", "smooth"])
def test_reversal_stops_turns_half_a_circle_and_goes_back(robot, free_si, mode):
    path = np.array([[0.0, 0.0], [1.0, 0.0], [0.2, 0.0]])
    trajectory = time_parameterize(path, robot, mode=mode, si=free_si)
    assert_within_limits_and_at_rest(trajectory, path[0], path[-1])
    samples = trajectory.sample(DENSE)
    assert np.abs(samples.y).max() < 1e-9
    at_tip = np.linalg.norm(xy(samples) - path[1], axis=1) < 1e-9
    assert np.abs(samples.v[at_tip]).max() < 1e-9
    assert abs(samples.theta[-1] - samples.theta[0]) == pytest.approx(math.pi, abs=1e-9)
    assert trajectory.duration > math.pi / robot.max_angular_speed


def test_near_reversal_falls_back_to_stop_turn_go(robot, free_si):
    angle = math.radians(175)
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0 + math.cos(angle), math.sin(angle)]])
    smooth = time_parameterize(path, robot, si=free_si)
    exact = time_parameterize(path, robot, mode="exact")
    assert smooth.duration == pytest.approx(exact.duration)
    assert distance_to_polyline(xy(smooth.sample(DENSE)), path).max() < 1e-6


def test_tiny_segments_and_turns(robot, free_si):
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0 + 2e-6, 0.0], [1.0 + 2e-6, 3e-6], [2.0, 1.0]])
    for mode in ("exact", "smooth"):
        trajectory = time_parameterize(path, robot, mode=mode, si=free_si)
        assert_within_limits_and_at_rest(trajectory, path[0], path[-1])


def test_path_geometric_and_array_give_the_same_trajectory(robot):
    si = make_si()
    path = og.PathGeometric(si)
    for x, y in CORNERS:
        state = si.allocState()
        state[0], state[1] = x, y
        path.append(state)
    from_ompl = time_parameterize(path, robot, si=si)
    from_array = time_parameterize(CORNERS.tolist(), robot, si=si)
    assert from_ompl.duration == from_array.duration


@pytest.mark.parametrize(
    ("path", "message"),
    [
        ([[0.0, 0.0], [1.0, math.nan]], "point 1"),
        ([[0.0, 0.0], [1.0, 1.0], [math.inf, 0.0]], "point 2"),
        (np.zeros((3, 3)), "shape"),
        (np.zeros(4), "shape"),
        (np.zeros((0, 2)), "no points"),
        ([[0.0, 0.0], [1.0]], "array"),
        ("not a path", "array"),
        (None, "shape"),
    ],
)
def test_bad_paths_are_rejected(robot, path, message):
    with pytest.raises(GridplanInputError, match=message):
        time_parameterize(path, robot, mode="exact")


@pytest.mark.parametrize(
    "field",
    [
        "wheel_radius",
        "wheel_separation",
        "max_linear_speed",
        "max_angular_speed",
        "max_wheel_speed",
        "max_wheel_acceleration",
    ],
)
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf, None])
def test_bad_robot_limits_are_rejected(robot, field, value):
    bad = dataclasses.replace(robot, **{field: value})
    with pytest.raises(GridplanInputError, match=f"robot.{field}"):
        time_parameterize(CORNERS, bad, mode="exact")


def test_smooth_mode_without_si_is_an_error(robot):
    with pytest.raises(GridplanInputError, match=r"smooth mode needs si .* mode='exact'"):
        time_parameterize(CORNERS, robot)


def test_si_without_a_validity_checker_is_an_error(robot):
    si = ob.SpaceInformation(ob.RealVectorStateSpace(2))
    with pytest.raises(GridplanInputError, match="no state validity checker"):
        time_parameterize(CORNERS, robot, si=si)


class MisshapenBatch(DiscWorld):
    def are_valid(self, points):
        return True


def test_batch_checker_returning_the_wrong_shape_is_an_error(robot):
    with pytest.raises(GridplanInputError, match="are_valid returned shape"):
        time_parameterize(CORNERS, robot, si=make_si(checker=MisshapenBatch))


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"mode": "fast"}, "mode"),
        ({"tolerance": 0.0}, "tolerance"),
        ({"tolerance": -0.1}, "tolerance"),
        ({"tolerance": math.nan}, "tolerance"),
        ({"start_heading": math.inf}, "start_heading"),
    ],
)
def test_bad_options_are_rejected(robot, free_si, options, message):
    with pytest.raises(GridplanInputError, match=message):
        time_parameterize(CORNERS, robot, si=free_si, **options)


def test_bad_times_and_steps_are_rejected(exact):
    for t in (-0.1, exact.duration + 0.1, math.nan):
        with pytest.raises(GridplanInputError, match="t is"):
            exact.at(t)
    for dt in (0.0, -1.0, math.inf):
        with pytest.raises(GridplanInputError, match=r"dt .* must be a finite number > 0"):
            exact.sample(dt)


# --- the record and its exports ---------------------------------------------------------


def test_at_matches_sample(smooth):
    samples = smooth.sample(0.1)
    assert isinstance(samples, TrajectorySamples)
    k = len(samples.t) // 3
    state = smooth.at(float(samples.t[k]))
    assert isinstance(state, TrajectoryState)
    for field in dataclasses.fields(TrajectoryState):
        assert getattr(state, field.name) == pytest.approx(getattr(samples, field.name)[k])
    assert isinstance(smooth, Trajectory)


def _written(field: str) -> float:
    """How far a written number may lie from the sample: half its last decimal."""
    return 0.5 * 10.0 ** -DECIMALS[field] + 1e-12


def test_csv_round_trip(smooth, tmp_path):
    target = tmp_path / "trajectory.csv"
    smooth.to_csv(target, dt=0.05)
    lines = target.read_text().splitlines()
    meta = dict(line[2:].split(",") for line in lines if line.startswith("# "))
    assert float(meta["duration"]) == pytest.approx(smooth.duration, abs=_written("t"))
    assert float(meta["max_wheel_speed"]) == 20.0
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    samples = smooth.sample(0.05)
    for field in dataclasses.fields(TrajectorySamples):
        column = np.array([float(row[field.name]) for row in rows])
        expected = getattr(samples, field.name)
        np.testing.assert_allclose(column, expected, rtol=0, atol=_written(field.name))


def test_json_round_trip(smooth, tmp_path, robot):
    target = tmp_path / "trajectory.json"
    smooth.to_json(target, dt=0.05)
    document = json.loads(target.read_text())
    assert document["duration"] == smooth.duration
    assert document["limits"]["max_wheel_acceleration"] == robot.max_wheel_acceleration
    samples = smooth.sample(0.05)
    for field in dataclasses.fields(TrajectorySamples):
        expected = getattr(samples, field.name)
        written = document["samples"][field.name]
        np.testing.assert_allclose(written, expected, rtol=0, atol=_written(field.name))


def test_plot_saves_a_png(smooth, tmp_path):
    floor_plan = [np.array([[1.0, 1.0], [1.5, 1.0], [1.5, 1.5], [1.0, 1.5]])]
    figure = smooth.plot(floor_plan)
    assert isinstance(figure, Figure)
    target = tmp_path / "trajectory.png"
    figure.savefig(target)
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_rejects_a_bad_floor_plan(smooth):
    with pytest.raises(GridplanInputError, match=r"floor_plan\[0\]"):
        smooth.plot([np.zeros((3, 3))])


# --- random polylines -------------------------------------------------------------------

# Near-repeated and nearly collinear points come from the sampled values.
coordinate = st.floats(0.0, 3.0) | st.sampled_from([1.0, 1.0 + 1e-6, 1.0 + 3e-6, 1.0 + 1e-5])
polylines = st.lists(st.tuples(coordinate, coordinate), min_size=1, max_size=7)


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    points=polylines,
    heading=st.none() | st.floats(-10.0, 10.0),
    tolerance=st.floats(1e-4, 0.3),
)
def test_random_polylines_stay_within_limits(robot, points, heading, tolerance):
    si = make_si()
    path = np.array(points)
    for mode in ("exact", "smooth"):
        trajectory = time_parameterize(
            path, robot, mode=mode, si=si, tolerance=tolerance, start_heading=heading
        )
        ratios = trajectory.check()
        assert max(ratios.values()) <= 1.0, (mode, ratios)
        start, end = trajectory.at(0.0), trajectory.at(trajectory.duration)
        assert (start.x, start.y) == pytest.approx(tuple(path[0]), abs=1e-9)
        # Points within 1 micrometre of each other are one point.
        assert (end.x, end.y) == pytest.approx(tuple(path[-1]), abs=1e-6)
        for state in (start, end):
            assert abs(state.v) < 1e-9 and abs(state.omega) < 1e-9
        if len(trajectory.polyline) > 1:
            deviation = distance_to_polyline(xy(trajectory.sample(0.01)), trajectory.polyline)
            assert deviation.max() <= (tolerance if mode == "smooth" else 1e-9) + 1e-9
