"""GridSpec's cell geometry, against references computed in the test: the whole cells that
fit each axis, their centres, the cell of every point, and the resolutions refused."""

from __future__ import annotations

import itertools
import math
from decimal import Decimal

import numpy as np
import pytest
from ompl import base as ob

from gridplan_ompl import GridplanInputError
from gridplan_ompl.grid import GridSpec
from gridplan_ompl.grid.spec import MAX_CELLS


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
