"""The planners gridplan knows by name, ours and OMPL's: what each is, what it takes and
how it is drawn, and the optimization objectives it knows by name. The command line,
studies, figures and ``QuerySolver`` read this, so a planner registered here
(``register``) is known to all of them.

An entry's name is the one every output shows (its planner's ``getName()``). Its class
is named as ``"module:Class"`` (or given as a class), and imported only when a planner
is made: ``gridplan --help`` lists the names without loading numpy or OMPL.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from importlib import import_module
from typing import Any

from ..checks import non_negative_number, positive_number
from ..constants import COST_SCALING_FACTOR, INFLATION_RADIUS
from ..errors import GridplanInputError


@dataclass(frozen=True)
class PlannerEntry:
    """A planner by name. ``planner`` is its class, or ``"module:Class"``; a ``grid``
    planner is one of ours (a GridPlanner: a resolution, search statistics, expanded
    cells), the others take only the space information. ``weighted`` says it takes a
    heuristic ``weight``; ``colour`` draws it in figures."""

    name: str
    planner: str | Callable[..., Any]
    grid: bool = False
    weighted: bool = False
    colour: str = "tab:gray"

    def planner_class(self) -> Callable[..., Any]:
        """The planner's class, imported from ``"module:Class"`` on first use."""
        if callable(self.planner):
            return self.planner
        module, _, attribute = self.planner.partition(":")
        return getattr(import_module(module), attribute)

    def make(self, si: Any, resolution: float, weight: float = 1.0) -> Any:
        """A planner on ``si``: a grid planner at ``resolution`` (and ``weight``, where it
        takes one), another with OMPL's defaults."""
        planner_class = self.planner_class()
        if not self.grid:
            return planner_class(si)
        if self.weighted:
            return planner_class(si, resolution=resolution, weight=weight)
        if weight != 1.0:
            raise GridplanInputError(
                f"planner {self.name} takes no heuristic weight; give --weight 1 or choose a "
                f"planner that takes one ({', '.join(weighted_planners())})"
            )
        return planner_class(si, resolution=resolution)


_ENTRIES: dict[str, PlannerEntry] = {}


def register(entry: PlannerEntry) -> PlannerEntry:
    """Make ``entry``'s planner known by its name (a name registered again is replaced)."""
    _ENTRIES[entry.name] = entry
    return entry


def unregister(name: str) -> None:
    """Forget the planner ``name`` (a planner a plugin or a test registered)."""
    _ENTRIES.pop(name, None)


def planner_names() -> tuple[str, ...]:
    """Every planner's name, in the order registered (ours first, then OMPL's)."""
    return tuple(_ENTRIES)


def grid_planners() -> tuple[str, ...]:
    """The names of our grid planners (GridPlanner subclasses), in the order registered."""
    return tuple(name for name, entry in _ENTRIES.items() if entry.grid)


def weighted_planners() -> tuple[str, ...]:
    """The names of the planners that take a heuristic ``weight``."""
    return tuple(name for name, entry in _ENTRIES.items() if entry.weighted)


def planner_entry(name: str) -> PlannerEntry:
    """The entry of ``name``; GridplanInputError naming the known ones for another."""
    if name not in _ENTRIES:
        raise GridplanInputError(f"unknown planner {name!r}; choose one of {', '.join(_ENTRIES)}")
    return _ENTRIES[name]


def make_planner(name: str, si: Any, resolution: float, weight: float = 1.0) -> Any:
    """The planner ``name`` on ``si`` (``PlannerEntry.make``)."""
    return planner_entry(name).make(si, resolution, weight)


def colour(name: str) -> str:
    """How figures draw planner ``name``: its entry's colour (grey for a name unknown)."""
    entry = _ENTRIES.get(name)
    return entry.colour if entry is not None else PlannerEntry(name, "").colour


# The paper's three, then ours beyond the paper, then OMPL's, in the colours the figures
# have always drawn them in.
_OURS = "gridplan_ompl.planners"
for _entry in (
    PlannerEntry("GridAStar", f"{_OURS}.grid_astar:GridAStar", True, True, "tab:orange"),
    PlannerEntry("ModifiedAStar", f"{_OURS}.modified_astar:ModifiedAStar", True, True, "tab:blue"),
    PlannerEntry("JumpAStar", f"{_OURS}.jump_astar:JumpAStar", True, True, "tab:red"),
    PlannerEntry(
        "JumpPointSearch", f"{_OURS}.jump_point_search:JumpPointSearch", True, True, "tab:pink"
    ),
    PlannerEntry("ThetaStar", f"{_OURS}.theta_star:ThetaStar", True, False, "tab:cyan"),
    PlannerEntry("RRTConnect", "ompl.geometric:RRTConnect", colour="tab:green"),
    PlannerEntry("RRTstar", "ompl.geometric:RRTstar", colour="tab:purple"),
    PlannerEntry("PRMstar", "ompl.geometric:PRMstar", colour="tab:brown"),
    # og.BITstar is k-nearest BIT* by default, which OMPL names kBITstar (it keeps the name
    # BITstar for the r-disc variant): the entry follows OMPL, so every output agrees.
    PlannerEntry("kBITstar", "ompl.geometric:BITstar", colour="tab:olive"),
):
    register(_entry)


# The objectives ``ObjectiveChoice`` names, as ``--objective`` spells them.
OBJECTIVES = ("length", "clearance")


@dataclass(frozen=True)
class ObjectiveChoice:
    """An optimization objective by name, as plain data (a study's configuration keeps it,
    a Dask task carries it): ``length``, OMPL's path length (what every planner optimises
    without an objective), or ``clearance``, ``ClearanceObjective`` with its
    ``inflation_radius`` (m) and ``cost_scaling_factor`` (1/m). ``make(si, resolution)``
    makes the objective itself."""

    name: str = "length"
    inflation_radius: float = INFLATION_RADIUS
    cost_scaling_factor: float = COST_SCALING_FACTOR

    @classmethod
    def parse(cls, text: str) -> ObjectiveChoice:
        """``length``, ``clearance`` or ``clearance:RADIUS,SCALE`` (e.g.
        ``clearance:0.6,3.0``); GridplanInputError saying what is accepted otherwise."""
        name, _, parameters = text.strip().partition(":")
        if name not in OBJECTIVES:
            raise GridplanInputError(f"unknown objective {text!r}; {OBJECTIVE_FIX}")
        if name == "length" and parameters:
            raise GridplanInputError(f"objective {text!r}: length takes no parameters")
        if not parameters:
            return cls(name)
        values = parameters.split(",")
        if len(values) != 2:
            raise GridplanInputError(
                f"objective {text!r}: give clearance:RADIUS,SCALE, both numbers, e.g. "
                "clearance:0.6,3.0 (Nav2's inflation radius in m, cost scaling factor in 1/m)"
            )
        radius, scale = (_number(value, text) for value in values)
        return cls(
            name,
            positive_number(radius, f"objective {text!r}: the inflation radius (m)"),
            non_negative_number(scale, f"objective {text!r}: the cost scaling factor (1/m)"),
        )

    @property
    def is_length(self) -> bool:
        """Is this path length (what every planner optimises without an objective)?"""
        return self.name == "length"

    def make(self, si: Any, resolution: float) -> Any:
        """The ``ob.OptimizationObjective`` on ``si`` this choice names, integrated (a
        clearance objective) at a diagonal move of the grid of ``resolution``: the grid
        planners at that resolution optimise it exactly, and every planner is measured
        by the same objective."""
        if self.is_length:
            from ompl import base as ob

            return ob.PathLengthOptimizationObjective(si)
        from .objectives import ClearanceObjective

        return ClearanceObjective(
            si,
            self.inflation_radius,
            self.cost_scaling_factor,
            integration_step=math.sqrt(2.0) * resolution,
        )

    def __str__(self) -> str:
        if self.is_length:
            return self.name
        return f"{self.name}:{self.inflation_radius:g},{self.cost_scaling_factor:g}"


PATH_LENGTH = ObjectiveChoice()
OBJECTIVE_FIX = (
    "choose length, or clearance[:RADIUS,SCALE] (e.g. clearance:0.6,3.0: Nav2's inflation "
    "radius in m and cost scaling factor in 1/m)"
)


def _number(text: str, objective: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise GridplanInputError(
            f"objective {objective!r}: {text.strip()!r} is not a number; {OBJECTIVE_FIX}"
        ) from None
