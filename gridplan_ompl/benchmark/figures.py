"""A study's PNG figures: paths on the floor plan (the paper's Fig. 5), the cells each grid
planner expanded (Fig. 4), and box plots of time, path length and trajectory duration."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.collections import PatchCollection
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from ..grid import GridSpec
from ..planners.objectives import CostField
from ..planners.registry import colour, grid_planners
from ..robot import Robot
from ..world import Scenario, World, draw_cost_field, draw_floor_plan, view_box
from .recorder import RunRecorder
from .results import read_runs

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes

# Panels side by side in the expanded-cells figure, as many as fit in ROW_WIDTH inches;
# more planners wrap to a new row.
PANELS_PER_ROW = 3
ROW_WIDTH = 20.0
# Cases side by side in the box plots; more wrap to a new band.
BOXPLOT_CASES = 5
# Spacing of the robot footprints drawn along a path, in metres of path.
FOOTPRINT_SPACING = 0.6


def panel_width(world: World, points: np.ndarray, height: float) -> float:
    """Width in inches of an equal-axes panel of ``height`` inches showing ``points``."""
    low, high = view_box(world, points)
    return height * (high[0] - low[0]) / (high[1] - low[1]) + 0.8  # + the y axis labels


def _query(scenario: Scenario) -> np.ndarray:
    return np.array([scenario.start, scenario.goal], dtype=float)


def _mark_query(ax: Axes, scenario: Scenario) -> None:
    start, goal = _query(scenario)
    ax.plot(*start, "o", color="green", markersize=7, label="start")
    ax.plot(*goal, "o", color="red", markersize=7, label="goal")


def footprints(path: np.ndarray, spacing: float) -> np.ndarray:
    """(K, 2) points every ``spacing`` metres along a polyline, both ends included."""
    steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
    along = np.concatenate([[0.0], np.cumsum(steps)])
    at = np.append(np.arange(0.0, along[-1], spacing), along[-1])
    return np.column_stack([np.interp(at, along, path[:, 0]), np.interp(at, along, path[:, 1])])


def _no_solution(recorder: RunRecorder, name: str) -> str:
    """``no solution in N runs`` for a planner that solved no run of the experiment."""
    runs = len(recorder.runs.get(name, []))
    return f"no solution in {runs} run{'' if runs == 1 else 's'}"


def _unsolved(recorder: RunRecorder) -> list[str]:
    """The planners that ran and found no solution in any run, in the study's order."""
    return [name for name in recorder.runs if name not in recorder.paths]


def paths_figure(
    scenario: Scenario,
    recorder: RunRecorder,
    world: World,
    robot: Robot,
    cost: CostField | None = None,
) -> Figure:
    """Every planner's first solution on the floor plan, zoomed to the paths, over the
    objective's ``cost`` field if given; the planners that found none are in the legend,
    saying so."""
    case = scenario.name
    shown = np.vstack([*recorder.grid_paths.values(), *recorder.paths.values(), _query(scenario)])
    # Room on the right for the legend, which covers no part of the lab there.
    figure = Figure(figsize=(panel_width(world, shown, 6.4) + 2.8, 6.8), layout="constrained")
    ax = figure.add_subplot()
    draw_floor_plan(ax, world, robot, shown)
    if cost is not None:
        draw_cost_field(ax, *cost, "cost factor (objective per metre)")
    for name, path in recorder.grid_paths.items():
        ax.plot(path[:, 0], path[:, 1], color=colour(name), linewidth=1.6, label=name)
    for name, path in recorder.paths.items():
        grid = name in recorder.grid_paths
        ax.plot(
            path[:, 0], path[:, 1], color=colour(name), linewidth=1.0,
            linestyle=":" if grid else "-", label=f"{name} simplified" if grid else name,
        )  # fmt: skip
    if recorder.paths:
        # The robot's footprint along one path shows the clearance every path keeps.
        name, path = next(iter(recorder.paths.items()))
        circles = [Circle(p, robot.radius) for p in footprints(path, FOOTPRINT_SPACING)]
        ax.add_collection(
            PatchCollection(
                circles, facecolor="none", edgecolor=colour(name), linewidth=0.6,
                alpha=0.8, label=f"robot footprint along {name}'s path",
            )
        )  # fmt: skip
    for name in _unsolved(recorder):
        ax.plot([], [], color=colour(name), linestyle="--", label=f"{name}: "
                f"{_no_solution(recorder, name)}")  # fmt: skip
    _mark_query(ax, scenario)
    solved = recorder.paths or recorder.grid_paths
    ax.set_title(f"{case}: " + ("first solution of each planner" if solved else "no path found"))
    figure.legend(loc="outside right upper", fontsize=8)
    return figure


def expanded_figure(
    scenario: Scenario, recorder: RunRecorder, world: World, robot: Robot, resolution: float
) -> Figure:
    """The cells each grid planner that ran expanded, one panel each, with its path (or
    how many runs found none)."""
    case = scenario.name
    names = [n for n in grid_planners() if n in recorder.runs]
    cells = {n: recorder.expanded_cells.get(n, np.zeros((0, 2))) for n in names}
    paths = [recorder.grid_paths[n] for n in names if n in recorder.grid_paths]
    shown = np.vstack([*cells.values(), *paths, _query(scenario)])
    spec = GridSpec.from_bounds(*world.bounds, resolution)
    width = panel_width(world, shown, 4.2)
    columns = min(max(len(names), 1), PANELS_PER_ROW, max(1, int(ROW_WIDTH // width)))
    rows = -(-max(len(names), 1) // columns)
    figure = Figure(figsize=(width * columns, 4.6 * rows), layout="constrained")
    for k, name in enumerate(names):
        ax = figure.add_subplot(rows, columns, k + 1)
        draw_floor_plan(ax, world, robot, shown)
        _draw_cells(ax, spec, cells[name], colour(name))
        title = f"{case}, {name}: {len(cells[name])} expanded cells"
        if name in recorder.grid_paths:
            path = recorder.grid_paths[name]
            ax.plot(path[:, 0], path[:, 1], color="black", linewidth=1.0, label="path")
        else:
            title += f", {_no_solution(recorder, name)}"
        _mark_query(ax, scenario)
        ax.set_title(title, fontsize=9)
    # One legend for all panels: their floor plans and marks are alike.
    labelled: dict[str, Artist] = {}
    for ax in figure.axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            labelled.setdefault(label, handle)
    if labelled:
        figure.legend(
            list(labelled.values()), list(labelled), loc="outside lower center",
            ncols=len(labelled), fontsize=8,
        )  # fmt: skip
    return figure


def _draw_cells(ax: Axes, spec: GridSpec, centres: np.ndarray, colour: str) -> None:
    """Each cell as the square it is, whatever the planner, as one image over the grid."""
    mask = np.zeros(spec.shape, dtype=float)
    index = np.floor((centres - spec.low) / spec.resolution).astype(int)
    mask[index[:, 0], index[:, 1]] = 1.0
    high = spec.low + np.array(spec.shape) * spec.resolution
    ax.imshow(
        np.ma.masked_equal(mask.T, 0.0), origin="lower", cmap=ListedColormap([colour]),
        extent=(spec.low[0], high[0], spec.low[1], high[1]), alpha=0.6,
        interpolation="nearest", zorder=0,
    )  # fmt: skip


def boxplot_figure(database: Path) -> Figure:
    """Box plots of solve time, simplified path length and trajectory duration per
    planner, one column per case of the database's study (its paper-grid runs left out);
    a one-line figure where no planner solved any case."""
    groups = [g for g in read_runs(database) if not g.paper_grid]
    # A case no planner solved (case 1) has nothing to plot.
    cases = list(dict.fromkeys(g.case for g in groups if g.solved().any()))
    if not cases:
        figure = Figure(figsize=(6, 2))
        figure.text(0.5, 0.5, "no planner solved any case", ha="center", va="center")
        return figure
    metrics = [
        ("time", "time (s)"),
        ("simplified_length", "simplified length (m)"),
        ("trajectory_duration", "trajectory duration (s)"),
    ]
    # Cases side by side, BOXPLOT_CASES at most: more start a new band of the three rows.
    columns = min(len(cases), BOXPLOT_CASES)
    bands = -(-len(cases) // columns)
    rows = bands * len(metrics)
    figure = Figure(figsize=(4.6 * columns, 3.2 * rows), layout="constrained")
    for k, case in enumerate(cases):
        band, column = divmod(k, columns)
        for row, (key, label) in enumerate(metrics):
            ax = figure.add_subplot(
                rows, columns, (band * len(metrics) + row) * columns + column + 1
            )
            in_case = [g for g in groups if g.case == case]
            data = [g.values[key][g.solved() & np.isfinite(g.values[key])] for g in in_case]
            if any(len(d) for d in data):
                ax.boxplot(
                    [d if len(d) else [np.nan] for d in data],
                    tick_labels=[g.planner for g in in_case],
                )
            ax.tick_params(axis="x", labelrotation=45, labelsize=7)
            ax.set_ylabel(label)
            if key == "time":
                ax.set_yscale("log")
            ax.set_title(f"{case}: {label}", fontsize=9)
    return figure


def write_figures(
    database: Path,
    recorders: dict[str, RunRecorder],
    world: World,
    robot: Robot,
    scenarios: dict[str, Scenario],
    resolution: float,
    folder: Path,
    cost: CostField | None = None,
) -> list[Path]:
    """Write every figure of the study as PNG into ``folder``; returns their paths.

    ``recorders`` holds each case's runs on the study's grid, of ``resolution`` metres;
    ``scenarios`` each case's start and goal; ``cost`` the objective's cost field
    (``objectives.cost_field``), drawn under the paths, None for path length.
    """
    written = []
    for case, recorder in recorders.items():
        if recorder.runs:  # a case no planner solved shows its query and why
            figure = paths_figure(scenarios[case], recorder, world, robot, cost)
            written.append(_save(figure, folder / f"paths_{case}.png"))
        if recorder.grid_paths:
            figure = expanded_figure(scenarios[case], recorder, world, robot, resolution)
            written.append(_save(figure, folder / f"expanded_{case}.png"))
    written.append(_save(boxplot_figure(database), folder / "boxplots.png"))
    return written


def _save(figure: Figure, path: Path) -> Path:
    figure.savefig(path, dpi=110)
    return path
