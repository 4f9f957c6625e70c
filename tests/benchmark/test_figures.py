"""The study's figures show what they claim: a legend beside the lab (not over it), a view
zoomed to the paths, the robot's true footprint along a path, and every grid planner's
expanded cells drawn alike, as the squares they are."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PatchCollection, PathCollection
from matplotlib.image import AxesImage
from ompl import geometric as og
from ompl import tools as ot

from gridplan_ompl import (
    ClearanceObjective,
    GridAStar,
    JumpAStar,
    ModifiedAStar,
    ThetaStar,
    load_scenarios,
    make_setup,
)
from gridplan_ompl.benchmark import run_benchmark
from gridplan_ompl.benchmark.figures import FOOTPRINT_SPACING, expanded_figure, paths_figure
from gridplan_ompl.planners.objectives import cost_field
from gridplan_ompl.world import ZOOM_MARGIN, Scenario, load_world

from ..support.maps import write_corridor_map

OURS = ("GridAStar", "ModifiedAStar", "JumpAStar")


@pytest.fixture(scope="module")
def recorder(lab_world, turtlebot):
    ss = make_setup(scenario="case3", world=lab_world, robot=turtlebot)
    si = ss.getSpaceInformation()
    benchmark = ot.Benchmark(ss, "figures case3")
    for planner in (GridAStar(si), ModifiedAStar(si), JumpAStar(si), og.RRTConnect(si)):
        benchmark.addPlanner(planner)
    request = ot.Request(2.0, 1024.0, 1)
    request.displayProgress = False
    request.saveConsoleOutput = False
    return run_benchmark(benchmark, request, robot=turtlebot)


def _drawn(figure):
    canvas = FigureCanvasAgg(figure)
    canvas.draw()
    return canvas.get_renderer()


def _distance_to_polyline(points: np.ndarray, path: np.ndarray) -> np.ndarray:
    a, b = path[:-1], path[1:]
    ab = b - a
    t = np.clip(
        np.einsum("pkd,kd->pk", points[:, None] - a, ab) / np.einsum("kd,kd->k", ab, ab), 0, 1
    )
    nearest = a + t[..., None] * ab
    return np.linalg.norm(points[:, None] - nearest, axis=-1).min(axis=1)


def test_paths_figure_keeps_its_legend_off_the_lab_and_zooms_to_the_paths(
    recorder, lab_world, turtlebot
):
    figure = paths_figure(load_scenarios()["case3"], recorder, lab_world, turtlebot)
    renderer = _drawn(figure)
    (ax,) = figure.axes
    legend = (figure.legends or [ax.get_legend()])[0].get_window_extent(renderer)
    assert not legend.overlaps(ax.get_window_extent(renderer))
    shown = np.vstack(
        [
            *recorder.grid_paths.values(),
            *recorder.paths.values(),
            np.array([*load_scenarios()["case3"]]),
        ]
    )
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    low, high = shown.min(axis=0), shown.max(axis=0)
    assert x0 <= low[0] and y0 <= low[1] and high[0] <= x1 and high[1] <= y1
    # Zoomed: a margin around what is drawn (equal axes may widen one direction only).
    slack = 2 * ZOOM_MARGIN + 1e-9
    assert min(x1 - x0 - (high[0] - low[0]), y1 - y0 - (high[1] - low[1])) <= slack
    (floor_x0, floor_y0), (floor_x1, floor_y1) = lab_world.bounds
    assert (x1 - x0) * (y1 - y0) < 0.5 * (floor_x1 - floor_x0) * (floor_y1 - floor_y0)


def test_paths_figure_draws_the_robot_footprint_along_a_path(recorder, lab_world, turtlebot):
    figure = paths_figure(load_scenarios()["case3"], recorder, lab_world, turtlebot)
    (ax,) = figure.axes
    (footprints,) = [c for c in ax.collections if isinstance(c, PatchCollection)]
    circles = footprints.get_paths()
    name, path = next(iter(recorder.paths.items()))
    assert name in footprints.get_label()
    centres, radii = [], []
    for circle in circles:
        vertices = circle.vertices[:-1]
        centre = (vertices.max(axis=0) + vertices.min(axis=0)) / 2
        centres.append(centre)
        # A circle's path is Bezier curves, whose control points lie off the circle; its
        # extent is the circle's.
        radii.append((vertices.max(axis=0) - vertices.min(axis=0)) / 2)
    centres = np.array(centres)
    assert np.array(radii) == pytest.approx(turtlebot.radius, rel=1e-6)
    assert _distance_to_polyline(centres, path).max() < 1e-9
    assert centres[0] == pytest.approx(path[0]) and centres[-1] == pytest.approx(path[-1])
    length = np.linalg.norm(np.diff(path, axis=0), axis=1).sum()
    assert len(circles) == int(np.ceil(length / FOOTPRINT_SPACING)) + 1


def test_expanded_figure_draws_every_planners_cells_alike_as_squares(
    recorder, lab_world, turtlebot
):
    resolution = 0.05
    figure = expanded_figure(load_scenarios()["case3"], recorder, lab_world, turtlebot, resolution)
    assert [ax.get_title().split(",")[1].split(":")[0].strip() for ax in figure.axes] == list(OURS)
    for ax, name in zip(figure.axes, OURS, strict=True):
        assert not [c for c in ax.collections if isinstance(c, PathCollection)]  # no dots
        (image,) = [a for a in ax.get_children() if isinstance(a, AxesImage)]
        pixels = image.get_array()
        left, right, bottom, top = image.get_extent()
        # One image pixel per grid cell: each expanded cell is a square of the cell size.
        assert (right - left) / pixels.shape[1] == pytest.approx(resolution)
        assert (top - bottom) / pixels.shape[0] == pytest.approx(resolution)
        assert int(pixels.count()) == len(recorder.expanded_cells[name])
        rows, columns = np.nonzero(~np.ma.getmaskarray(pixels))
        centres = np.column_stack(
            [left + (columns + 0.5) * resolution, bottom + (rows + 0.5) * resolution]
        )
        expected = recorder.expanded_cells[name]
        assert sorted(map(tuple, np.round(centres, 6))) == sorted(map(tuple, np.round(expected, 6)))


@pytest.fixture(scope="module")
def partly_solved(tmp_path_factory, turtlebot):
    """A case on the corridor map that ModifiedAStar solves on a 5 cm grid, and JumpAStar
    and ThetaStar, on a 30 cm grid whose cells the start reaches none of, do not."""
    world = load_world(write_corridor_map(tmp_path_factory.mktemp("corridor")))
    scenario = Scenario("through", (-0.5, 2.5), (2.6, 2.5))
    ss = make_setup(scenario=scenario, world=world, robot=turtlebot)
    si = ss.getSpaceInformation()
    benchmark = ot.Benchmark(ss, "figures through")
    for planner in (
        ModifiedAStar(si, resolution=0.05),
        JumpAStar(si, resolution=0.3),
        ThetaStar(si, resolution=0.3),
    ):
        benchmark.addPlanner(planner)
    request = ot.Request(0.5, 1024.0, 2)
    request.displayProgress = False
    request.saveConsoleOutput = False
    return world, scenario, run_benchmark(benchmark, request)


def test_every_planner_is_in_the_paths_legend_with_no_solution_where_it_found_none(
    partly_solved, turtlebot
):
    world, scenario, recorder = partly_solved
    assert list(recorder.paths) == ["ModifiedAStar"]
    figure = paths_figure(scenario, recorder, world, turtlebot)
    labels = [text.get_text() for text in figure.legends[0].get_texts()]
    assert "ModifiedAStar" in labels
    assert "JumpAStar: no solution in 2 runs" in labels
    assert "ThetaStar: no solution in 2 runs" in labels
    assert labels[:2] == ["free", "occupied"]  # the map's cells, named


def test_expanded_figure_has_a_panel_for_every_grid_planner_that_ran(partly_solved, turtlebot):
    world, scenario, recorder = partly_solved
    figure = expanded_figure(scenario, recorder, world, turtlebot, 0.05)
    titles = [ax.get_title() for ax in figure.axes]
    assert titles[0].startswith("through, ModifiedAStar: ")
    assert titles[1:] == [
        f"through, {name}: 0 expanded cells, no solution in 2 runs"
        for name in ("JumpAStar", "ThetaStar")
    ]
    labels = [text.get_text() for text in figure.legends[0].get_texts()]
    assert {"free", "occupied", "path", "start", "goal"} <= set(labels)


def test_the_paths_figure_colours_an_objectives_cost_field_with_a_colour_bar(
    partly_solved, turtlebot
):
    world, scenario, recorder = partly_solved
    ss = make_setup(scenario=scenario, world=world, robot=turtlebot)
    si = ss.getSpaceInformation()
    field = cost_field(si, ClearanceObjective(si, 0.6, 3.0), 0.05)
    assert cost_field(si, None, 0.05) is None  # path length: nothing to colour
    spec, factors = field
    assert factors.shape == spec.shape
    free = np.isfinite(factors)
    assert free.any() and (~free).any()  # blocked cells left clear
    assert factors[free].min() >= 1.0 and factors[free].max() > 1.5
    plain = paths_figure(scenario, recorder, world, turtlebot)
    coloured = paths_figure(scenario, recorder, world, turtlebot, field)
    assert (len(plain.axes), len(coloured.axes)) == (1, 2)
    assert "cost factor" in coloured.axes[1].get_ylabel()
