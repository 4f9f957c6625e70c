"""What a study compares, where: its configuration and the names and defaults it draws on.

Kept apart from the study's code, and importing neither numpy nor OMPL, so that the
command line describes its options (``gridplan compare --help``) without loading them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..checks import DEFAULT_SEED
from ..planners.registry import PATH_LENGTH, ObjectiveChoice, planner_names

# A study compares every registered planner unless told which (``planners/registry.py``:
# ours and OMPL's, by the names every output shows).
DEFAULT_PLANNERS = planner_names()
# The lab's cases, the paper's three; another world's study takes every scenario of its
# file, if there are at most MAX_DEFAULT_CASES of them.
DEFAULT_CASES = ("case1", "case2", "case3")
MAX_DEFAULT_CASES = 20


@dataclass(frozen=True)
class StudyConfig:
    """What to compare, where. Outputs go to ``out / name``.

    ``world`` is a world file (None: the shipped lab) and ``scenarios`` its scenario file
    (None: the one beside the world file; a world other than the lab without one needs
    ``scenarios`` or ``random_queries``). ``cases`` None means the lab's three cases, or
    every scenario of another file. ``random_queries`` N draws N queries instead
    (``queries.random_scenarios``, with ``seed``). ``resolution`` None is the world's own
    (``default_resolution``: 5 cm on a mesh, a map's cell size), and ``name`` None the
    world's name. ``seed`` seeds OMPL's random numbers and the random queries.
    ``simulate`` drives every solved run's trajectory in MuJoCo with the tracking
    controller and records how far the robot strayed and what it touched.
    ``objective`` is what every planner optimises (and every run's ``objective cost``
    measures), ``weight`` the heuristic weight of the planners that take one (the others
    search as always).
    ``resume`` continues the unfinished study of these options in ``out / .NAME.partial``
    (see ``study.run_study``); ``force`` replaces an existing study folder and, without
    ``resume``, deletes an unfinished study's staging folder.
    """

    name: str | None = None
    cases: tuple[str, ...] | None = None
    planners: tuple[str, ...] = DEFAULT_PLANNERS
    runs: int = 10
    time_limit: float = 5.0
    memory_limit_mb: float = 4096.0
    resolution: float | None = None
    out: Path = Path("results")
    force: bool = False
    world: Path | None = None
    scenarios: Path | None = None
    allow_unknown: bool = False
    simulate: bool = False
    random_queries: int | None = None
    seed: int = DEFAULT_SEED
    resume: bool = False
    objective: ObjectiveChoice = PATH_LENGTH
    weight: float = 1.0
