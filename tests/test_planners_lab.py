"""The grid planners on the lab with real FCL: valid paths, the paper's cases, statuses,
stopping, cached validity (counted in checker queries), and ompl.tools.Benchmark."""

from __future__ import annotations

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og
from ompl import tools as ot

from gridplan_ompl import CollisionModel, FclValidityChecker, load_scenarios, make_setup
from gridplan_ompl.planners import (
    GridAStar,
    JumpAStar,
    JumpPointSearch,
    ModifiedAStar,
    ThetaStar,
)
from gridplan_ompl.trajectory.inputs import path_points

from .gridworld import dense

# Planners whose paths move from cell centre to neighbouring cell centre (JumpAStar's
# jumps also two cells).
PLANNERS = [GridAStar, ModifiedAStar, JumpAStar, JumpPointSearch]
ALL_PLANNERS = [*PLANNERS, ThetaStar]
EXACT = ob.PlannerStatus.EXACT_SOLUTION
CLOSET = (13.72, 8.27)  # free, but behind the closet's closed door


@pytest.mark.parametrize("case", ["case2", "case3"])
@pytest.mark.parametrize("planner_class", PLANNERS)
def test_lab_paths_are_valid_and_join_the_exact_start_and_goal(case, planner_class, lab_model):
    ss = make_setup(scenario=case)
    planner = planner_class(ss.getSpaceInformation(), resolution=0.05)
    ss.setPlanner(planner)
    assert ss.solve(10.0).getStatus() == EXACT
    path = ss.getSolutionPath()
    assert path.check()
    points = path_points(path)
    scenario = load_scenarios()[case]
    np.testing.assert_allclose(points[0], scenario.start)
    np.testing.assert_allclose(points[-1], scenario.goal)
    assert lab_model.are_valid(dense(points, 0.01)).all()
    # Between the exact endpoints, the path moves from cell centre to cell centre.
    centres = points[1:-1]
    steps = np.rint(np.abs(np.diff(centres, axis=0)) / 0.05).astype(int)
    allowed = {(1, 0), (0, 1), (1, 1)}
    if planner_class is JumpAStar:
        allowed |= {(2, 0), (0, 2), (2, 2)}
    assert {tuple(step) for step in steps} <= allowed
    # The start and goal (off the cell centres here) go straight to the second and
    # last-but-one cells of the search's path: the cells they were snapped to are not on it.
    spec = planner.search_graph().spec
    snapped = [spec.centre(*spec.cell_of(*point)) for point in (scenario.start, scenario.goal)]
    assert not any(np.allclose(centre, point) for centre in snapped for point in centres)
    assert planner.stats.path_steps == len(centres) + 1
    assert planner.stats.expanded > 0 and planner.stats.generated >= planner.stats.expanded


@pytest.mark.parametrize("case", ["case2", "case3"])
def test_jump_astar_expands_fewer_nodes_than_modified_astar_on_the_lab(case):
    ss = make_setup(scenario=case)
    si = ss.getSpaceInformation()
    counts = {}
    for planner_class in (ModifiedAStar, JumpAStar):
        planner = planner_class(si, resolution=0.05)
        ss.setPlanner(planner)
        assert ss.solve(10.0).getStatus() == EXACT
        counts[planner_class] = planner.stats.expanded
    assert counts[JumpAStar] < 0.55 * counts[ModifiedAStar]


@pytest.mark.parametrize("planner_class", ALL_PLANNERS)
def test_case1_start_inside_the_hexagonal_table_is_invalid_start(planner_class):
    ss = make_setup(scenario="case1")
    ss.setPlanner(planner_class(ss.getSpaceInformation()))
    assert ss.solve(5.0).getStatus() == ob.PlannerStatus.INVALID_START
    assert not ss.haveSolutionPath()


def test_goal_in_collision_is_invalid_goal():
    ss = make_setup(start=(1.6, 7.3), goal=(3.4, 4.8))
    ss.setPlanner(JumpAStar(ss.getSpaceInformation()))
    assert ss.solve(5.0).getStatus() == ob.PlannerStatus.INVALID_GOAL


class CountingChecker(FclValidityChecker):
    """The lab's FCL checker, counting the states it is asked about, alone or in batches."""

    def __init__(self, si: ob.SpaceInformation, model: CollisionModel) -> None:
        super().__init__(si, model)
        self.queries = 0

    def isValid(self, state: ob.State) -> bool:
        self.queries += 1
        return super().isValid(state)

    def are_valid(self, points: np.ndarray) -> np.ndarray:
        self.queries += len(points)
        return super().are_valid(points)

    def free_radii(self, points: np.ndarray) -> np.ndarray:
        self.queries += len(points)
        return super().free_radii(points)

    def interior_motions_valid(
        self, starts: np.ndarray, ends: np.ndarray, segments: int
    ) -> np.ndarray:
        self.queries += len(starts) * max(segments - 1, 0)
        return super().interior_motions_valid(starts, ends, segments)


def counting_setup(**query) -> tuple[og.SimpleSetup, CountingChecker]:
    ss = make_setup(**query)
    si = ss.getSpaceInformation()
    checker = CountingChecker(si, si.getStateValidityChecker().model)
    ss.setStateValidityChecker(checker)
    return ss, checker


@pytest.mark.parametrize("planner_class", ALL_PLANNERS)
def test_unreachable_goal_is_infeasible_after_expanding_each_reachable_cell_once(
    planner_class, lab_model
):
    assert lab_model.is_valid(*CLOSET)
    ss = make_setup(start=(1.6, 7.3), goal=CLOSET)
    planner = planner_class(ss.getSpaceInformation())
    ss.setPlanner(planner)
    assert ss.solve(30.0).getStatus() == ob.PlannerStatus.INFEASIBLE
    expanded = planner.expanded_cells()
    assert planner.stats.expanded == len(expanded) == len(np.unique(expanded, axis=0))
    assert 0 < len(expanded) < planner.search_graph().accepted.sum()  # the closet is never reached
    assert np.linalg.norm(expanded - np.array(CLOSET), axis=1).min() > 0.5  # behind its door


def test_setup_builds_the_grid_before_the_time_limit_starts():
    ss, checker = counting_setup(scenario="case2")
    planner = ModifiedAStar(ss.getSpaceInformation(), resolution=0.05)
    ss.setPlanner(planner)
    ss.setup()
    built = checker.queries
    assert built > 290 * 182  # every cell centre of the 5 cm grid, and then some moves
    status = ss.solve(ob.PlannerTerminationCondition(lambda: True))
    # The solve met its stop request before the search, not in the grid: it asked the
    # checker only about its start and goal.
    assert status.getStatus() == ob.PlannerStatus.TIMEOUT
    assert planner.stats.expanded == 0
    assert 0 < checker.queries - built < 30  # the ends, their cells and their free radii


def test_a_grid_build_cut_short_keeps_what_it_built_and_goes_on_from_there():
    ss, checker = counting_setup(scenario="case2")
    si = ss.getSpaceInformation()
    planner = ModifiedAStar(si, resolution=0.01)  # 1450 x 910 cells, in blocks of 219 rows
    ss.setPlanner(planner)
    ss.setup()
    whole = checker.queries
    # A new checker after setup: the first solve builds its grid, and is cut short once
    # it has finished a block of rows.
    _, fresh = counting_setup(scenario="case2")
    ss.setStateValidityChecker(fresh)

    def stop_after_a_block() -> bool:
        graph = planner.search_graph()
        return graph is not None and graph.validity.built_rows > 0

    status = ss.solve(ob.PlannerTerminationCondition(stop_after_a_block))
    assert status.getStatus() == ob.PlannerStatus.TIMEOUT
    validity = planner.search_graph().validity
    assert 0 < validity.built_rows < 1450 and fresh.queries < whole / 2
    # The next solve goes on from there: at most the block it was in is asked again.
    assert ss.solve(60.0).getStatus() == EXACT
    assert validity.complete and whole <= fresh.queries < whole + 219 * 910


def test_valid_start_with_an_invalid_cell_centre_connects_to_a_neighbouring_centre(lab_model):
    start = (9.0 - 0.178, 3.52)  # 1 mm clear of the interior wall; its cell centre is not
    assert lab_model.is_valid(*start) and not lab_model.is_valid(8.825, 3.525)
    ss = make_setup(start=start, goal=(6.0, 3.0))
    ss.setPlanner(ModifiedAStar(ss.getSpaceInformation(), resolution=0.05))
    assert ss.solve(5.0).getStatus() == EXACT
    points = path_points(ss.getSolutionPath())
    np.testing.assert_allclose(points[0], start)
    # The path leaves by a neighbouring cell (or the one after it, straight away).
    assert np.abs(points[1] - np.array([8.825, 3.525])).max() <= 0.1 + 1e-9
    assert not np.allclose(points[1], (8.825, 3.525))
    assert ss.getSolutionPath().check()


def checked_cell(si, graph, point, towards_cell):
    """The cell a start (``towards_cell``) or goal at ``point`` joins, asking only
    ``si.checkMotion``: its own cell, else the nearest neighbouring one, by cell index
    among equally near ones."""
    spec, (x, y) = graph.spec, point
    home = spec.cell_of(x, y)
    candidates = sorted(
        (np.hypot(cx - x, cy - y), (di, dj) != (0, 0), i, j)
        for di in (-1, 0, 1)
        for dj in (-1, 0, 1)
        for i, j in [(home[0] + di, home[1] + dj)]
        if 0 <= i < spec.shape[0] and 0 <= j < spec.shape[1] and graph.accepted[i, j]
        for cx, cy in [spec.centre(i, j)]
    )
    state, centre = si.allocState(), si.allocState()
    state[0], state[1] = x, y
    for _, _, i, j in candidates:
        centre[0], centre[1] = spec.centre(i, j)
        if si.checkMotion(state, centre) if towards_cell else si.checkMotion(centre, state):
            return (i, j)
    return None


@pytest.mark.parametrize("resolution", [0.05, 0.2])
def test_start_and_goal_join_the_cells_check_motion_alone_would_choose(
    resolution, lab_world, lab_model
):
    ss = make_setup(scenario="case2")
    si = ss.getSpaceInformation()
    planner = ModifiedAStar(si, resolution=resolution)
    ss.setPlanner(planner)
    assert ss.solve(10.0).getStatus() == EXACT
    graph, model = planner.search_graph(), si.getStateValidityChecker().model
    points = np.random.default_rng(3).uniform(*lab_world.bounds, size=(6000, 2))
    radii = lab_model.free_radii(points)
    # Valid states near the surfaces, where the free radii certify only some motions.
    near = points[(radii >= 0) & (radii < 0.03)][:150]
    assert len(near) == 150
    state = si.allocState()
    asked_fcl = []
    for towards_cell in (True, False):
        for point in near:
            state[0], state[1] = point
            before = model.fcl_queries
            cell = planner._connect(graph, state, towards_cell)
            asked_fcl.append(model.fcl_queries > before)
            assert cell == checked_cell(si, graph, point, towards_cell), point
    assert 0 < sum(asked_fcl) < len(asked_fcl)  # both certified and checked motions


def test_validity_grid_is_reused_across_clear_and_rebuilt_for_a_new_checker():
    ss, checker = counting_setup(scenario="case3")
    si = ss.getSpaceInformation()
    planner = JumpAStar(si)
    ss.setPlanner(planner)
    ss.solve(5.0)
    cells = planner.search_graph().accepted.size
    first = (checker.queries, planner.stats.expanded, ss.getSolutionPath().length())
    assert first[0] >= cells  # every cell centre, then the moves between valid ones
    ss.clear()
    ss.solve(5.0)
    again = (checker.queries - first[0], planner.stats.expanded, ss.getSolutionPath().length())
    assert again[1:] == first[1:]
    assert again[0] < 100  # the start and goal and their links to cell centres
    _, inflated_checker = counting_setup(scenario="case3", safety_margin=0.15)
    ss.setStateValidityChecker(inflated_checker)
    ss.clear()
    ss.solve(5.0)
    assert inflated_checker.queries >= cells
    assert ss.getSolutionPath().length() > first[2]


def test_ompl_benchmark_runs_the_grid_planners_beside_rrtconnect():
    ss = make_setup(scenario="case3")
    si = ss.getSpaceInformation()
    benchmark = ot.Benchmark(ss, "grid planners on case3")
    for planner in (GridAStar(si), ModifiedAStar(si), JumpAStar(si), og.RRTConnect(si)):
        benchmark.addPlanner(planner)
    request = ot.Request(5.0, 1024.0, 5)
    request.displayProgress = False
    request.saveConsoleOutput = False  # it would write a .console file into the cwd
    benchmark.benchmark(request)
    experiment = benchmark.getRecordedExperimentData()
    names = [p.name for p in experiment.planners]
    assert len(names) == 4
    for planner in experiment.planners:
        assert len(planner.runs) == 5
        if "RRTConnect" not in planner.name:
            assert all(run["solved BOOLEAN"] == "1" for run in planner.runs), planner.name
