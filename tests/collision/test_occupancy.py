"""The exact disk test on occupancy grids: against brute force, batch == one by one == OMPL,
and against the extruded box mesh under FCL away from a thin band at the robot radius."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ompl import base as ob
from ompl import geometric as og

from gridplan_ompl import GridplanInputError, load_robot
from gridplan_ompl.batch_validity import (
    BatchMotionChecker,
    BatchStateChecker,
    motions_valid,
    states_valid,
)
from gridplan_ompl.collision import OccupancyDiskModel, OccupancyGrid, OccupancyValidityChecker
from gridplan_ompl.world import (
    FREE,
    OccupancyWorld,
    blocked_rectangles,
    load_world,
    occupancy_mesh,
    occupancy_mesh_world,
)

from ..support.maps import (
    blocked_squares,
    distance_to_squares,
    squared_distance_to_squares,
    write_corridor_map,
)

PROPERTY = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def grids(draw, max_cells: int = 12):
    nx = draw(st.integers(1, max_cells))
    ny = draw(st.integers(1, max_cells))
    density = draw(st.sampled_from([0.0, 0.15, 0.4, 1.0]))
    seed = draw(st.integers(0, 2**32 - 1))
    blocked = np.random.default_rng(seed).random((nx, ny)) < density
    resolution = draw(st.sampled_from([0.05, 0.1, 0.25, 1.0]))
    origin = (draw(st.floats(-3, 3)), draw(st.floats(-3, 3)))
    grid = OccupancyGrid(blocked, origin, resolution, beyond_blocked=draw(st.booleans()))
    radius = draw(st.sampled_from([0.0, 0.3, 1.0, 1.7, 3.2])) * resolution
    return grid, radius


def _points(grid: OccupancyGrid, radius: float, seed: int, count: int = 300) -> np.ndarray:
    """Uniform points over the grid and a margin around it, half of them on the lattice of
    half cells, where cell borders and corners lie exactly."""
    rng = np.random.default_rng(seed)
    (x0, y0), (x1, y1) = grid.bounds
    margin = radius + 1.5 * grid.resolution
    uniform = rng.uniform([x0 - margin, y0 - margin], [x1 + margin, y1 + margin], (count, 2))
    half = grid.resolution / 2
    lattice = np.asarray(grid.origin) + np.round((uniform - grid.origin) / half) * half
    return np.concatenate([uniform, lattice])


def _reference_valid(grid: OccupancyGrid, radius: float, points: np.ndarray) -> np.ndarray:
    """Brute force over every cell of the grid and a ring of cells of the beyond value."""
    ring = math.ceil(radius / grid.resolution) + 3
    padded = np.pad(grid.blocked, ring, constant_values=grid.beyond_blocked)
    if radius > 0:
        low, high = blocked_squares(padded, grid.origin, grid.resolution, first=-ring)
        return squared_distance_to_squares(points, low, high) >= radius * radius
    # A point robot is valid when a free cell's closed square holds it.
    low, high = blocked_squares(~padded, grid.origin, grid.resolution, first=-ring)
    holds = (low[None] <= points[:, None]) & (points[:, None] <= high[None])
    return holds.all(axis=2).any(axis=1)


@PROPERTY
@given(grids(), st.integers(0, 2**32 - 1))
def test_disk_test_equals_brute_force_one_by_one_and_in_batch(grid_and_radius, seed):
    grid, radius = grid_and_radius
    model = OccupancyDiskModel(grid, radius)
    points = _points(grid, radius, seed)
    expected = _reference_valid(grid, radius, points)
    np.testing.assert_array_equal(model.are_valid(points), expected)
    assert [model.is_valid(x, y) for x, y in points] == expected.tolist()


def test_non_finite_and_far_away_points():
    grid = OccupancyGrid(np.zeros((3, 3), dtype=bool), (0.0, 0.0), 1.0, beyond_blocked=True)
    model = OccupancyDiskModel(grid, 0.5)
    points = np.array([[np.nan, 1.0], [1.0, np.inf], [1.5, 1.5], [1e300, 1.0], [-1e300, 0.0]])
    np.testing.assert_array_equal(model.are_valid(points), [False, False, True, False, False])
    free_beyond = OccupancyGrid(np.ones((3, 3), dtype=bool), (0.0, 0.0), 1.0, beyond_blocked=False)
    assert OccupancyDiskModel(free_beyond, 0.5).are_valid(points).tolist() == [
        False, False, False, True, True,
    ]  # fmt: skip


def _setup(grid: OccupancyGrid, radius: float) -> og.SimpleSetup:
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    (x0, y0), (x1, y1) = grid.bounds
    for axis, (low, high) in enumerate([(x0, x1), (y0, y1)]):
        bounds.setLow(axis, low)
        bounds.setHigh(axis, high)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    ss.setStateValidityChecker(OccupancyValidityChecker(si, OccupancyDiskModel(grid, radius)))
    si.setStateValidityCheckingResolution(0.013)
    si.setup()
    return ss


@PROPERTY
@given(grids(max_cells=8), st.integers(0, 2**32 - 1))
def test_batch_queries_equal_ompls_own_checks(grid_and_radius, seed):
    grid, radius = grid_and_radius
    ss = _setup(grid, radius)
    si = ss.getSpaceInformation()
    checker = si.getStateValidityChecker()
    assert isinstance(checker, BatchStateChecker) and isinstance(checker, BatchMotionChecker)
    (x0, y0), (x1, y1) = grid.bounds
    rng = np.random.default_rng(seed)
    points = rng.uniform([x0, y0], [x1, y1], (200, 2))
    state = si.allocState()
    one_by_one = []
    for x, y in points.tolist():
        state[0], state[1] = x, y
        one_by_one.append(si.isValid(state))
    np.testing.assert_array_equal(states_valid(si, points), one_by_one)

    valid = points[np.asarray(one_by_one)]
    if len(valid) < 2:
        return
    starts, ends = valid[:-1], valid[1:]
    a, b = si.allocState(), si.allocState()
    expected = []
    for start, end in zip(starts.tolist(), ends.tolist(), strict=True):
        a[0], a[1] = start
        b[0], b[1] = end
        expected.append(si.checkMotion(a, b))
    np.testing.assert_array_equal(motions_valid(si, starts, ends), expected)


@PROPERTY
@given(grids(max_cells=20))
def test_blocked_rectangles_cover_each_blocked_cell_exactly_once(grid_and_radius):
    blocked = grid_and_radius[0].blocked
    rectangles = blocked_rectangles(blocked)
    painted = np.zeros(blocked.shape, dtype=int)
    for i0, i1, j0, j1 in rectangles:
        assert i0 < i1 and j0 < j1
        painted[i0:i1, j0:j1] += 1
    np.testing.assert_array_equal(painted, blocked.astype(int))


@pytest.fixture(scope="module")
def corridor(tmp_path_factory):
    return load_world(write_corridor_map(tmp_path_factory.mktemp("corridor")))


def test_extruded_mesh_is_one_closed_box_per_rectangle(corridor):
    mesh = occupancy_mesh(corridor, height=1.5)
    boxes = mesh.split(only_watertight=False)
    assert len(boxes) == len(blocked_rectangles(corridor.grid.blocked))
    assert all(box.is_watertight for box in boxes)
    cell_area = corridor.resolution**2
    expected_volume = corridor.grid.blocked.sum() * cell_area * 1.5
    assert sum(box.volume for box in boxes) == pytest.approx(expected_volume)
    np.testing.assert_allclose(mesh.bounds[:, :2], corridor.bounds)  # the map has outer walls


@pytest.mark.parametrize("allow_unknown", [False, True])
def test_extruded_mesh_under_fcl_agrees_with_the_disk_test_away_from_a_thin_band(
    tmp_path, allow_unknown
):
    world = load_world(write_corridor_map(tmp_path), allow_unknown=allow_unknown)
    mesh_world = occupancy_mesh_world(world)
    robot = load_robot()
    ss = _setup(world.grid, robot.radius)
    si = ss.getSpaceInformation()
    disk = world.validity_checker(si, robot)
    fcl = mesh_world.validity_checker(si, robot)
    (x0, y0), (x1, y1) = world.bounds
    points = np.random.default_rng(3).uniform([x0, y0], [x1, y1], (4000, 2))
    low, high = blocked_squares(world.grid.blocked, world.grid.origin, world.resolution)
    away = np.abs(distance_to_squares(points, low, high) - robot.radius) > 1e-3
    assert away.mean() > 0.95
    disk_valid, fcl_valid = disk.are_valid(points[away]), fcl.are_valid(points[away])
    np.testing.assert_array_equal(disk_valid, fcl_valid)
    assert 0.2 < disk_valid.mean() < 0.8


def test_mesh_of_a_map_without_blocked_cells_is_refused():
    empty = OccupancyWorld(np.full((2, 3), FREE), (0.0, 0.0), 1.0)
    with pytest.raises(GridplanInputError, match="no blocked cells"):
        occupancy_mesh(empty)


@pytest.mark.parametrize(
    ("blocked", "origin", "resolution", "message"),
    [
        (np.zeros((0, 3), dtype=bool), (0, 0), 1.0, "non-empty 2D bool"),
        (np.zeros((3, 3), dtype=int), (0, 0), 1.0, "non-empty 2D bool"),
        (
            np.zeros((3, 3), dtype=bool),
            (0, float("nan")),
            1.0,
            r"^occupancy grid origin \(m\) must be a finite number, got nan$",
        ),
        (
            np.zeros((3, 3), dtype=bool),
            (0, 0, 0),
            1.0,
            r"^occupancy grid origin must be \(x, y\), got \(0, 0, 0\)$",
        ),
        (
            np.zeros((3, 3), dtype=bool),
            (0, 0),
            0.0,
            r"^occupancy grid resolution \(m\) must be a finite number > 0, got 0.0$",
        ),
    ],
)
def test_bad_grids_are_refused(blocked, origin, resolution, message):
    with pytest.raises(GridplanInputError, match=message):
        OccupancyGrid(blocked, origin, resolution)


def test_negative_radius_is_refused():
    grid = OccupancyGrid(np.zeros((2, 2), dtype=bool), (0.0, 0.0), 1.0)
    with pytest.raises(
        GridplanInputError, match=r"^robot radius \(m\) must be a finite number >= 0, got -0.1$"
    ):
        OccupancyDiskModel(grid, -0.1)


def test_a_grid_keeps_its_inputs_as_contiguous_bools_and_plain_floats():
    blocked = np.array([[True, False, False], [False, False, True]])
    grid = OccupancyGrid(blocked.T, np.array([1, 2]), 1)  # a transposed view, integers
    assert grid.blocked.flags.c_contiguous and (grid.blocked == blocked.T).all()
    assert grid.origin == (1.0, 2.0) and all(type(v) is float for v in grid.origin)
    assert type(grid.origin) is tuple
    assert grid.resolution == 1.0 and type(grid.resolution) is float
    assert grid.bounds == ((1.0, 2.0), (4.0, 4.0))
    model = OccupancyDiskModel(grid, 0.5)
    assert model.grid is grid and model.radius == 0.5


def test_batch_answers_are_bool_arrays():
    grid = OccupancyGrid(np.zeros((4, 4), dtype=bool), (0.0, 0.0), 1.0)
    model = OccupancyDiskModel(grid, 0.5)
    points = np.array([[1.0, 1.0], [2.0, 2.5], [0.2, 2.0]])
    assert model.are_valid(points).dtype == np.bool_
    assert model.interior_motions_valid(points[:2], points[1:], 4).dtype == np.bool_


@pytest.mark.parametrize("blocked_state", [1, 2, 3])
def test_a_motion_is_invalid_when_any_one_interior_state_is(blocked_state):
    """Motions of four segments whose one invalid interior state is the first, the
    middle or the last (a point robot, one blocked cell under that state)."""
    blocked = np.zeros((8, 3), dtype=bool)
    blocked[2 * blocked_state, 1] = True
    grid = OccupancyGrid(blocked, (0.0, 0.0), 1.0)
    model = OccupancyDiskModel(grid, 0.0)
    start, end = np.array([[0.5, 1.5]]), np.array([[8.0 - 1e-9, 1.5]])
    fractions = np.arange(1, 4) / 4
    states = start + fractions[:, None] * (end - start)
    assert model.are_valid(states).tolist() == [k != blocked_state for k in (1, 2, 3)]
    assert model.interior_motions_valid(start, end, 4).tolist() == [False]
    assert model.interior_motions_valid(start, end, 1).tolist() == [True]  # no interior


def test_outside_a_grid_with_free_surroundings_the_disk_still_reaches_its_edge_cells():
    """Five-cell radius at 5 cm cells, blocked left column, free beyond: a centre 3.5 to
    4.9 cells left of the grid touches that column; 5.1 cells left it does not."""
    blocked = np.zeros((6, 6), dtype=bool)
    blocked[0, :] = True
    grid = OccupancyGrid(blocked, (0.0, 0.0), 0.05, beyond_blocked=False)
    model = OccupancyDiskModel(grid, 0.25)
    near = np.column_stack([-0.05 * np.array([3.5, 4.2, 4.9]), np.full(3, 0.15)])
    np.testing.assert_array_equal(model.are_valid(near), False)
    assert model.is_valid(-0.05 * 5.1, 0.15)


def test_the_clearance_raster_is_the_distance_between_cell_centres():
    """Cell by cell: the distance in cells to the nearest blocked cell's centre, the blocked
    ring beyond the grid included, or inf without any blocked cell (brute force), never
    above it in its float32 rounding."""
    from gridplan_ompl.collision.occupancy import _clearance_cells

    rng = np.random.default_rng(4)
    for beyond_blocked in (True, False):
        blocked = rng.random((7, 5)) < 0.15
        grid = OccupancyGrid(blocked, (0.0, 0.0), 1.0, beyond_blocked=beyond_blocked)
        padded = np.pad(blocked, 1, constant_values=beyond_blocked)
        centres = np.argwhere(padded) - 1
        i, j = np.indices(blocked.shape)
        expected = np.hypot(i[..., None] - centres[:, 0], j[..., None] - centres[:, 1]).min(axis=-1)
        clearance = _clearance_cells(grid)
        assert clearance.dtype == np.float32 and (clearance <= expected).all()
        np.testing.assert_allclose(clearance, expected, rtol=2.5e-7)  # float32, down
    empty = OccupancyGrid(np.zeros((3, 2), dtype=bool), (0.0, 0.0), 1.0, beyond_blocked=False)
    assert np.isinf(_clearance_cells(empty)).all()
