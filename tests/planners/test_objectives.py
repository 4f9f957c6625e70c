"""The problem definition's objective, as the grid planners read it: the clearance objective
optimised exactly on the graph (against scipy's Dijkstra on the same weighted graph),
weighted sums, the reported cost, bounded-suboptimal weighted search, and what is refused."""

from __future__ import annotations

import math

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from gridplan_ompl import (
    ClearanceObjective,
    GridAStar,
    GridplanInputError,
    JumpAStar,
    JumpPointSearch,
    ModifiedAStar,
    ThetaStar,
)
from gridplan_ompl.collision import OccupancyDiskModel
from gridplan_ompl.grid.directions import DIRECTIONS

from .occupancy_maps import RESOLUTION, centre, map_setup, open_setup, set_ends

EXACT = ob.PlannerStatus.EXACT_SOLUTION
# A diagonal move of the grid: the integration step at which it weighs moves exactly.
DIAGONAL = math.sqrt(2.0) * RESOLUTION


def room(seed: int) -> np.ndarray:
    """A 40 x 30 room of scattered blocks with free corners."""
    rng = np.random.default_rng(seed)
    blocked = np.zeros((40, 30), dtype=bool)
    for _ in range(12):
        i, j = rng.integers(3, 37), rng.integers(3, 27)
        blocked[i : i + rng.integers(1, 5), j : j + rng.integers(1, 4)] = True
    blocked[:4, :4] = blocked[-4:, -4:] = False
    return blocked


def dijkstra_cost(planner, objective, start, goal, corner_cutting: bool) -> float:
    """The least cost of the planner's cell graph under ``objective``'s motion costs, by
    scipy: every move its graph allows, each weighed as the objective's motionCost
    between the two cell centres (asked of the objective, state by state)."""
    graph = planner.search_graph()
    assert graph.complete
    move_ok, (nx, ny) = graph.move_ok, graph.spec.shape
    si = planner.getSpaceInformation()
    a, b = si.allocState(), si.allocState()
    rows, cols, weights = [], [], []
    for d, (di, dj) in enumerate(DIRECTIONS.tolist()):
        for i, j in zip(*np.nonzero(move_ok[d]), strict=True):
            (a[0], a[1]), (b[0], b[1]) = centre((i, j)), centre((i + di, j + dj))
            rows.append(i * ny + j)
            cols.append((i + di) * ny + j + dj)
            weights.append(objective.motionCost(a, b).value())
    matrix = coo_matrix((weights, (rows, cols)), shape=(nx * ny, nx * ny)).tocsr()
    costs = dijkstra(matrix, directed=True, indices=start[0] * ny + start[1])
    return float(costs[goal[0] * ny + goal[1]])


def solved_with(ss, planner, objective):
    ss.getProblemDefinition().setOptimizationObjective(objective)
    ss.setPlanner(planner)
    status = ss.solve(10.0).getStatus()
    return status, ss.getSolutionPath()


@pytest.mark.parametrize("planner_class", [GridAStar, ModifiedAStar])
@pytest.mark.parametrize("seed", range(3))
def test_the_clearance_objective_is_optimised_exactly_on_the_graph(planner_class, seed):
    ss = map_setup(room(seed))
    si = ss.getSpaceInformation()
    set_ends(ss, (1, 1), (38, 28))
    objective = ClearanceObjective(si, 0.6, 3.0, integration_step=DIAGONAL)
    planner = planner_class(si, resolution=RESOLUTION)
    status, path = solved_with(ss, planner, objective)
    assert status == EXACT
    best = dijkstra_cost(planner, objective, (1, 1), (38, 28), planner_class is GridAStar)
    assert path.cost(objective).value() == pytest.approx(best, rel=1e-12)
    assert planner.stats.cost == path.cost(objective).value()
    # The shortest path is never cheaper under the objective.
    shortest = planner_class(si, resolution=RESOLUTION)
    _, short = solved_with(ss, shortest, ob.PathLengthOptimizationObjective(si))
    assert short.length() <= path.length() + 1e-9
    assert short.cost(objective).value() >= best * (1 - 1e-12)


def min_clearance(path, si) -> float:
    checker = si.getStateValidityChecker()
    path.interpolate(200)
    return min(checker.clearance(path.getState(k)) for k in range(path.getStateCount()))


def test_the_clearance_objective_keeps_away_from_the_corner_the_shortest_path_grazes():
    blocked = np.zeros((40, 30), dtype=bool)
    blocked[15:25, 0:18] = True  # a block the way round must turn past
    ss = map_setup(blocked)
    si = ss.getSpaceInformation()
    set_ends(ss, (3, 3), (36, 3))
    objective = ClearanceObjective(si, 0.8, 3.0, integration_step=DIAGONAL)
    _, clear = solved_with(ss, ModifiedAStar(si, resolution=RESOLUTION), objective)
    clear_length, clear_clearance = clear.length(), min_clearance(clear, si)
    ss.clear()
    _, short = solved_with(
        ss, ModifiedAStar(si, resolution=RESOLUTION), ob.PathLengthOptimizationObjective(si)
    )
    assert short.length() < clear_length
    assert min_clearance(short, si) < 0.05 < 0.15 < clear_clearance


def test_jump_astar_on_the_clearance_objective_is_never_below_the_optimum():
    ss = map_setup(room(1))
    si = ss.getSpaceInformation()
    set_ends(ss, (1, 1), (38, 28))
    objective = ClearanceObjective(si, 0.6, 3.0, integration_step=DIAGONAL)
    planner = JumpAStar(si, resolution=RESOLUTION)
    status, path = solved_with(ss, planner, objective)
    best = dijkstra_cost(planner, objective, (1, 1), (38, 28), False)
    assert status == EXACT and best * (1 - 1e-12) <= path.cost(objective).value() < 1.1 * best


def test_a_weighted_sum_of_length_and_clearance_is_optimised_as_its_sum():
    ss = map_setup(room(2))
    si = ss.getSpaceInformation()
    set_ends(ss, (1, 1), (38, 28))
    combined = ob.MultiOptimizationObjective(si)
    combined.addObjective(ob.PathLengthOptimizationObjective(si), 5.0)
    combined.addObjective(ClearanceObjective(si, 0.6, 3.0, integration_step=DIAGONAL), 1.0)
    planner = ModifiedAStar(si, resolution=RESOLUTION)
    status, path = solved_with(ss, planner, combined)
    assert status == EXACT
    best = dijkstra_cost(planner, combined, (1, 1), (38, 28), False)
    assert path.cost(combined).value() == pytest.approx(best, rel=1e-12)


@pytest.mark.parametrize("weight", [1.5, 3.0])
def test_weighted_search_stays_within_its_bound_with_fewer_expansions(weight):
    ss = map_setup(room(0))
    si = ss.getSpaceInformation()
    set_ends(ss, (1, 1), (38, 28))
    objective = ClearanceObjective(si, 0.6, 3.0, integration_step=DIAGONAL)
    optimal = ModifiedAStar(si, resolution=RESOLUTION)
    _, best = solved_with(ss, optimal, objective)
    weighted = ModifiedAStar(si, resolution=RESOLUTION, weight=weight)
    status, path = solved_with(ss, weighted, objective)
    assert status == EXACT
    assert path.cost(objective).value() <= weight * best.cost(objective).value()
    assert weighted.stats.expanded < optimal.stats.expanded


def test_weight_one_is_the_optimal_search_exactly_and_below_one_is_refused():
    ss = map_setup(room(0))
    si = ss.getSpaceInformation()
    set_ends(ss, (1, 1), (38, 28))
    runs = []
    for planner in (JumpAStar(si, RESOLUTION), JumpAStar(si, RESOLUTION, weight=1.0)):
        ss.setPlanner(planner)
        assert ss.solve(10.0).getStatus() == EXACT
        runs.append((planner.stats.expanded, planner.last_path.tolist()))
    assert runs[0] == runs[1]
    with pytest.raises(GridplanInputError, match=r"weight 0.9 is below 1"):
        ModifiedAStar(si, weight=0.9)


class CurvatureObjective(ob.OptimizationObjective):
    def stateCost(self, state):
        return ob.Cost(0.0)

    def motionCost(self, a, b):
        return ob.Cost(1.0)


class InverseClearance(ob.StateCostIntegralObjective):
    def __init__(self, si):
        super().__init__(si, True)

    def stateCost(self, state):
        return ob.Cost(1.0)


@pytest.mark.parametrize(
    ("objective_class", "message"),
    [
        (CurvatureObjective, "cannot optimise objective CurvatureObjective exactly"),
        (InverseClearance, "whose stateCost OMPL's C++ never calls"),
    ],
)
def test_objectives_the_grid_cannot_weigh_are_refused_by_name(objective_class, message, capfd):
    assert message in _aborted_solve_log(capfd, objective_class, ModifiedAStar)


@pytest.mark.parametrize("planner_class", [JumpPointSearch, ThetaStar])
def test_planners_of_path_length_only_refuse_another_objective(planner_class, capfd):
    log = _aborted_solve_log(capfd, ClearanceObjective, planner_class)
    assert f"{planner_class.__name__} optimises path length only" in log


def _aborted_solve_log(capfd, objective_class, planner_class) -> str:
    """What OMPL's log says of a solve for ``objective_class`` that the planner aborts."""
    ss = open_setup()
    si = ss.getSpaceInformation()
    set_ends(ss, (2, 2), (28, 2))
    ss.getProblemDefinition().setOptimizationObjective(objective_class(si))
    ss.setPlanner(planner_class(si, resolution=RESOLUTION))
    capfd.readouterr()
    assert ss.solve(5.0).getStatus() == ob.PlannerStatus.ABORT
    return capfd.readouterr().err


def test_a_long_motion_past_an_obstacle_costs_what_passing_it_costs():
    blocked = np.zeros((40, 30), dtype=bool)
    blocked[18:22, 12:15] = True  # a block under the middle of the motion
    ss = map_setup(blocked)
    si = ss.getSpaceInformation()
    objective = ClearanceObjective(si, 0.6, 3.0, integration_step=DIAGONAL)
    a, middle, b = si.allocState(), si.allocState(), si.allocState()
    (a[0], a[1]), (middle[0], middle[1]), (b[0], b[1]) = (0.9, 1.7), (2.0, 1.7), (3.1, 1.7)
    cost = objective.motionCost(a, b).value()
    ends = [objective.stateCost(state).value() for state in (a, b)]
    assert ends == [1.0, 1.0]  # both ends beyond the inflation radius
    # The motion passes 0.2 m above the block, where the factor rises: its cost is more
    # than its length, and is the sum of its halves' (the same samples).
    assert cost > si.distance(a, b) * 1.2
    halves = objective.motionCost(a, middle).value() + objective.motionCost(middle, b).value()
    assert cost == pytest.approx(halves, rel=1e-12)


def test_a_grid_finer_than_the_objectives_integration_step_says_it_is_approximate(capfd):
    ss = map_setup(room(0))
    si = ss.getSpaceInformation()
    set_ends(ss, (1, 1), (38, 28))
    fine = ClearanceObjective(si, 0.6, 3.0, integration_step=RESOLUTION / 2)
    planner = ModifiedAStar(si, resolution=RESOLUTION)
    capfd.readouterr()
    status, path = solved_with(ss, planner, fine)
    assert status == EXACT
    assert "finer than the grid's diagonal moves" in capfd.readouterr().err
    # Its cost is the objective's own, a little above the graph's own measure.
    assert planner.stats.cost == path.cost(fine).value()
    coarse = ClearanceObjective(si, 0.6, 3.0, integration_step=DIAGONAL)
    assert path.cost(fine).value() != pytest.approx(path.cost(coarse).value(), rel=1e-9)
    capfd.readouterr()
    solved_with(ss, ModifiedAStar(si, resolution=RESOLUTION), coarse)
    assert "finer than" not in capfd.readouterr().err


def test_ompls_planners_optimise_the_same_clearance_objective():
    ss = map_setup(room(0))
    si = ss.getSpaceInformation()
    set_ends(ss, (1, 1), (38, 28))
    objective = ClearanceObjective(si, 0.6, 3.0, integration_step=DIAGONAL)
    ss.getProblemDefinition().setOptimizationObjective(objective)
    ss.setPlanner(og.RRTstar(si))
    assert ss.solve(0.5).getStatus() in (EXACT, ob.PlannerStatus.APPROXIMATE_SOLUTION)
    path = ss.getSolutionPath()
    # The cost OMPL's planner reports is the objective's, not the path's length.
    assert path.cost(objective).value() > path.length() * (1 + 1e-6)
    state = si.allocState()
    state[0], state[1] = centre((20, 15))
    factor = objective.stateCost(state).value()
    assert factor >= 1.0 and math.isfinite(factor)


def test_the_clearance_field_is_computed_in_setup_not_in_the_solves_time(monkeypatch):
    asked: list[int] = []
    original = OccupancyDiskModel.clearances

    def counting(self, points, up_to=math.inf):
        asked.append(len(points))
        return original(self, points, up_to)

    monkeypatch.setattr(OccupancyDiskModel, "clearances", counting)
    ss = map_setup(room(3))  # a checker of its own: a grid no other test has filled
    si = ss.getSpaceInformation()
    set_ends(ss, (1, 1), (38, 28))
    objective = ClearanceObjective(si, 0.6, 3.0, integration_step=DIAGONAL)
    ss.getProblemDefinition().setOptimizationObjective(objective)
    ss.setPlanner(ModifiedAStar(si, resolution=RESOLUTION))
    ss.setup()
    cells = 40 * 30
    assert sum(asked) >= cells  # every cell centre's clearance
    before = sum(asked)
    assert ss.solve(10.0).getStatus() == EXACT
    # The solve asks only about its path's points, for the cost it reports.
    assert 0 < sum(asked) - before < cells / 4
