"""The grid layer's claims, each against a reference computed independently in the test:
cell geometry (GridSpec), the eight moves, the move rules as brute-force loops over the
cells, and the validity grid as OMPL's own ``isValid`` / ``checkMotion`` cell by cell."""

from __future__ import annotations

import itertools
import math
from decimal import Decimal

import numpy as np
import pytest
from ompl import base as ob

from gridplan_ompl import GridplanInputError
from gridplan_ompl.grid import GridSpec, compute_grid_validity
from gridplan_ompl.grid.directions import (
    DIRECTIONS,
    FORWARD,
    MOVE_COSTS,
    OPPOSITE,
    node_offsets,
)
from gridplan_ompl.grid.moves import (
    footprint_accepted,
    forbid_corner_cutting,
    moves_between,
    neighbour,
)
from gridplan_ompl.grid.spec import MAX_CELLS

from .spaces import DiscChecker

# --- cell geometry ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("low", "high", "resolution"),
    [((0, 0), (0.3, 0.7), 0.1), ((-1.5, 2), (1.05, 2.9), 0.05), ((0, 0), (1, 1), 0.3)],
)
def test_each_axis_has_the_whole_cells_that_fit(low, high, resolution):
    """floor(extent / r) in exact decimals: 0.3 / 0.1 is 3 cells, not float's 2.999..."""
    spec = GridSpec.from_bounds(low, high, resolution)
    r = Decimal(str(resolution))
    expected = tuple(
        int((Decimal(str(h)) - Decimal(str(lo))) // r) for lo, h in zip(low, high, strict=True)
    )
    assert spec.shape == expected
    assert spec.cell_count == expected[0] * expected[1]
    assert spec.resolution == resolution
    assert spec.low.tolist() == [float(v) for v in low]
    assert spec.high.tolist() == [float(v) for v in high]


def test_cell_centres_are_half_a_cell_in_from_the_cell_corners():
    spec = GridSpec.from_bounds((-1.0, 2.0), (0.5, 3.0), 0.25)
    nx, ny = spec.shape
    centres = spec.cell_centres()
    assert centres.shape == (nx, ny, 2)
    for i, j in itertools.product(range(nx), range(ny)):
        expected = (-1.0 + (i + 0.5) * 0.25, 2.0 + (j + 0.5) * 0.25)
        assert spec.centre(i, j) == pytest.approx(expected, abs=1e-12)
        assert tuple(centres[i, j]) == pytest.approx(expected, abs=1e-12)
        assert tuple(spec.node_centres(np.array([i * ny + j]))[0]) == pytest.approx(expected)
    assert all(type(v) is float for v in spec.centre(1, 1))


def test_cell_of_finds_the_cell_of_every_point_and_nothing_outside():
    spec = GridSpec.from_bounds((-1.0, 2.0), (0.5, 3.0), 0.25)
    rng = np.random.default_rng(0)
    nx, ny = spec.shape
    for _ in range(200):
        i, j = int(rng.integers(nx)), int(rng.integers(ny))
        fraction = rng.uniform(0.001, 0.999, 2)
        x, y = -1.0 + (i + fraction[0]) * 0.25, 2.0 + (j + fraction[1]) * 0.25
        assert spec.cell_of(x, y) == (i, j)
    assert spec.cell_of(-1.0, 2.0) == (0, 0)  # the lower bound belongs to the first cell
    assert spec.cell_of(0.5, 3.0) == (nx - 1, ny - 1)  # the upper one to the last
    assert spec.cell_of(0.5, 2.0) == (nx - 1, 0)
    for x, y in [(-1.001, 2.5), (0.501, 2.5), (0.0, 1.999), (0.0, 3.001), (np.nan, 2.5)]:
        assert spec.cell_of(x, y) is None


def test_a_resolution_coarser_than_the_space_is_refused_with_the_largest_that_fits():
    with pytest.raises(GridplanInputError, match=r"coarser than the space \(2 x 0\.5\); "):
        GridSpec.from_bounds((0, 0), (2, 0.5), 0.6)
    with pytest.raises(GridplanInputError, match=r"use at most 0\.5 m"):
        GridSpec.from_bounds((0, 0), (2, 0.5), 0.6)
    assert GridSpec.from_bounds((0, 0), (2, 0.5), 0.5).shape == (4, 1)


def test_too_many_cells_are_refused_with_a_resolution_that_is_accepted():
    side = math.sqrt(MAX_CELLS) * 0.01  # exactly MAX_CELLS cells at 1 cm
    assert GridSpec.from_bounds((0, 0), (side, side), 0.01).cell_count == MAX_CELLS
    with pytest.raises(GridplanInputError, match="more than 25,000,000") as error:
        GridSpec.from_bounds((0, 0), (2 * side, side), 0.01)
    assert "gives 10000 x 5000 cells" in str(error.value)
    suggested = float(str(error.value).rsplit("at least ", 1)[1].split(" m")[0])
    # The finest accepted resolution, 0.01 sqrt(2) = 0.014142..., rounded up to 3 digits.
    assert suggested == 0.0142
    assert GridSpec.from_bounds((0, 0), (2 * side, side), suggested).cell_count <= MAX_CELLS
    with pytest.raises(GridplanInputError, match=r"at least 2\.24 m$"):  # sqrt(5) = 2.236...
        GridSpec.from_bounds((0, 0), (500 * side, 100 * side), 1.0)


@pytest.mark.parametrize("resolution", [0.0, -0.1, math.inf, math.nan])
def test_a_resolution_that_is_not_a_positive_number_is_refused(resolution):
    with pytest.raises(GridplanInputError) as refused:
        GridSpec.from_bounds((0, 0), (1, 1), resolution)
    assert (
        str(refused.value) == f"grid resolution (m) must be a finite number > 0, got {resolution!r}"
    )


def test_only_a_2d_space_has_a_grid():
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    bounds.setLow(0.0)
    bounds.setHigh(1.0)
    space.setBounds(bounds)
    with pytest.raises(GridplanInputError, match="2D RealVectorStateSpace, got dimension 3"):
        GridSpec.from_space(space, 0.1)
    plane = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, -1.0)
    bounds.setHigh(0, 1.0)
    bounds.setLow(1, 0.0)
    bounds.setHigh(1, 0.5)
    plane.setBounds(bounds)
    spec = GridSpec.from_space(plane, 0.1)
    assert spec.shape == (20, 5) and spec.low.tolist() == [-1.0, 0.0]


# --- the eight moves ----------------------------------------------------------------------


def test_the_eight_moves_their_opposites_costs_and_node_offsets():
    moves = {tuple(d) for d in DIRECTIONS.tolist()}
    assert moves == set(itertools.product((-1, 0, 1), repeat=2)) - {(0, 0)}
    assert DIRECTIONS[:4].tolist() == [[1, 0], [0, 1], [-1, 0], [0, -1]]  # straight first
    for d in range(8):
        assert (DIRECTIONS[OPPOSITE[d]] == -DIRECTIONS[d]).all()
        assert MOVE_COSTS[d] == math.hypot(*DIRECTIONS[d])
    forward = {tuple(DIRECTIONS[d]) for d in FORWARD}
    assert len(forward) == 4 and all((-a, -b) not in forward for a, b in forward)
    ny = 7
    for d, (di, dj) in enumerate(DIRECTIONS.tolist()):
        assert node_offsets(ny)[d] == (3 + di) * ny + (4 + dj) - (3 * ny + 4)


# --- move rules, against loops over the cells ---------------------------------------------


def random_masks(count: int, shape=(7, 6), density=0.75):
    rng = np.random.default_rng(count)
    return [rng.random(shape) < density for _ in range(count)]


def inside(mask: np.ndarray, i: int, j: int) -> bool:
    return 0 <= i < mask.shape[0] and 0 <= j < mask.shape[1]


@pytest.mark.parametrize(("di", "dj"), list(itertools.product(range(-2, 3), repeat=2)))
def test_neighbour_is_the_mask_of_the_cell_at_the_offset_false_beyond(di, dj):
    (mask,) = random_masks(1, shape=(5, 4), density=0.5)
    shifted = neighbour(mask, di, dj)
    for i, j in np.ndindex(mask.shape):
        a, b = i + di, j + dj
        assert shifted[i, j] == (inside(mask, a, b) and mask[a, b])


@pytest.mark.parametrize("radius", [0.0, 0.5, 0.99, 1.0, 1.2, math.sqrt(2), 2.0, 2.3, 3.0])
def test_footprint_accepts_cells_whose_every_cell_within_the_radius_is_valid(radius):
    for valid in random_masks(4, shape=(9, 8), density=0.85):
        expected = np.zeros_like(valid)
        reach = math.ceil(radius) + 1
        for i, j in np.ndindex(valid.shape):
            expected[i, j] = all(
                inside(valid, i + a, j + b) and valid[i + a, j + b]
                for a, b in itertools.product(range(-reach, reach + 1), repeat=2)
                if a * a + b * b <= radius * radius
            )
        accepted = footprint_accepted(valid, radius)
        assert accepted.dtype == bool
        assert (accepted == expected).all()
        assert accepted is not valid


def test_footprint_radius_a_rounding_error_short_of_whole_cells_reaches_them():
    """0.15 m / 0.05 m is 2.9999999999999996 in floats: the cells 3 away are within it."""
    for valid in random_masks(3, shape=(15, 15), density=0.97):
        assert (footprint_accepted(valid, 0.15 / 0.05) == footprint_accepted(valid, 3.0)).all()
        assert (footprint_accepted(valid, 0.03 / 0.01) == footprint_accepted(valid, 3.0)).all()
        assert (footprint_accepted(valid, 0.15 / 0.05) != footprint_accepted(valid, 2.9)).any()


def test_footprint_disc_is_closed_up_to_its_tolerance_of_1e_9_square_cells():
    """A radius whose square falls short of 2 by exactly the tolerance still reaches the
    diagonal cells, as sqrt(2) does; one a float step shorter does not."""
    radius = math.sqrt(2.0 - 1e-9)
    while radius * radius + 1e-9 < 2.0:
        radius = math.nextafter(radius, 2.0)
    while radius * radius + 1e-9 > 2.0:
        radius = math.nextafter(radius, 0.0)
    assert radius * radius + 1e-9 == 2.0
    shorter = math.nextafter(radius, 0.0)
    for valid in random_masks(3, shape=(9, 9), density=0.9):
        reached = footprint_accepted(valid, math.sqrt(2.0))
        assert (footprint_accepted(valid, radius) == reached).all()
        assert (footprint_accepted(valid, shorter) == footprint_accepted(valid, 1.0)).all()
        assert (reached != footprint_accepted(valid, 1.0)).any()


def test_moves_between_keeps_the_valid_moves_from_and_to_accepted_cells():
    accepted, *moves = random_masks(9, density=0.7)
    move_valid = np.array(moves[:8])
    before = move_valid.copy()
    result = moves_between(accepted, move_valid)
    for d, (di, dj) in enumerate(DIRECTIONS.tolist()):
        for i, j in np.ndindex(accepted.shape):
            a, b = i + di, j + dj
            expected = move_valid[d, i, j] and accepted[i, j]
            expected = expected and inside(accepted, a, b) and accepted[a, b]
            assert result[d, i, j] == expected
    assert (move_valid == before).all()


def test_no_corner_cutting_needs_both_cells_a_diagonal_passes_and_leaves_straight_moves():
    accepted, *moves = random_masks(9, density=0.7)
    move_ok = np.array(moves[:8])
    before = move_ok.copy()
    result = forbid_corner_cutting(move_ok, accepted)
    for d, (di, dj) in enumerate(DIRECTIONS.tolist()):
        for i, j in np.ndindex(accepted.shape):
            expected = move_ok[d, i, j]
            if di and dj:
                for a, b in ((i + di, j), (i, j + dj)):
                    expected = expected and inside(accepted, a, b) and accepted[a, b]
            assert result[d, i, j] == expected
    assert (move_ok == before).all()


# --- the validity grid, against OMPL cell by cell -----------------------------------------


class RadiiDiscChecker(DiscChecker):
    """DiscChecker with every batch query: free radii (the distance to the nearest disc) and
    the interior states of motions, answered as OMPL's motion validator would."""

    def free_radii(self, points: np.ndarray) -> np.ndarray:
        gaps = np.linalg.norm(points[:, None, :] - self.discs[None, :, :2], axis=2)
        gap = (gaps - self.discs[None, :, 2]).min(axis=1)
        return np.where(gap > 0, gap, -np.inf)

    def interior_motions_valid(self, starts, ends, segments: int) -> np.ndarray:
        fractions = np.arange(1, segments) / segments
        points = starts[:, None, :] + fractions[None, :, None] * (ends - starts)[:, None, :]
        return self.are_valid(points.reshape(-1, 2)).reshape(len(starts), -1).all(axis=1)


def disc_space_information(checker_class) -> ob.SpaceInformation:
    """[-2, 2.5] x [-1.5, 1.5] among discs, some between neighbouring cell centres."""
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, -2.0)
    bounds.setHigh(0, 2.5)
    bounds.setLow(1, -1.5)
    bounds.setHigh(1, 1.5)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    rng = np.random.default_rng(5)
    discs = np.column_stack([rng.uniform(-2, 2.5, 14), rng.uniform(-1.5, 1.5, 14)])
    discs = np.column_stack([discs, rng.uniform(0.02, 0.3, 14)])
    si.setStateValidityChecker(checker_class(si, discs))
    si.setStateValidityCheckingResolution(0.01)
    si.setup()
    return si


def test_free_radii_that_just_meet_do_not_certify_a_move():
    """Free radii are open: two that add up to exactly the move's length leave the point
    where they meet, here a point obstacle halfway between the two centres, to check."""
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0.0)
    bounds.setHigh(0, 2.0)
    bounds.setHigh(1, 1.0)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(RadiiDiscChecker(si, [(1.0, 0.5, 0.0)]))
    si.setStateValidityCheckingResolution(0.045)  # 10 segments: the halfway state is one
    si.setup()
    spec = GridSpec.from_space(space, 1.0)
    a, b = si.allocState(), si.allocState()
    (a[0], a[1]), (b[0], b[1]) = spec.centre(0, 0), spec.centre(1, 0)
    assert si.isValid(a) and si.isValid(b) and not si.checkMotion(a, b)
    validity = compute_grid_validity(si, spec, lambda: False)
    assert not validity.move_valid[0, 0, 0] and not validity.move_valid[2, 1, 0]
    assert (validity.certified_moves, validity.checked_moves) == (0, 1)


@pytest.mark.parametrize("checker_class", [DiscChecker, RadiiDiscChecker])
def test_grid_validity_is_is_valid_per_cell_and_check_motion_per_move(checker_class):
    si = disc_space_information(checker_class)
    spec = GridSpec.from_space(si.getStateSpace(), 0.25)
    validity = compute_grid_validity(si, spec, lambda: False)
    assert validity is not None and validity.spec is spec
    a, b = si.allocState(), si.allocState()
    nx, ny = spec.shape
    moves_between_valid = 0
    for i, j in np.ndindex(nx, ny):
        a[0], a[1] = spec.centre(i, j)
        assert validity.cell_valid[i, j] == si.isValid(a)
        for d, (di, dj) in enumerate(DIRECTIONS.tolist()):
            ti, tj = i + di, j + dj
            if not (0 <= ti < nx and 0 <= tj < ny):
                assert not validity.move_valid[d, i, j]
                continue
            b[0], b[1] = spec.centre(ti, tj)
            both = si.isValid(a) and si.isValid(b)
            moves_between_valid += both
            assert validity.move_valid[d, i, j] == (both and si.checkMotion(a, b)), (i, j, d)
    assert validity.move_valid.dtype == bool and validity.cell_valid.dtype == bool
    assert not validity.move_valid.all() and validity.move_valid.any()
    # Every move between valid cells is decided once, by the radii or by the checker.
    assert validity.certified_moves + validity.checked_moves == moves_between_valid // 2
    if checker_class is RadiiDiscChecker:
        assert validity.certified_moves > 0 and validity.checked_moves > 0
    else:
        assert validity.certified_moves == 0


@pytest.mark.parametrize("checker_class", [DiscChecker, RadiiDiscChecker])
def test_a_stop_request_at_any_stage_gives_no_grid(checker_class):
    si = disc_space_information(checker_class)
    spec = GridSpec.from_space(si.getStateSpace(), 0.25)
    polls = []

    def stop_at(n: int):
        def should_stop() -> bool:
            polls.append(n)
            return polls.count(n) > n

        return should_stop

    assert compute_grid_validity(si, spec, stop_at(0)) is None
    assert compute_grid_validity(si, spec, stop_at(1)) is None  # the cells done, not the moves
    finished = compute_grid_validity(si, spec, stop_at(100))
    assert finished is not None and polls.count(1) == 2


class HalfPlaneChecker(ob.StateValidityChecker):
    """Valid where x + 0.001 y < 0.0155: batch answers, fast enough for a grid of several
    blocks of cells."""

    def isValid(self, state: ob.State) -> bool:
        return bool(self.are_valid(np.array([[state[0], state[1]]]))[0])

    def are_valid(self, points: np.ndarray) -> np.ndarray:
        return points[:, 0] + 0.001 * points[:, 1] < 0.0155

    def free_radii(self, points: np.ndarray) -> np.ndarray:
        gap = (0.0155 - points[:, 0] - 0.001 * points[:, 1]) / math.hypot(1.0, 0.001)
        return np.where(gap > 0, gap, -np.inf)


def test_a_grid_of_several_blocks_of_cells_has_each_cells_own_answer():
    """More cells than one free-radius call asks for (200,000): rows of blocks."""
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, 0.0)
    bounds.setHigh(0, 0.02)
    bounds.setLow(1, 0.0)
    bounds.setHigh(1, 2_000.01)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(HalfPlaneChecker(si))
    si.setup()
    spec = GridSpec.from_space(space, 0.01)
    assert spec.shape == (2, 200_001)  # a block per row
    validity = compute_grid_validity(si, spec, lambda: False)
    centres = spec.cell_centres()
    expected = centres[..., 0] + 0.001 * centres[..., 1] < 0.0155
    assert (validity.cell_valid == expected).all()
    assert validity.cell_valid.sum(axis=1).tolist() == [1050, 50]
