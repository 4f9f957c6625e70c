"""Locate the data shipped with the package: the robot description and the lab world.

The files live in the repository's top-level ``robot/`` and ``lab_mesh/`` folders;
``gridplan_ompl/_data/`` links to them, so the package data is the same files in a
source checkout, an editable install and a wheel (which copies them).
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path


def data_dir(name: str) -> Path:
    """Directory of the shipped data folder ``name`` (``"robot"`` or ``"lab_mesh"``)."""
    folder = files("gridplan_ompl").joinpath("_data", name)
    if not folder.is_dir():
        raise FileNotFoundError(
            f"shipped data folder {name!r} is missing from the gridplan_ompl package; "
            "reinstall gridplan-ompl (pip install .) so that it includes its data"
        )
    return Path(str(folder))


def default_robot_file() -> Path:
    """The shipped TurtleBot2 URDF."""
    return data_dir("robot") / "turtlebot2.urdf"


def default_world_file() -> Path:
    """The shipped lab mesh (``ace_lab.stl``)."""
    return data_dir("lab_mesh") / "ace_lab.stl"


def default_scenarios_file() -> Path:
    """The shipped lab's scenario file (``scenarios.yaml``)."""
    return data_dir("lab_mesh") / "scenarios.yaml"
