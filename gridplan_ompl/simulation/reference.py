"""The planned motion at the controller's instants: what the controllers follow."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..trajectory import Trajectory

# The trajectory is sampled this often (s) and interpolated linearly between samples:
# at 0.7 m/s a 1 ms step moves 0.7 mm, and linear interpolation is off by far less.
SAMPLE_STEP = 1e-3


@dataclass(frozen=True)
class PoseTrack:
    """A robot's pose at instants ``t`` (s), (m, rad, heading unwrapped), with its forward
    speed v (m/s) and yaw rate omega (rad/s): what a run plans and what it executes."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    v: np.ndarray
    omega: np.ndarray


@dataclass(frozen=True)
class Reference(PoseTrack):
    """The trajectory at the control instants ``t[k] = k * period`` (s), held at its last
    (resting) state after its end.

    ``x``, ``y``, ``theta`` are the planned pose at ``t[k]`` (heading unwrapped). The speeds
    ``v``, ``omega``, ``wheel_left``, ``wheel_right`` are taken at the middle of each control
    interval, ``t[k] + period / 2``: a command held over the interval then moves the robot
    (and turns the wheels) as far as the plan does over it, to second order.
    """

    wheel_left: np.ndarray
    wheel_right: np.ndarray
    period: float


def reference_from(trajectory: Trajectory, period: float, settle: float) -> Reference:
    """The reference of ``trajectory`` for a controller running every ``period`` seconds
    until ``settle`` seconds after the trajectory ends."""
    planned = trajectory.sample(SAMPLE_STEP)
    steps = math.ceil((trajectory.duration + settle) / period)
    t = np.arange(steps + 1) * period
    middle = t + period / 2

    def at(times: np.ndarray, values: np.ndarray) -> np.ndarray:
        return np.interp(times, planned.t, values)

    return Reference(
        period=period,
        t=t,
        x=at(t, planned.x),
        y=at(t, planned.y),
        theta=at(t, np.unwrap(planned.theta)),
        v=at(middle, planned.v),
        omega=at(middle, planned.omega),
        wheel_left=at(middle, planned.wheel_left),
        wheel_right=at(middle, planned.wheel_right),
    )
