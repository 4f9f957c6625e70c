"""The files of a simulation: ``executed.csv``, ``simulate.json`` and ``simulate.png``."""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from ..robot import Robot
from ..trajectory import Trajectory
from ..trajectory.samples import rounded, write_columns
from ..world import World, draw_floor_plan
from . import physics
from .simulate import SimulationResult, controller_description

EXECUTED_FILE = "executed.csv"
REPORT_FILE = "simulate.json"
FIGURE_FILE = "simulate.png"
EXECUTED_COLUMNS = ("t", "x", "y", "theta", "v", "omega")
# The footprint is drawn at every whole second of the run.
FOOTPRINT_EVERY = 1.0


def write_outputs(
    folder: Path,
    result: SimulationResult,
    trajectory: Trajectory,
    world: World,
    robot: Robot,
    context: dict[str, object],
) -> list[Path]:
    """Write the three files into ``folder``; ``context`` (what was planned, and how) goes
    into the report as it is."""
    paths = [folder / EXECUTED_FILE, folder / REPORT_FILE, folder / FIGURE_FILE]
    write_executed_csv(paths[0], result)
    paths[1].write_text(json.dumps(report(result, trajectory, context), indent=1) + "\n")
    figure = simulation_figure(result, trajectory, world, robot)
    figure.savefig(paths[2], dpi=110)
    return paths


def write_executed_csv(path: Path, result: SimulationResult) -> None:
    """Write the executed run to ``path`` as CSV (``t,x,y,theta,v,omega`` every control step)."""
    executed = result.executed
    with path.open("w") as out:
        write_columns(
            out, EXECUTED_COLUMNS, {name: getattr(executed, name) for name in EXECUTED_COLUMNS}
        )


def report(
    result: SimulationResult, trajectory: Trajectory, context: dict[str, object]
) -> dict[str, object]:
    """The JSON document of ``simulate.json``."""
    executed, deviation = result.executed, result.deviation
    end = trajectory.at(trajectory.duration)
    return {
        **context,
        "controller": controller_description(result.controller),
        "planned": {
            "duration": float(rounded("t", np.array(trajectory.duration))),
            "end_pose": _pose(end.x, end.y, end.theta),
        },
        "deviation": {"max": deviation.max, "rms": deviation.rms},
        "final_error": {"position": deviation.final_position, "heading": deviation.final_heading},
        "final_pose": _pose(executed.x[-1], executed.y[-1], executed.theta[-1]),
        "contact_count": len(result.contacts),
        "contacts": [asdict(contact) for contact in result.contacts],
        "simulated_time": executed.simulated_time,
        "wall_time": executed.wall_time,
        "real_time_factor": result.real_time_factor,
        "physics": {
            "engine": "MuJoCo",
            "timestep": physics.TIMESTEP,
            "control_period": physics.CONTROL_PERIOD,
            "settle_time": physics.SETTLE_TIME,
            "wheel_servo_gain": physics.WHEEL_SERVO_GAIN,
            "wheel_armature": physics.WHEEL_ARMATURE,
            "tyre_floor_friction": physics.TYRE_FLOOR_FRICTION,
        },
        "units": "m, rad, s",
    }


def _pose(x: float, y: float, theta: float) -> dict[str, float]:
    """A pose to the decimals executed.csv and trajectory.csv write it with."""
    return {
        name: float(rounded(name, np.array(value)))
        for name, value in (("x", x), ("y", y), ("theta", theta))
    }


def simulation_figure(
    result: SimulationResult, trajectory: Trajectory, world: World, robot: Robot
) -> Figure:
    """The floor plan with the planned and executed paths, the robot's footprint every
    second of the run, and the contacts."""
    executed, deviation = result.executed, result.deviation
    planned = trajectory.sample(0.01)
    figure = Figure(figsize=(10, 6.8), layout="constrained")
    ax = figure.add_subplot()
    draw_floor_plan(ax, world, robot)
    ax.plot(planned.x, planned.y, color="tab:blue", linewidth=1.2, label="planned")
    ax.plot(
        executed.x, executed.y, color="tab:red", linewidth=1.0, linestyle="--", label="executed"
    )
    whole_seconds = np.searchsorted(
        executed.t, np.arange(0.0, executed.t[-1] + 1e-9, FOOTPRINT_EVERY)
    )
    for i in whole_seconds:
        x, y, heading = executed.x[i], executed.y[i], executed.theta[i]
        ax.add_patch(Circle((x, y), robot.radius, fill=False, edgecolor="tab:red", linewidth=0.5))
        ax.plot(
            [x, x + robot.radius * math.cos(heading)],
            [y, y + robot.radius * math.sin(heading)],
            color="tab:red",
            linewidth=0.6,
        )
    if result.contacts:
        places = np.array([contact.position[:2] for contact in result.contacts])
        ax.plot(places[:, 0], places[:, 1], "x", color="black", markersize=8, label="contact")
    ax.legend(loc="best")
    ax.set_title(
        f"{result.controller}: deviation max {deviation.max * 100:.1f} cm, "
        f"RMS {deviation.rms * 100:.1f} cm; final error {deviation.final_position * 100:.1f} cm; "
        f"{len(result.contacts)} contacts; footprint every {FOOTPRINT_EVERY:g} s"
    )
    return figure
