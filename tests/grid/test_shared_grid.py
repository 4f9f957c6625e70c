"""What grid planners share: one validity grid per checker and resolution, released with
the checker; search arrays reused from one query to the next with the answers of fresh
ones (that a process compiling the kernels says so once: tests/planners/test_warm_up.py)."""

from __future__ import annotations

import gc
import weakref

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og

from gridplan_ompl import make_setup
from gridplan_ompl.planners import GridAStar, JumpAStar, ModifiedAStar
from gridplan_ompl.planners.shared import SharedGrid

from ..support.gridworld import array_setup, set_query

EXACT = ob.PlannerStatus.EXACT_SOLUTION


def test_planner_instances_on_one_setup_share_one_validity_grid():
    ss = make_setup(scenario="case2")
    si = ss.getSpaceInformation()
    model = si.getStateValidityChecker().model
    planners = [GridAStar(si), ModifiedAStar(si), JumpAStar(si), ModifiedAStar(si)]
    queries = []
    for planner in planners:
        ss.clear()
        ss.setPlanner(planner)
        before = model.fcl_queries
        assert ss.solve(10.0).getStatus() == EXACT
        queries.append(model.fcl_queries - before)
    grids = {id(planner.search_graph().validity) for planner in planners}
    assert len(grids) == 1
    # Each planner has its own move rule over it: its own graph.
    assert planners[1].search_graph() is not planners[2].search_graph()
    np.testing.assert_array_equal(
        planners[1].search_graph().move_ok, planners[3].search_graph().move_ok
    )
    # After the first, a solve asks FCL only about the start and goal states: their free
    # radii and their cells' certify the motions that join them.
    assert queries[0] > 50
    assert queries[1:] == [2, 2, 2]


def test_another_resolution_or_checker_gets_its_own_grid():
    ss = make_setup(scenario="case3")
    si = ss.getSpaceInformation()
    coarse, fine = ModifiedAStar(si, resolution=0.1), ModifiedAStar(si, resolution=0.05)
    other = make_setup(scenario="case3")
    elsewhere = ModifiedAStar(other.getSpaceInformation(), resolution=0.05)
    for setup, planner in ((ss, coarse), (ss, fine), (other, elsewhere)):
        setup.setPlanner(planner)
        assert setup.solve(10.0).getStatus() == EXACT
    grids = [p.search_graph().validity for p in (coarse, fine, elsewhere)]
    assert len({id(grid) for grid in grids}) == 3
    assert grids[0].spec.resolution == 0.1 and grids[1].spec.resolution == 0.05


def _solved_grid() -> weakref.ref:
    ss = make_setup(scenario="case3")
    planner = JumpAStar(ss.getSpaceInformation())
    ss.setPlanner(planner)
    assert ss.solve(10.0).getStatus() == EXACT
    return weakref.ref(planner.search_graph().validity)


def test_the_validity_grid_goes_with_its_setup():
    grid = _solved_grid()
    gc.collect()
    assert grid() is None


def test_a_checker_that_cannot_be_weakly_referenced_shares_one_grid_while_planners_hold_it():
    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 10.0)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    ss.setStateValidityChecker(ob.AllValidStateValidityChecker(si))  # a C++ checker
    start, goal = si.allocState(), si.allocState()
    start[0], start[1], goal[0], goal[1] = 0.25, 0.25, 9.75, 5.25
    ss.setStartAndGoalStates(start, goal)
    first, second = ModifiedAStar(si, resolution=0.5), ModifiedAStar(si, resolution=0.5)
    grids = []
    for planner in (first, second, first):
        ss.clear()
        ss.setPlanner(planner)
        assert ss.solve(5.0).getStatus() == EXACT
        grids.append(planner.search_graph().validity)
    assert grids[0] is grids[1] is grids[2]
    assert grids[0].cell_valid.any()
    # Another checker of that kind, set on the same setup, gets a grid of its own.
    ss.setStateValidityChecker(ob.AllValidStateValidityChecker(si))
    ss.clear()
    ss.setPlanner(first)
    assert ss.solve(5.0).getStatus() == EXACT
    assert first.search_graph().validity is not grids[0]


@pytest.mark.parametrize("planner_class", [GridAStar, ModifiedAStar, JumpAStar])
def test_reused_search_arrays_give_the_answers_of_fresh_ones(planner_class):
    rng = np.random.default_rng(4)
    free = rng.random((60, 45)) >= 0.3
    free[30, :] = False  # a wall, with the lower half unreachable for some queries
    cells = np.argwhere(free)
    queries = [tuple(map(tuple, cells[rng.choice(len(cells), 2, replace=False)])) for _ in range(8)]
    ss = array_setup(free, *queries[0])
    reused = planner_class(ss.getSpaceInformation(), resolution=1.0)
    ss.setPlanner(reused)
    statuses = set()
    for start, goal in queries:
        set_query(ss, start, goal)
        status = ss.solve(30.0).getStatus()
        fresh_ss = array_setup(free, start, goal)
        fresh = planner_class(fresh_ss.getSpaceInformation(), resolution=1.0)
        fresh_ss.setPlanner(fresh)
        assert fresh_ss.solve(30.0).getStatus() == status
        statuses.add(status)
        assert reused.stats.expanded == fresh.stats.expanded
        assert reused.stats.generated == fresh.stats.generated
        np.testing.assert_array_equal(reused.expanded_cells(), fresh.expanded_cells())
        assert len(reused.expanded_cells()) == reused.stats.expanded
        if status == EXACT:
            np.testing.assert_array_equal(reused.last_path, fresh.last_path)
    assert statuses == {EXACT, ob.PlannerStatus.INFEASIBLE}


def test_search_arrays_given_back_are_lent_again_reset_and_one_set_is_kept():
    ss = array_setup(np.ones((6, 5), dtype=bool), (0, 0), (5, 4))
    planner = GridAStar(ss.getSpaceInformation(), resolution=1.0)
    ss.setPlanner(planner)
    assert ss.solve(5.0).getStatus() == ob.PlannerStatus.EXACT_SOLUTION
    grid = SharedGrid(planner.search_graph().validity, tile=8)
    first, second = grid.borrow_search(), grid.borrow_search()
    assert first is not second
    first.counters[:] = 7
    grid.return_search(first)
    grid.return_search(second)
    assert grid.idle_searches == [first]  # one idle set is enough
    again = grid.borrow_search()
    assert again is first and again.expanded == 0 and again.generated == 0
    assert grid.borrow_search() is not first
