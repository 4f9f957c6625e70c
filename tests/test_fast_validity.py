"""The fast validity paths on the lab against FCL and OMPL state by state: grid validity
from free radii, the free radii themselves, and how few queries still reach FCL."""

from __future__ import annotations

import numpy as np
import pytest
from ompl import base as ob

from gridplan_ompl import GridplanInputError
from gridplan_ompl.collision import FclValidityChecker
from gridplan_ompl.grid import GridSpec, ValidityGrid
from gridplan_ompl.grid.validity import build
from gridplan_ompl.problem import MOTION_CHECK_STEP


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
