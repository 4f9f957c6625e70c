"""Planner-comparison studies: OMPL Benchmark logs, Planner Arena databases, Table I, figures.

The study's configuration and names (``config``) import neither numpy nor OMPL; the rest
loads on first use.
"""

from importlib import import_module
from typing import TYPE_CHECKING, Any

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


def __getattr__(name: str) -> Any:
    if name in _MODULES:
        return getattr(import_module(f".{_MODULES[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
