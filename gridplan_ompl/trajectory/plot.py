"""Figure of a trajectory: its path on the floor plan beside its speeds over time."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

from ..errors import GridplanInputError
from ..robot import Robot
from .geometry import FloatArray
from .samples import TrajectorySamples

PLOT_STEP = 0.01


def plot_trajectory(
    samples: TrajectorySamples,
    polyline: FloatArray,
    robot: Robot,
    duration: float,
    floor_plan: Sequence[FloatArray] | None = None,
) -> Figure:
    """A Figure (no pyplot state) with the sampled path and its ``polyline`` over
    ``floor_plan`` (obstacle outlines, (K, 2) arrays) on the left, and body and wheel speeds
    with ``robot``'s limits on the right."""
    outlines = [_outline(i, shape) for i, shape in enumerate(floor_plan or ())]
    figure = Figure(figsize=(13, 5.5), layout="constrained")
    grid = figure.add_gridspec(2, 2, width_ratios=(1, 1.3))

    floor = figure.add_subplot(grid[:, 0])
    for outline in outlines:
        floor.fill(outline[:, 0], outline[:, 1], facecolor="0.8", edgecolor="0.4", linewidth=0.8)
    floor.plot(polyline[:, 0], polyline[:, 1], "o--", color="0.5", markersize=3, label="path")
    floor.plot(samples.x, samples.y, color="tab:blue", label="trajectory")
    floor.set_aspect("equal")
    floor.set_xlabel("x [m]")
    floor.set_ylabel("y [m]")
    floor.legend(loc="best")
    floor.set_title(f"duration {duration:.2f} s")

    body = figure.add_subplot(grid[0, 1])
    body.plot(samples.t, samples.v, label="v [m/s]")
    body.plot(samples.t, samples.omega, label="omega [rad/s]")
    for limit, color in ((robot.max_linear_speed, "C0"), (robot.max_angular_speed, "C1")):
        for sign in (1, -1):
            body.axhline(sign * limit, color=color, linestyle=":", linewidth=0.8)
    body.set_ylabel("body speed")
    body.legend(loc="upper right")

    wheels = figure.add_subplot(grid[1, 1], sharex=body)
    wheels.plot(samples.t, samples.wheel_left, label="left")
    wheels.plot(samples.t, samples.wheel_right, label="right")
    for sign in (1, -1):
        wheels.axhline(sign * robot.max_wheel_speed, color="0.3", linestyle=":", linewidth=0.8)
    wheels.set_xlabel("t [s]")
    wheels.set_ylabel("wheel speed [rad/s]")
    wheels.legend(loc="upper right")
    return figure


def _outline(index: int, shape: FloatArray) -> FloatArray:
    try:
        outline = np.asarray(shape, dtype=float)
    except (TypeError, ValueError):
        raise GridplanInputError(
            f"floor_plan[{index}] is not an array of numbers; "
            "each outline must be a finite (K, 2) array of x, y"
        ) from None
    if outline.ndim != 2 or outline.shape[1] != 2 or not np.isfinite(outline).all():
        raise GridplanInputError(
            f"floor_plan[{index}] has shape {outline.shape}; "
            "each outline must be a finite (K, 2) array of x, y"
        )
    return outline
