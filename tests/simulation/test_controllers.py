"""The tracking controller's own claim: from a pose off the planned path it steers back
onto it (each term of Kanayama's law doing its part), within the robot's limits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gridplan_ompl.simulation.controllers import KanayamaTracking, OpenLoop, wheel_speeds
from gridplan_ompl.simulation.reference import Reference

PERIOD = 0.01
SPEED = 0.3  # m/s along +x


def straight_reference(robot, seconds: float) -> Reference:
    t = np.arange(round(seconds / PERIOD) + 1) * PERIOD
    left, right = wheel_speeds(robot, SPEED, 0.0)
    return Reference(
        period=PERIOD, t=t, x=SPEED * t, y=np.zeros_like(t), theta=np.zeros_like(t),
        v=np.full_like(t, SPEED), omega=np.zeros_like(t),
        wheel_left=np.full_like(t, left), wheel_right=np.full_like(t, right),
    )  # fmt: skip


def drive(controller, robot, reference: Reference, pose) -> np.ndarray:
    """(steps, 3) poses of a unicycle that executes each wheel command over its interval."""
    x, y, heading = pose
    poses = []
    for k in range(len(reference.t)):
        poses.append((x, y, heading))
        left, right = controller.command(k, x, y, heading)
        speed = robot.wheel_radius * (left + right) / 2
        yaw_rate = robot.wheel_radius * (right - left) / robot.wheel_separation
        # Exact over the interval for constant commands.
        if abs(yaw_rate) < 1e-12:
            x += speed * PERIOD * math.cos(heading)
            y += speed * PERIOD * math.sin(heading)
        else:
            turned = heading + yaw_rate * PERIOD
            x += speed / yaw_rate * (math.sin(turned) - math.sin(heading))
            y -= speed / yaw_rate * (math.cos(turned) - math.cos(heading))
            heading = turned
    return np.array(poses)


@pytest.mark.parametrize("offset", [0.1, -0.1])
def test_tracking_steers_back_onto_the_path_from_a_sideways_offset(turtlebot, offset):
    reference = straight_reference(turtlebot, 8.0)
    poses = drive(KanayamaTracking(reference, turtlebot), turtlebot, reference, (0.0, offset, 0.0))
    lateral = poses[:, 1]
    # It turns towards the path at once, and is on it within a few seconds.
    assert np.sign(lateral[50] - lateral[0]) == -np.sign(offset)
    assert np.abs(lateral[-100:]).max() < 0.002
    assert np.abs(poses[-100:, 2]).max() < 0.01
    # Without feedback the same start stays as far off as it began.
    open_loop = drive(OpenLoop(reference, turtlebot), turtlebot, reference, (0.0, offset, 0.0))
    assert np.abs(open_loop[-100:, 1] - offset).max() < 1e-6


def test_tracking_catches_up_a_pose_behind_the_reference(turtlebot):
    reference = straight_reference(turtlebot, 8.0)
    poses = drive(KanayamaTracking(reference, turtlebot), turtlebot, reference, (-0.1, 0.0, 0.0))
    along = reference.x - poses[:, 0]
    assert along[0] == pytest.approx(0.1) and abs(along[-1]) < 0.002
