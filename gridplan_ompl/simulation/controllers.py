"""Controllers: wheel speed commands from the reference and the robot's measured pose.

Both controllers end in the same ``DriveLimits``, so every command the wheels get is one
the robot can execute: within its wheel speed, linear speed and yaw rate limits, and
changing no faster than its wheel acceleration limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

from ..errors import GridplanInputError
from ..robot import Robot
from .reference import Reference

WheelSpeeds = tuple[float, float]


class Controller(Protocol):
    """Wheel speed commands (left, right in rad/s) for control interval ``k``, given the
    robot's pose (x, y in m, heading in rad) at its start."""

    name: str

    def command(self, k: int, x: float, y: float, heading: float) -> WheelSpeeds:
        """Wheel speeds (left, right, rad/s) for control interval ``k`` from the robot's
        pose (x, y in m, heading in rad) at its start."""


class DriveLimits:
    """Brings wheel speed commands within the robot's limits, interval by interval.

    A command is first scaled down as a whole (both wheels by one factor, so the path's
    curvature is kept) until the wheel speeds, the linear speed and the yaw rate are within
    their limits; then its change from the previous command is scaled down as a whole until
    no wheel changes faster than the wheel acceleration limit.
    """

    def __init__(self, robot: Robot, period: float) -> None:
        self.robot = robot
        self.max_change = robot.max_wheel_acceleration * period
        self.previous = (0.0, 0.0)

    def __call__(self, left: float, right: float) -> WheelSpeeds:
        robot = self.robot
        r, b = robot.wheel_radius, robot.wheel_separation
        speed, yaw_rate = r * (left + right) / 2, r * (right - left) / b
        scale = min(
            1.0,
            _room(robot.max_wheel_speed, max(abs(left), abs(right))),
            _room(robot.max_linear_speed, abs(speed)),
            _room(robot.max_angular_speed, abs(yaw_rate)),
        )
        left, right = left * scale, right * scale
        change_left, change_right = left - self.previous[0], right - self.previous[1]
        step = _room(self.max_change, max(abs(change_left), abs(change_right)))
        if step < 1.0:
            left = self.previous[0] + change_left * step
            right = self.previous[1] + change_right * step
        self.previous = (left, right)
        return self.previous


def _room(limit: float, value: float) -> float:
    """The factor that brings ``value`` down to ``limit`` (at least 1 when within it)."""
    return limit / value if value > limit else 1.0


def wheel_speeds(robot: Robot, speed: float, yaw_rate: float) -> WheelSpeeds:
    """Wheel speeds (rad/s) of a body speed (m/s) and yaw rate (rad/s)."""
    half = robot.wheel_separation / 2
    return (
        (speed - yaw_rate * half) / robot.wheel_radius,
        (speed + yaw_rate * half) / robot.wheel_radius,
    )


class OpenLoop:
    """The planned wheel speeds, whatever the robot does."""

    name = "open-loop"
    law = "the planned wheel speeds, without feedback"

    def __init__(self, reference: Reference, robot: Robot) -> None:
        self.reference = reference
        self.limits = DriveLimits(robot, reference.period)

    def command(self, k: int, x: float, y: float, heading: float) -> WheelSpeeds:
        """The planned wheel speeds of interval ``k``, within the drive's limits; the pose is
        ignored."""
        return self.limits(self.reference.wheel_left[k], self.reference.wheel_right[k])


@dataclass(frozen=True)
class KanayamaGains:
    """Gains of the Kanayama tracking law: ``k_x`` (1/s), ``k_y`` (1/m^2), ``k_theta`` (1/m).

    Linearised about the reference at speed v_r, the lateral error obeys
    e_y'' + v_r k_theta e_y' + v_r^2 k_y e_y = 0 (Kanayama et al. 1990), critically damped
    when k_theta = 2 sqrt(k_y); the along-track error decays at the rate k_x. The
    trajectories use 97 % of the wheel acceleration limit in their blended corners, so the
    feedback has little room there: with k_y = 100 (a lateral rate v_r sqrt(k_y) of up to
    7 rad/s) the commands saturated and the heading oscillated through tight corners (up to
    13 cm off the path over 32 lab plans), while k_y = 25 (up to 3.5 rad/s) stayed within
    8 mm of every one.
    """

    k_x: float = 5.0
    k_y: float = 25.0
    k_theta: float = 10.0


class KanayamaTracking:
    """The tracking law of Y. Kanayama, Y. Kimura, F. Miyazaki and T. Noguchi, "A stable
    tracking control method for an autonomous mobile robot", Proc. IEEE International
    Conference on Robotics and Automation, 1990, pp. 384-389.

    With the pose error in the robot's frame, e_x ahead, e_y to the left and e_theta the
    heading error, the commanded body speeds are
    v = v_r cos(e_theta) + k_x e_x and omega = omega_r + v_r (k_y e_y + k_theta sin(e_theta)),
    v_r and omega_r being the reference's. The paper proves the reference pose
    asymptotically stable for positive gains while v_r > 0.
    """

    name = "tracking"
    law = (
        "Kanayama tracking law: v = v_r cos(e_theta) + k_x e_x, "
        "omega = omega_r + v_r (k_y e_y + k_theta sin(e_theta))"
    )
    citation = (
        "Y. Kanayama, Y. Kimura, F. Miyazaki, T. Noguchi: A stable tracking control method "
        "for an autonomous mobile robot. Proc. IEEE ICRA 1990, pp. 384-389"
    )

    def __init__(
        self, reference: Reference, robot: Robot, gains: KanayamaGains | None = None
    ) -> None:
        self.reference = reference
        self.robot = robot
        self.gains = gains or KanayamaGains()
        self.limits = DriveLimits(robot, reference.period)

    def command(self, k: int, x: float, y: float, heading: float) -> WheelSpeeds:
        """Kanayama's law on the pose error in the robot's frame: speed v_r cos(e_theta) + k_x
        e_x, yaw rate omega_r + v_r (k_y e_y + k_theta sin(e_theta)), as wheel speeds within
        the drive's limits."""
        ref, gains = self.reference, self.gains
        dx, dy = ref.x[k] - x, ref.y[k] - y
        cos, sin = math.cos(heading), math.sin(heading)
        error_x, error_y = cos * dx + sin * dy, -sin * dx + cos * dy
        error_theta = ref.theta[k] - heading
        v_r, omega_r = ref.v[k], ref.omega[k]
        speed = v_r * math.cos(error_theta) + gains.k_x * error_x
        yaw_rate = omega_r + v_r * (gains.k_y * error_y + gains.k_theta * math.sin(error_theta))
        return self.limits(*wheel_speeds(self.robot, speed, yaw_rate))


CONTROLLERS = {"open-loop": OpenLoop, "tracking": KanayamaTracking}


def controller_named(name: str) -> type[OpenLoop] | type[KanayamaTracking]:
    """The controller class of a name in CONTROLLERS; GridplanInputError for another."""
    if name not in CONTROLLERS:
        raise GridplanInputError(
            f"unknown controller {name!r}; choose one of {', '.join(CONTROLLERS)}"
        )
    return CONTROLLERS[name]
