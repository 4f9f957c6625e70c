"""The planners a study can compare, by name: ours and OMPL's."""

from __future__ import annotations

from collections.abc import Callable

from ompl import base as ob
from ompl import geometric as og

from ..errors import GridplanInputError
from ..planners import GridAStar, JumpAStar, JumpPointSearch, ModifiedAStar, ThetaStar
from .paper import PAPER_PLANNERS

PlannerFactory = Callable[[ob.SpaceInformation, float], ob.Planner]


# Each planner's getName() is its key here: the name a user types is the name every output
# shows. The keys are config.PLANNER_NAMES, in its order.
PLANNER_FACTORIES: dict[str, PlannerFactory] = {
    "GridAStar": lambda si, resolution: GridAStar(si, resolution=resolution),
    "ModifiedAStar": lambda si, resolution: ModifiedAStar(si, resolution=resolution),
    "JumpAStar": lambda si, resolution: JumpAStar(si, resolution=resolution),
    "JumpPointSearch": lambda si, resolution: JumpPointSearch(si, resolution=resolution),
    "ThetaStar": lambda si, resolution: ThetaStar(si, resolution=resolution),
    "RRTConnect": lambda si, resolution: og.RRTConnect(si),
    "RRTstar": lambda si, resolution: og.RRTstar(si),
    "PRMstar": lambda si, resolution: og.PRMstar(si),
    # og.BITstar is k-nearest BIT* by default, which OMPL names kBITstar (it keeps the
    # name BITstar for the r-disc variant): the key follows OMPL, so every output agrees.
    "kBITstar": lambda si, resolution: og.BITstar(si),
}
# The grid planners: the paper's three, then those beyond the paper.
GRID_PLANNERS = (*PAPER_PLANNERS, "JumpPointSearch", "ThetaStar")


def make_planner(name: str, si: ob.SpaceInformation, resolution: float) -> ob.Planner:
    """The planner ``name`` of ``PLANNER_FACTORIES`` (grid planners at ``resolution``)."""
    if name not in PLANNER_FACTORIES:
        raise GridplanInputError(
            f"unknown planner {name!r}; choose one of {', '.join(PLANNER_FACTORIES)}"
        )
    return PLANNER_FACTORIES[name](si, resolution)
