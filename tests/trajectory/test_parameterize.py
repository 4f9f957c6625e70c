"""time_parameterize on real OMPL paths and checkers, with real toppra: limits, geometry,
corner blending and tightening, bad input and the messages that say what to pass, the
Trajectory's samples, exports and figure; and trajectories along real lab paths (grid
planners and RRTConnect, FCL validity)."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import types

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from matplotlib.figure import Figure
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from gridplan_ompl import (
    GridAStar,
    GridplanInputError,
    JumpAStar,
    ModifiedAStar,
    Trajectory,
    make_setup,
    time_parameterize,
)
from gridplan_ompl.trajectory import TrajectorySamples, TrajectoryState
from gridplan_ompl.trajectory.geometry import CHECK_SPACING, Blend
from gridplan_ompl.trajectory.inputs import path_points
from gridplan_ompl.trajectory.samples import DECIMALS

from ..support.spaces import disc_si, free_si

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


@pytest.fixture
def open_si():
    return make_si()


@pytest.fixture
def exact(robot):
    return time_parameterize(CORNERS, robot, mode="exact")


@pytest.fixture
def smooth(robot, open_si):
    return time_parameterize(CORNERS, robot, si=open_si)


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


@pytest.mark.parametrize("path", [[[1.0, 2.0]], [[1.0, 2.0]] * 4])
@pytest.mark.parametrize("mode", ["exact", "smooth"])
def test_single_point_or_all_repeated_gives_zero_duration(robot, open_si, path, mode):
    trajectory = time_parameterize(path, robot, mode=mode, si=open_si, start_heading=0.3)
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


def test_repeated_and_collinear_points_are_dropped(robot, open_si):
    plain = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0]])
    padded = np.array(
        [[0, 0], [0, 0], [0.5, 0], [1.5, 0], [2, 0], [2, 0], [2, 0.5], [2, 1]], dtype=float
    )
    for mode in ("exact", "smooth"):
        a = time_parameterize(plain, robot, mode=mode, si=open_si)
        b = time_parameterize(padded, robot, mode=mode, si=open_si)
        assert b.duration == pytest.approx(a.duration, rel=1e-9)
        assert max(b.check().values()) <= 1.0


@pytest.mark.parametrize("mode", ["exact", "smooth"])
def test_reversal_stops_turns_half_a_circle_and_goes_back(robot, open_si, mode):
    path = np.array([[0.0, 0.0], [1.0, 0.0], [0.2, 0.0]])
    trajectory = time_parameterize(path, robot, mode=mode, si=open_si)
    assert_within_limits_and_at_rest(trajectory, path[0], path[-1])
    samples = trajectory.sample(DENSE)
    assert np.abs(samples.y).max() < 1e-9
    at_tip = np.linalg.norm(xy(samples) - path[1], axis=1) < 1e-9
    assert np.abs(samples.v[at_tip]).max() < 1e-9
    assert abs(samples.theta[-1] - samples.theta[0]) == pytest.approx(math.pi, abs=1e-9)
    assert trajectory.duration > math.pi / robot.max_angular_speed


def test_near_reversal_falls_back_to_stop_turn_go(robot, open_si):
    angle = math.radians(175)
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0 + math.cos(angle), math.sin(angle)]])
    smooth = time_parameterize(path, robot, si=open_si)
    exact = time_parameterize(path, robot, mode="exact")
    assert smooth.duration == pytest.approx(exact.duration)
    assert distance_to_polyline(xy(smooth.sample(DENSE)), path).max() < 1e-6


def test_tiny_segments_and_turns(robot, open_si):
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0 + 2e-6, 0.0], [1.0 + 2e-6, 3e-6], [2.0, 1.0]])
    for mode in ("exact", "smooth"):
        trajectory = time_parameterize(path, robot, mode=mode, si=open_si)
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
def test_bad_options_are_rejected(robot, open_si, options, message):
    with pytest.raises(GridplanInputError, match=message):
        time_parameterize(CORNERS, robot, si=open_si, **options)


def test_bad_times_and_steps_are_rejected(exact):
    for t in (-0.1, exact.duration + 0.1, math.nan):
        with pytest.raises(GridplanInputError, match="t is"):
            exact.at(t)
    for dt in (0.0, -1.0, math.inf):
        with pytest.raises(GridplanInputError, match=r"dt .* must be a finite number > 0"):
            exact.sample(dt)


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
# Its last point repeats the one before (1.000001 - 1.0 is just below a micrometre).
@example(points=[(0.0, 0.0), (3.0, 0.0), (1.0, 1.0), (1.000001, 1.0)], heading=None, tolerance=0.25)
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
        if trajectory.duration > 0:
            assert (end.x, end.y) == pytest.approx(tuple(path[-1]), abs=1e-9)
        else:  # every point within a micrometre of the start: one point
            assert (end.x, end.y) == pytest.approx(tuple(path[-1]), abs=1e-6)
        for state in (start, end):
            assert abs(state.v) < 1e-9 and abs(state.omega) < 1e-9
        if len(trajectory.polyline) > 1:
            deviation = distance_to_polyline(xy(trajectory.sample(0.01)), trajectory.polyline)
            assert deviation.max() <= (tolerance if mode == "smooth" else 1e-9) + 1e-9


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


PLANNERS = {
    "GridAStar": GridAStar,
    "ModifiedAStar": ModifiedAStar,
    "JumpAStar": JumpAStar,
    "RRTConnect": og.RRTConnect,
}


def _distance_topath_points(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    t = np.einsum("pkd,kd->pk", points[:, None, :] - a[None], ab) / np.einsum("kd,kd->k", ab, ab)
    nearest = a[None] + np.clip(t, 0, 1)[..., None] * ab[None]
    return np.linalg.norm(points[:, None, :] - nearest, axis=2).min(axis=1)


@pytest.fixture(scope="module", params=[(c, p) for c in ("case2", "case3") for p in PLANNERS])
def planned(request):
    case, name = request.param
    ss = make_setup(scenario=case)
    ss.setPlanner(PLANNERS[name](ss.getSpaceInformation()))
    assert ss.solve(10.0).getStatus() == ob.PlannerStatus.EXACT_SOLUTION
    path = ss.getSolutionPath()
    if name == "RRTConnect":
        og.PathSimplifier(ss.getSpaceInformation()).simplifyMax(path)
    return ss, path, f"{case}/{name}"


def test_both_modes_respect_every_limit_and_join_the_path_at_rest(planned, turtlebot, lab_model):
    ss, path, label = planned
    polyline = path_points(path)
    si = ss.getSpaceInformation()
    durations = {}
    for mode in ("exact", "smooth"):
        trajectory = time_parameterize(path, turtlebot, mode=mode, si=si)
        ratios = trajectory.check()
        assert max(ratios.values()) <= 1.0, (label, mode, ratios)
        samples = trajectory.sample(0.002)
        for index in (0, -1):
            assert samples.v[index] == pytest.approx(0.0, abs=1e-9)
            assert samples.omega[index] == pytest.approx(0.0, abs=1e-9)
        np.testing.assert_allclose([samples.x[0], samples.y[0]], polyline[0], atol=1e-6)
        np.testing.assert_allclose([samples.x[-1], samples.y[-1]], polyline[-1], atol=1e-6)
        xy = np.stack([samples.x, samples.y], axis=1)
        deviation = _distance_topath_points(xy, polyline)
        if mode == "exact":
            assert deviation.max() < 1e-3, label
        else:
            assert deviation.max() <= 0.05 + 1e-9, label
            dense = trajectory.sample(0.01 / turtlebot.max_linear_speed)
            dense_xy = np.stack([dense.x, dense.y], axis=1)
            off_path = _distance_topath_points(dense_xy, polyline) > 1e-6
            # Wherever the blend leaves the (checked) path it must be collision-free.
            assert lab_model.are_valid(dense_xy[off_path]).all(), label
        durations[mode] = trajectory.duration
    lower_bound = path.length() / turtlebot.max_linear_speed
    assert durations["exact"] >= lower_bound
    assert durations["smooth"] < durations["exact"], label
