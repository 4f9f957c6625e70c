"""The trajectory tests' robot: the shipped TurtleBot, read once for each module."""

from __future__ import annotations

import pytest

from gridplan_ompl.robot import Robot, load_robot


@pytest.fixture(scope="module")
def robot() -> Robot:
    return load_robot()
