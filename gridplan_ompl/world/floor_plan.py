"""A world's floor plan on matplotlib axes: obstacles the right way up, robot footprints.

Any world kind draws here: the axes span the world's floor at equal scale, then the world
draws itself (a map flips the y axis if its rows run downwards, as MovingAI's do).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..checks import Point
from ..robot import Robot
from .occupancy import OccupancyWorld
from .world import World

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..grid import GridSpec

# Figure width in inches; the height follows the floor's aspect ratio, within limits.
_WIDTH = 10.0
_HEIGHT_RANGE = (3.0, 12.0)
# Room around what a zoomed view shows (paths, start, goal, expanded cells), in metres.
ZOOM_MARGIN = 0.8
# Room around the whole floor view, as a fraction of its larger side.
FLOOR_MARGIN = 0.02
# A zoomed view is at most this many times as wide as high (or high as wide): a long
# straight route would otherwise make a strip too thin to read.
MAX_ASPECT = 2.5


def footprint_radius(world: World, robot: Robot) -> float:
    """Radius of the robot's disk as the world checks it (0 for a point robot)."""
    return world.robot_radius(robot) if isinstance(world, OccupancyWorld) else robot.radius


def shown_floor(
    world: World, include: np.ndarray | None = None
) -> tuple[tuple[float, float], tuple[float, float]]:
    """The part of the floor a floor plan shows: a map's known cells (a map saved by a
    robot is mostly unknown around the area it saw), else the whole floor; extended to
    hold the points ``include`` (K, 2) (a path across unknown cells, say), never beyond
    the floor."""
    (x0, y0), (x1, y1) = world.known_bounds() if isinstance(world, OccupancyWorld) else world.bounds
    if include is not None and len(include):
        (fx0, fy0), (fx1, fy1) = world.bounds
        low, high = include.min(axis=0), include.max(axis=0)
        x0, y0 = max(min(x0, low[0]), fx0), max(min(y0, low[1]), fy0)
        x1, y1 = min(max(x1, high[0]), fx1), min(max(y1, high[1]), fy1)
    return (float(x0), float(y0)), (float(x1), float(y1))


def floor_plan_figure(
    world: World, robot: Robot, title: str, include: np.ndarray | None = None
) -> tuple[Figure, Axes]:
    """A new figure with the world's floor plan drawn on its one axes: the shown floor
    (``shown_floor``, holding the points ``include`` if given)."""
    # Imported here: matplotlib costs a planning script 0.3 s it never uses.
    from matplotlib.figure import Figure

    (x0, y0), (x1, y1) = shown_floor(world, include)
    height = min(max(_WIDTH * (y1 - y0) / (x1 - x0), _HEIGHT_RANGE[0]), _HEIGHT_RANGE[1])
    figure = Figure(figsize=(_WIDTH, height + 0.6), layout="constrained")
    ax = figure.add_subplot()
    draw_floor_plan(ax, world, robot, include=include)
    ax.set_title(title)
    return figure, ax


def _with_margin(
    corners: tuple[tuple[float, float], tuple[float, float]],
) -> tuple[np.ndarray, np.ndarray]:
    (x0, y0), (x1, y1) = corners
    margin = FLOOR_MARGIN * max(x1 - x0, y1 - y0)
    return np.array([x0 - margin, y0 - margin]), np.array([x1 + margin, y1 + margin])


def view_box(
    world: World, around: np.ndarray | None = None, include: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) corners of the view: the shown floor (``shown_floor``, holding the
    points ``include``) with a margin of FLOOR_MARGIN, or, given ``around`` (K, 2), those
    points with ZOOM_MARGIN, its shorter side widened about its centre to at least
    1 / MAX_ASPECT of the longer, never beyond the whole floor with that margin."""
    if around is None or len(around) == 0:
        return _with_margin(shown_floor(world, include))
    floor_low, floor_high = _with_margin(world.bounds)
    low = np.maximum(around.min(axis=0) - ZOOM_MARGIN, floor_low)
    high = np.minimum(around.max(axis=0) + ZOOM_MARGIN, floor_high)
    size = high - low
    short = int(np.argmin(size))
    grow = max(size[1 - short] / MAX_ASPECT - size[short], 0.0) / 2
    low[short], high[short] = low[short] - grow, high[short] + grow
    return np.maximum(low, floor_low), np.minimum(high, floor_high)


def draw_floor_plan(
    ax: Axes,
    world: World,
    robot: Robot,
    around: np.ndarray | None = None,
    include: np.ndarray | None = None,
) -> None:
    """The world's floor at equal scale with its obstacles, zoomed to ``around`` (K, 2) if
    given, else the shown floor holding ``include`` (see ``view_box``); the limits are set
    first so that a world drawn with y downwards keeps its flipped axis."""
    low, high = view_box(world, around, include)
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_aspect("equal")
    cells = isinstance(world, OccupancyWorld) and world.point_robot
    ax.set_xlabel("x (column)" if cells else "x (m)")
    ax.set_ylabel("y (row)" if cells else "y (m)")
    world.draw(ax, robot)


def draw_footprint(ax: Axes, point: Point, radius: float, colour: str, label: str) -> None:
    """The robot's disk at ``point`` (a dot alone for a point robot), labelled."""
    from matplotlib.patches import Circle

    if radius > 0:
        ax.add_patch(Circle(point, radius, facecolor="none", edgecolor=colour, linewidth=1.2))
    ax.plot(*point, "o", color=colour, markersize=4, label=label)


def draw_cost_field(ax: Axes, spec: GridSpec, factors: np.ndarray, label: str) -> None:
    """An objective's cost factor of each cell of ``spec`` ((nx, ny), NaN where the robot
    cannot stand, left clear) as a colour field under the paths, with a colour bar."""
    (x0, y0), (x1, y1) = spec.low, spec.low + np.array(spec.shape) * spec.resolution
    field = np.ma.masked_invalid(factors.T)
    image = ax.imshow(
        field, origin="lower", extent=(x0, x1, y0, y1), interpolation="nearest",
        cmap="YlOrRd", alpha=0.6, zorder=0.5,
    )  # fmt: skip
    ax.figure.colorbar(image, ax=ax, shrink=0.6, pad=0.01, label=label)
