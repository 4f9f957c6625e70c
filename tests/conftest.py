"""Shared fixtures: the shipped lab world, robot and collision model (real FCL)."""

from __future__ import annotations

import os
import tempfile

import pytest

# mutmut (which sets MUTANT_UNDER_TEST) mutates the numba kernels too, and numba cannot
# compile its trampolines: under it they run as Python. Set before numba is imported.
# A property test a mutant fails is not shrunk to a minimal example there: in pure Python
# that took minutes per mutant, and only whether it fails counts.
if "MUTANT_UNDER_TEST" in os.environ:
    os.environ["NUMBA_DISABLE_JIT"] = "1"
    from hypothesis import Phase, settings

    settings.register_profile("mutation", phases=[Phase.explicit, Phase.reuse, Phase.generate])
    settings.load_profile("mutation")
elif os.environ.get("CI") == "true":
    # A red build must mean that a change broke something: under CI hypothesis draws the
    # same examples every run; elsewhere each run explores new ones.
    from hypothesis import settings

    settings.register_profile("ci", derandomize=True)
    settings.load_profile("ci")

from gridplan_ompl.collision import CollisionModel
from gridplan_ompl.robot import load_robot
from gridplan_ompl.world import load_world

# Robots read from URDF are kept in a cache folder: one of this session's own, so that
# the tests read every robot file for real once (subprocesses inherit it).
os.environ["GRIDPLAN_CACHE_DIR"] = tempfile.mkdtemp(prefix="gridplan-cache-")
# Validity grids are built for real in every test (which counts the checker's calls);
# tests/grid/test_cache.py turns the grid cache on where it tests it.
os.environ["GRIDPLAN_NO_CACHE"] = "1"


@pytest.fixture(scope="session")
def lab_world():
    return load_world()


@pytest.fixture(scope="session")
def turtlebot():
    return load_robot()


@pytest.fixture(scope="session")
def lab_model(lab_world, turtlebot):
    return CollisionModel(lab_world.mesh, turtlebot)


@pytest.fixture(autouse=True)
def quiet_ompl():
    """OMPL's per-solve INFO lines drown pytest's output; warnings and errors stay. Set
    for every test: the command line sets OMPL's (process-wide) level as its options say,
    and a test that reads OMPL's warnings must not depend on which test ran before it."""
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_WARN)
