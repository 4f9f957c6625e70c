"""Validity grids kept on disk: a later process (here, a new checker with the same
content) loads the grid instead of building it, with the same answers; a broken or
foreign file is rebuilt, never trusted; the folder stays under its size; and the cache
can be turned off."""

from __future__ import annotations

import numpy as np
import pytest
from ompl import base as ob

from gridplan_ompl import ModifiedAStar, make_setup
from gridplan_ompl.cache import cache_folder
from gridplan_ompl.collision import OccupancyDiskModel, OccupancyGrid, OccupancyValidityChecker
from gridplan_ompl.grid import cache as grid_cache

EXACT = ob.PlannerStatus.EXACT_SOLUTION


class Counting(OccupancyValidityChecker):
    """The disk test, counting the states and motions its batch queries are asked about."""

    def __init__(self, si, model) -> None:
        super().__init__(si, model)
        self.asked = 0

    def are_valid(self, points):
        self.asked += len(points)
        return super().are_valid(points)

    def free_radii(self, points):
        self.asked += len(points)
        return super().free_radii(points)

    def interior_motions_valid(self, starts, ends, segments):
        self.asked += len(starts)
        return super().interior_motions_valid(starts, ends, segments)


@pytest.fixture
def cache_on(monkeypatch, tmp_path):
    monkeypatch.delenv("GRIDPLAN_NO_CACHE")
    monkeypatch.setenv("GRIDPLAN_CACHE_DIR", str(tmp_path))
    return tmp_path


def planned(blocked: np.ndarray, radius: float = 0.2):
    """ModifiedAStar across a map of ``blocked`` cells (10 cm) with a new checker."""
    grid = OccupancyGrid(blocked, (0.0, 0.0), 0.1)
    model = OccupancyDiskModel(grid, radius)
    nx, ny = blocked.shape
    ss = make_setup(start=(0.25, 0.25), goal=(nx * 0.1 - 0.25, ny * 0.1 - 0.25), world=None)
    si = ss.getSpaceInformation()
    bounds = si.getStateSpace().getBounds()
    for axis, extent in enumerate((nx * 0.1, ny * 0.1)):
        bounds.setLow(axis, 0.0)
        bounds.setHigh(axis, extent)
    si.getStateSpace().setBounds(bounds)
    checker = Counting(si, model)
    ss.setStateValidityChecker(checker)
    planner = ModifiedAStar(si, resolution=0.1)
    ss.setPlanner(planner)
    status = ss.solve(10.0).getStatus()
    return status, planner, checker


def blocked_map(seed: int = 0) -> np.ndarray:
    blocked = np.random.default_rng(seed).random((60, 40)) < 0.15
    blocked[:5, :5] = blocked[-5:, -5:] = False
    return blocked


def test_a_grid_built_once_is_loaded_by_a_later_checker_with_the_same_content(cache_on):
    first_status, first, first_checker = planned(blocked_map())
    assert first_checker.asked > 2400  # the grid's 2,400 cells and their moves
    assert len(list(cache_folder("grids").glob("*.npz"))) == 1
    status, later, checker = planned(blocked_map())
    assert checker.asked < 30  # the start's and goal's own checks: the grid was loaded
    assert status == first_status
    assert later.stats.expanded == first.stats.expanded
    np.testing.assert_array_equal(later.last_path, first.last_path)
    for name in ("cells", "motions", "decided"):
        np.testing.assert_array_equal(
            getattr(later.search_graph().validity, name),
            getattr(first.search_graph().validity, name),
        )
    # Another map, or another robot radius, is another grid.
    assert planned(blocked_map(1))[2].asked > 2400
    assert planned(blocked_map(), radius=0.25)[2].asked > 2400
    assert len(list(cache_folder("grids").glob("*.npz"))) == 3


@pytest.mark.parametrize("fault", ["garbage", "truncated", "foreign"])
def test_a_broken_or_foreign_file_is_rebuilt_never_trusted(cache_on, fault):
    _, first, _ = planned(blocked_map())
    (kept,) = cache_folder("grids").glob("*.npz")
    planned(blocked_map(1))
    other = next(path for path in cache_folder("grids").glob("*.npz") if path != kept)
    data = kept.read_bytes()
    kept.write_bytes(
        {
            "garbage": b"not a grid",
            "truncated": data[: len(data) // 2],
            "foreign": other.read_bytes(),
        }[fault]
    )
    _, again, checker = planned(blocked_map())
    assert checker.asked > 2400  # built anew
    np.testing.assert_array_equal(
        again.search_graph().validity.motions, first.search_graph().validity.motions
    )
    assert kept.read_bytes() == data  # and kept again, whole


def test_the_folder_is_kept_under_its_size_by_removing_the_least_recently_used(
    cache_on, monkeypatch
):
    planned(blocked_map(0))
    (one,) = cache_folder("grids").glob("*.npz")
    monkeypatch.setattr(grid_cache, "MAX_BYTES", int(2.5 * one.stat().st_size))
    planned(blocked_map(1))
    planned(blocked_map(0))  # loaded: used again, so the newest
    planned(blocked_map(2))
    kept = list(cache_folder("grids").glob("*.npz"))
    assert len(kept) == 2 and one in kept


def test_no_cache_neither_reads_nor_writes(cache_on, monkeypatch):
    planned(blocked_map())
    monkeypatch.setenv("GRIDPLAN_NO_CACHE", "1")
    assert planned(blocked_map())[2].asked > 2400
    planned(blocked_map(1))
    assert len(list(cache_folder("grids").glob("*.npz"))) == 1
