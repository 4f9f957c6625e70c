"""Planner-comparison studies: OMPL Benchmark logs, Planner Arena databases, Table I, figures.

The study's configuration and names (``config``) import neither numpy nor OMPL; the rest
loads on first use.
"""

from typing import TYPE_CHECKING

from ..lazy import names_on_first_use
from .config import DEFAULT_CASES, DEFAULT_PLANNERS, MAX_DEFAULT_CASES, StudyConfig

if TYPE_CHECKING:
    from .recorder import run_benchmark
    from .study import run_study

__all__ = [
    "DEFAULT_CASES",
    "DEFAULT_PLANNERS",
    "MAX_DEFAULT_CASES",
    "StudyConfig",
    "run_benchmark",
    "run_study",
]

_MODULES = {"run_benchmark": "recorder", "run_study": "study"}


__getattr__ = names_on_first_use(__name__, _MODULES)
