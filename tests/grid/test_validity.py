"""The validity grid as OMPL's own ``isValid`` / ``checkMotion`` cell by cell (disc
checkers, builds stopped at any poll, cells and motions decided one by one, several blocks
of cells); and on the lab against FCL and OMPL state by state: grid validity from free
radii, the free radii themselves, and how few queries still reach FCL."""

from __future__ import annotations

import math

import numpy as np
import pytest
from ompl import base as ob

from gridplan_ompl import GridplanInputError
from gridplan_ompl.collision import FclValidityChecker
from gridplan_ompl.grid import GridSpec, ValidityGrid
from gridplan_ompl.grid.directions import (
    DIRECTIONS,
    FORWARD,
)
from gridplan_ompl.grid.validity import (
    UNKNOWN,
    VALID,
    build,
    decide_cells,
    decide_motions,
)
from gridplan_ompl.problem import MOTION_CHECK_STEP

from ..support.spaces import DiscChecker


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


class PerStateChecker(ob.StateValidityChecker):
    """The same model through OMPL's one-state interface only (no batch queries)."""

    def __init__(self, si, model):
        super().__init__(si)
        self.model = model

    def isValid(self, state):
        return self.model.is_valid(state[0], state[1])


def window_si(model, low, high, checker_class):
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    for axis in range(2):
        bounds.setLow(axis, low[axis])
        bounds.setHigh(axis, high[axis])
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(checker_class(si, model))
    si.setStateValidityCheckingResolution(MOTION_CHECK_STEP / space.getMaximumExtent())
    si.setup()
    return si


def compute_grid_validity(si: ob.SpaceInformation, spec: GridSpec) -> ValidityGrid:
    validity = ValidityGrid.undecided(spec)
    assert build(si, validity)
    return validity


@pytest.mark.parametrize(
    ("low", "high", "resolution"),
    [
        ((7.8, 0.2), (10.2, 2.6), 0.05),  # the interior doorway and the south wall
        ((5.2, 4.0), (7.8, 6.0), 0.025),  # under table A, between its legs
        ((2.2, 4.4), (2.8, 5.2), 0.01),  # a corner of the hexagonal table
    ],
)
def test_grid_validity_equals_ompls_state_by_state_checks(lab_model, low, high, resolution):
    spec = GridSpec.from_bounds(low, high, resolution)
    fast = compute_grid_validity(window_si(lab_model, low, high, FclValidityChecker), spec)
    slow = compute_grid_validity(window_si(lab_model, low, high, PerStateChecker), spec)
    np.testing.assert_array_equal(fast.cell_valid, slow.cell_valid)
    np.testing.assert_array_equal(fast.move_valid, slow.move_valid)
    assert fast.cell_valid.any() and not fast.cell_valid.all()
    moves = fast.move_valid[:, fast.cell_valid]
    assert moves.any() and not moves.all()
    # The per-state path has no radii: it checks every move; the fast one hardly any.
    assert slow.certified_moves == 0 and slow.checked_moves > 0
    assert fast.checked_moves < fast.certified_moves / 10


def test_free_radii_are_fcls_clearance_less_the_margin(lab_model, lab_world):
    rng = np.random.default_rng(11)
    (x0, y0), (x1, y1) = lab_world.bounds
    points = rng.uniform([x0, y0], [x1, y1], size=(20000, 2))
    radii = lab_model.free_radii(points)
    np.testing.assert_array_equal(radii >= 0, [lab_model.is_valid(x, y) for x, y in points])
    near = np.flatnonzero((radii > 0) & (radii < 0.09))[:300]
    assert len(near) == 300
    clearance = np.array([lab_model.clearance(*points[k]) for k in near])
    # FCL's distances run up to 1e-4 m long at vertical edges.
    np.testing.assert_allclose(radii[near], clearance - 1e-3, atol=1.5e-4)


def test_every_position_within_a_free_radius_is_valid(lab_model, lab_world):
    rng = np.random.default_rng(12)
    (x0, y0), (x1, y1) = lab_world.bounds
    points = rng.uniform([x0, y0], [x1, y1], size=(20000, 2))
    radii = lab_model.free_radii(points)
    chosen = np.flatnonzero(radii > 0)[:3000]
    angle = rng.uniform(0, 2 * np.pi, len(chosen))
    moved = points[chosen] + 0.999 * radii[chosen, None] * np.stack(
        [np.cos(angle), np.sin(angle)], axis=1
    )
    assert all(lab_model.is_valid(x, y) for x, y in moved)


def test_fcl_decides_only_positions_within_a_millimetre_of_contact(lab_model, lab_world):
    spec = GridSpec.from_bounds(*lab_world.bounds, 0.01)
    si = window_si(lab_model, *lab_world.bounds, FclValidityChecker)
    before = lab_model.fcl_queries
    validity = compute_grid_validity(si, spec)
    fcl_queries = lab_model.fcl_queries - before
    moves = validity.certified_moves + validity.checked_moves
    # 1.3 M cells and 3.2 M moves between valid cells at 1 cm: a few thousand reach FCL
    # (a fallback to the rasters or to FCL for every cell would be hundreds of times more).
    assert spec.cell_count > 1_000_000 and moves > 3_000_000
    assert fcl_queries < spec.cell_count / 200
    assert validity.checked_moves < moves / 200


class ShortRadiiChecker(PerStateChecker):
    def free_radii(self, points):
        return np.zeros(len(points) - 1)


def test_a_checker_returning_the_wrong_number_of_radii_is_an_error(lab_model):
    si = window_si(lab_model, (1.0, 1.0), (2.0, 2.0), ShortRadiiChecker)
    spec = GridSpec.from_bounds((1.0, 1.0), (2.0, 2.0), 0.1)
    with pytest.raises(GridplanInputError, match=r"free_radii returned shape \(99,\) for 100"):
        compute_grid_validity(si, spec)
