"""A trajectory's samples: the records ``Trajectory.sample`` and ``Trajectory.at`` return,
the times they are taken at, and how their numbers are written out."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import TextIO

import numpy as np

from .geometry import FloatArray


@dataclass(frozen=True)
class TrajectorySamples:
    """The trajectory at times ``t`` (s): pose (m, rad), body speeds (m/s, rad/s), wheel
    angular speeds (rad/s) and wheel angular accelerations (rad/s^2)."""

    t: FloatArray
    x: FloatArray
    y: FloatArray
    theta: FloatArray
    v: FloatArray
    omega: FloatArray
    wheel_left: FloatArray
    wheel_right: FloatArray
    wheel_left_acceleration: FloatArray
    wheel_right_acceleration: FloatArray


@dataclass(frozen=True)
class TrajectoryState:
    """The trajectory at one time: the fields of TrajectorySamples as floats."""

    t: float
    x: float
    y: float
    theta: float
    v: float
    omega: float
    wheel_left: float
    wheel_right: float
    wheel_left_acceleration: float
    wheel_right_acceleration: float


FIELDS = tuple(field.name for field in fields(TrajectorySamples))

# Decimals each quantity is written with (CSV, JSON): the precision it carries, not the
# 17 digits of a double. Times to the microsecond, positions to 0.1 mm, headings to
# 1e-4 rad (0.1 mm at 1 m), body speeds to 0.1 mm/s and 1e-4 rad/s, wheel speeds to
# 1e-3 rad/s (35 um/s at the TurtleBot2's rim) and wheel accelerations to 1e-3 rad/s^2.
DECIMALS = {
    "t": 6,
    "x": 4,
    "y": 4,
    "theta": 4,
    "v": 4,
    "omega": 4,
    "wheel_left": 3,
    "wheel_right": 3,
    "wheel_left_acceleration": 3,
    "wheel_right_acceleration": 3,
}
# A last step shorter than this (s) is rounding, not a step: the duration is then k dt.
_SAME_TIME = 1e-9


def sample_times(duration: float, dt: float) -> FloatArray:
    """0, dt, 2 dt, ... up to ``duration``, and ``duration`` itself: every step exactly dt
    (each time computed as k dt) but the last, which may be shorter."""
    times = np.arange(math.floor((duration + _SAME_TIME) / dt) + 1, dtype=np.float64) * dt
    if duration - times[-1] > _SAME_TIME:
        return np.asarray(np.append(times, duration), dtype=np.float64)
    times[-1] = duration
    return times


def rounded(name: str, values: FloatArray) -> FloatArray:
    """``values`` of the quantity ``name`` to its DECIMALS, with no negative zeros."""
    return np.asarray(np.round(values, DECIMALS[name]) + 0.0, dtype=np.float64)


def write_columns(out: TextIO, names: Sequence[str], columns: Mapping[str, FloatArray]) -> None:
    """A header line of ``names`` and one CSV row per sample, each number to its DECIMALS."""
    out.write(",".join(names) + "\n")
    table = np.column_stack([rounded(name, columns[name]) for name in names])
    np.savetxt(out, table, fmt=[f"%.{DECIMALS[name]}f" for name in names], delimiter=",")
