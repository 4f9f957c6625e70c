"""Path speed at TOPP-RA gridpoints, held to constant path acceleration between them.

This is toppra's ``ParametrizeConstAccel`` scheme (its ``ParametrizeSpline`` overshoots
acceleration limits): between gridpoints s_i and s_i+1 the squared path speed changes
linearly in s, so the path acceleration is constant and time follows in closed form.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .geometry import FloatArray


@dataclass(frozen=True)
class Profile:
    """Path speeds ``speeds`` (ds/dt) at increasing ``gridpoints``, zero at both ends."""

    gridpoints: FloatArray
    speeds: FloatArray

    @cached_property
    def accelerations(self) -> FloatArray:
        """Constant path acceleration in each grid interval."""
        return np.diff(self.speeds**2) / (2 * np.diff(self.gridpoints))

    @cached_property
    def times(self) -> FloatArray:
        """Time at each gridpoint, from 0."""
        steps = 2 * np.diff(self.gridpoints) / (self.speeds[:-1] + self.speeds[1:])
        return np.concatenate(([0.0], np.cumsum(steps)))

    @property
    def duration(self) -> float:
        """Seconds from the first gridpoint to the last."""
        return float(self.times[-1])

    def evaluate(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Path position, speed and acceleration at times ``t`` in [0, duration]."""
        i = np.searchsorted(self.times, t, side="right") - 1
        i = np.clip(i, 0, len(self.accelerations) - 1)
        tau = t - self.times[i]
        u = self.accelerations[i]
        speed = np.maximum(self.speeds[i] + u * tau, 0.0)
        s = self.gridpoints[i] + self.speeds[i] * tau + u * tau**2 / 2
        s = np.minimum(s, self.gridpoints[i + 1])
        return s, speed, u
