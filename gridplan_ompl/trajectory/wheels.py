"""A motion in the coordinates TOPP-RA constrains: both wheel angles, distance and heading.

For a differential drive, ``phi_left = (l - b*theta/2)/r`` and ``phi_right = (l + b*theta/2)/r``
(l distance travelled, theta heading, b wheel separation, r wheel radius), so wheel speed and
acceleration limits are plain joint boxes. Keeping l and theta as two more coordinates makes
the linear-speed and yaw-rate limits joint boxes too: they are linear in the wheel speeds,
and on these coordinates they are exact.
"""

from __future__ import annotations

import numpy as np
from toppra.interpolator import AbstractGeometricPath

from .geometry import FloatArray
from .motions import Motion

COORDINATES = ("wheel_left", "wheel_right", "travel", "heading")


class WheelPath(AbstractGeometricPath):
    """``motion`` as a path q(s) = (phi_left, phi_right, l, theta)."""

    def __init__(self, motion: Motion, wheel_radius: float, wheel_separation: float) -> None:
        self.motion = motion
        half = wheel_separation / 2
        # Rows map (l, theta) to each coordinate.
        self._to_coordinates = np.array(
            [
                [1 / wheel_radius, -half / wheel_radius],
                [1 / wheel_radius, half / wheel_radius],
                [1.0, 0.0],
                [0.0, 1.0],
            ]
        )

    @property
    def dof(self) -> int:
        """Number of coordinates of q(s) (toppra's path interface)."""
        return len(COORDINATES)

    @property
    def path_interval(self) -> FloatArray:
        """The range of s, [0, the motion's length] (toppra's path interface)."""
        return np.array([0.0, self.motion.length])

    def __call__(self, path_positions: float | FloatArray, order: int = 0) -> FloatArray:
        s = np.asarray(path_positions, dtype=float)
        q = self.motion.travel_heading(np.atleast_1d(s), order) @ self._to_coordinates.T
        return q[0] if s.ndim == 0 else q
