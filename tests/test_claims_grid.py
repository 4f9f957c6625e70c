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
from gridplan_ompl.grid import GridSpec, ValidityGrid
from gridplan_ompl.grid.directions import (
    DIRECTIONS,
    FORWARD,
    MOVE_ALONG,
    MOVE_COSTS,
    OPPOSITE,
    node_offsets,
)
from gridplan_ompl.grid.moves import (
    ANY_MOVE,
    NO_CORNER_CUTTING,
    accept_cells,
    allow_moves,
    footprint_offsets,
    moves_to_decide,
)
from gridplan_ompl.grid.spec import MAX_CELLS
from gridplan_ompl.grid.validity import (
    INVALID,
    UNKNOWN,
    VALID,
    build,
    decide_cells,
    decide_motions,
)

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


def footprint_accepted(valid: np.ndarray, radius: float) -> np.ndarray:
    """``accept_cells`` over a whole grid of cell validity."""
    cells = np.where(valid, VALID, INVALID).astype(np.uint8).reshape(-1)
    accepted = np.zeros(valid.size, dtype=np.bool_)
    nx, ny = valid.shape
    accept_cells(cells, nx, ny, (0, nx, 0, ny), footprint_offsets(radius), accepted)
    return accepted.reshape(valid.shape)


def allowed(accepted: np.ndarray, motion_valid: np.ndarray, rule: int, rectangle=None):
    """``allow_moves`` over ``rectangle`` (default the whole grid): (8, nx, ny) bool."""
    nx, ny = accepted.shape
    bits = motion_valid.reshape(8, -1).astype(np.uint8) << np.arange(8, dtype=np.uint8)[:, None]
    motions = np.bitwise_or.reduce(bits, axis=0).astype(np.uint8)
    moves = np.zeros(nx * ny, dtype=np.uint8)
    allow_moves(accepted.reshape(-1), motions, nx, ny, rectangle or (0, nx, 0, ny), rule, moves)
    return (
        ((moves[None, :] >> np.arange(8, dtype=np.uint8)[:, None]) & 1)
        .astype(bool)
        .reshape(8, nx, ny)
    )


def test_the_move_along_each_sign_pair_is_that_direction():
    for d, (di, dj) in enumerate(DIRECTIONS.tolist()):
        assert MOVE_ALONG[di + 1, dj + 1] == d
    assert MOVE_ALONG[1, 1] == -1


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
        assert (footprint_accepted(valid, radius) == expected).all()
    offsets = footprint_offsets(radius)
    assert offsets[0].tolist() == [0, 0]  # its own cell first: the quickest to fail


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


@pytest.mark.parametrize("rule", [ANY_MOVE, NO_CORNER_CUTTING])
def test_allowed_moves_are_valid_motions_between_accepted_cells_by_the_rule(rule):
    accepted, *moves = random_masks(9, density=0.7)
    motion_valid = np.array(moves[:8])
    result = allowed(accepted, motion_valid, rule)
    for d, (di, dj) in enumerate(DIRECTIONS.tolist()):
        for i, j in np.ndindex(accepted.shape):
            a, b = i + di, j + dj
            expected = motion_valid[d, i, j] and accepted[i, j]
            expected = expected and inside(accepted, a, b) and accepted[a, b]
            if rule == NO_CORNER_CUTTING and di and dj:
                expected = expected and accepted[a, j] and accepted[i, b]
            assert result[d, i, j] == expected, (d, i, j)


def test_moves_computed_tile_by_tile_equal_the_whole_grid_s():
    accepted, *moves = random_masks(9, shape=(11, 10), density=0.7)
    motion_valid = np.array(moves[:8])
    whole = allowed(accepted, motion_valid, NO_CORNER_CUTTING)
    for i0, j0 in itertools.product(range(0, 11, 3), range(0, 10, 4)):
        tile = (i0, min(i0 + 3, 11), j0, min(j0 + 4, 10))
        piece = allowed(accepted, motion_valid, NO_CORNER_CUTTING, tile)
        np.testing.assert_array_equal(
            piece[:, i0 : tile[1], j0 : tile[3]], whole[:, i0 : tile[1], j0 : tile[3]]
        )
        outside = np.ones(accepted.shape, dtype=bool)
        outside[i0 : tile[1], j0 : tile[3]] = False
        assert not piece[:, outside].any()  # nothing written beyond the tile


def test_moves_to_decide_lists_each_undecided_allowed_motion_once():
    accepted = random_masks(1, shape=(8, 7), density=0.8)[0]
    nx, ny = accepted.shape
    # Decided both ways, as a validity grid records motions: a random half of them.
    decided = np.zeros(nx * ny, dtype=np.uint8)
    rng = np.random.default_rng(2)
    for i, j in np.ndindex(nx, ny):
        for d in FORWARD:
            a, b = i + DIRECTIONS[d, 0], j + DIRECTIONS[d, 1]
            if inside(accepted, a, b) and rng.random() < 0.5:
                decided[i * ny + j] |= 1 << d
                decided[a * ny + b] |= 1 << OPPOSITE[d]
    rectangle = (1, 6, 2, 7)
    nodes, directions = moves_to_decide(
        accepted.reshape(-1), decided, nx, ny, rectangle, NO_CORNER_CUTTING
    )
    everything = allowed(accepted, np.ones((8, nx, ny), dtype=bool), NO_CORNER_CUTTING)
    motions = {
        frozenset({i * ny + j, (i + di) * ny + j + dj})
        for d, (di, dj) in enumerate(DIRECTIONS.tolist())
        for i in range(1, 6)
        for j in range(2, 7)
        if everything[d, i, j] and not (decided[i * ny + j] >> d) & 1
    }
    listed = [
        frozenset({n, n + DIRECTIONS[d, 0] * ny + DIRECTIONS[d, 1]})
        for n, d in zip(nodes.tolist(), directions.tolist(), strict=True)
    ]
    assert len(listed) == len(set(listed)) and set(listed) == motions and len(motions) > 20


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


def built(si: ob.SpaceInformation, spec: GridSpec) -> ValidityGrid:
    validity = ValidityGrid.undecided(spec)
    assert build(si, validity) and validity.complete
    return validity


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
    validity = built(si, spec)
    assert not validity.move_valid[0, 0, 0] and not validity.move_valid[2, 1, 0]
    assert (validity.certified_moves, validity.checked_moves) == (0, 1)


@pytest.mark.parametrize("checker_class", [DiscChecker, RadiiDiscChecker])
def test_grid_validity_is_is_valid_per_cell_and_check_motion_per_move(checker_class):
    si = disc_space_information(checker_class)
    spec = GridSpec.from_space(si.getStateSpace(), 0.25)
    validity = built(si, spec)
    assert validity.spec is spec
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
def test_a_build_stopped_at_any_poll_goes_on_to_the_same_grid(checker_class):
    si = disc_space_information(checker_class)
    spec = GridSpec.from_space(si.getStateSpace(), 0.25)
    whole = built(si, spec)
    counted: list[None] = []
    assert build(si, ValidityGrid.undecided(spec), lambda: counted.append(None) is not None)
    assert len(counted) >= 2  # the cells' radii, then the moves'
    for polls in range(len(counted)):
        asked = []

        def stop_at(asked=asked, polls=polls) -> bool:
            asked.append(None)
            return len(asked) > polls

        validity = ValidityGrid.undecided(spec)
        assert not build(si, validity, stop_at) and not validity.complete
        assert len(asked) == polls + 1
        assert build(si, validity)
        np.testing.assert_array_equal(validity.cells, whole.cells)
        np.testing.assert_array_equal(validity.move_valid, whole.move_valid)
        assert (validity.decided == whole.decided).all()


def test_cells_and_motions_decided_one_by_one_are_the_built_grid_s():
    si = disc_space_information(DiscChecker)
    spec = GridSpec.from_space(si.getStateSpace(), 0.25)
    whole = built(si, spec)
    validity = ValidityGrid.undecided(spec)
    nodes = np.arange(spec.cell_count)
    assert (validity.cells == UNKNOWN).all()
    nx, ny = spec.shape
    assert decide_cells(si, validity, (0, nx // 2, 0, ny)) and not validity.cells[-1]
    assert decide_cells(si, validity, (0, nx, 0, ny))
    np.testing.assert_array_equal(validity.cells, whole.cells)
    ny = spec.shape[1]
    i, j = np.divmod(nodes, ny)
    for d in FORWARD:
        di, dj = DIRECTIONS[d]
        inside_grid = (i + di >= 0) & (i + di < spec.shape[0]) & (j + dj >= 0) & (j + dj < ny)
        both = inside_grid.copy()
        both[inside_grid] &= (validity.cells[nodes[inside_grid]] == VALID) & (
            validity.cells[nodes[inside_grid] + di * ny + dj] == VALID
        )
        assert decide_motions(si, validity, nodes[both], np.full(both.sum(), d))
    np.testing.assert_array_equal(validity.move_valid, whole.move_valid)
    np.testing.assert_array_equal(validity.decided, whole.decided)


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
    validity = built(si, spec)
    centres = spec.cell_centres()
    expected = centres[..., 0] + 0.001 * centres[..., 1] < 0.0155
    assert (validity.cell_valid == expected).all()
    assert validity.cell_valid.sum(axis=1).tolist() == [1050, 50]
