"""Optimization objectives the grid planners optimise exactly on their graph.

A grid planner reads the problem definition's objective. Path length (no objective, or
OMPL's ``PathLengthOptimizationObjective``) is its native cost. ``ClearanceObjective`` is
ours: the cost of a motion is the integral along it of a Nav2-style inflation factor
that rises near obstacles, and OMPL's own planners (RRT*, BIT*, ...) optimise the same
objective through its ``motionCost``. A ``MultiOptimizationObjective`` of those two is
their weighted sum. On the grid each such objective is a cost factor per cell: a move
costs its length times the mean factor of its two ends, exactly the objective's
``motionCost`` between the two cell centres when its integration step is no shorter than
a diagonal move (``integration_step``; the command line and studies choose it so).
Any other objective is refused by name (``cell_factors``).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from ompl import base as ob

from ..batch_validity import clearances, states_valid
from ..checks import non_negative_number, positive_number
from ..constants import COST_SCALING_FACTOR, INFLATION_RADIUS
from ..errors import GridplanInputError
from ..grid import GridSpec


class ClearanceObjective(ob.OptimizationObjective):
    """Path cost that keeps away from obstacles, as Nav2's inflation layer and Smac
    Planner 2D weigh a costmap: a motion costs its length times the mean of its two
    ends' factors, ``1 + cost_travel_multiplier * exp(-cost_scaling_factor * (d -
    inscribed))`` where d, the distance from the robot's centre to the nearest obstacle,
    is less than ``inflation_radius``, and 1 beyond it.

    Distances are measured from the robot's centre, as Nav2 measures them: d is the
    validity checker's ``clearance`` (from the robot's outline to the nearest obstacle,
    OMPL's meaning; ours give it) plus the robot's radius, ``inscribed`` (Nav2's inscribed
    radius), which our checkers know; for another checker it is 0, so its clearance is
    taken as the centre's distance. Parameter names and defaults are Nav2's
    (``inflation_radius`` 0.55 m, ``cost_scaling_factor`` 10 per m: constants.py) and Smac Planner
    2D's (``cost_travel_multiplier`` 2: a cell touching an obstacle costs three times a
    free one).

    A motion's cost is the trapezoid rule of that integral: the motion is cut into the
    fewest equal pieces no longer than ``integration_step`` (m), each costing its length
    times the mean factor at its ends, so that a long straight motion past an obstacle
    costs what passing it costs, not what its far ends do. The default step is the
    segment length at which ``si`` checks motions; a grid planner's moves are exact
    where the step is at least a diagonal move, ``sqrt(2)`` times its resolution.
    """

    def __init__(
        self,
        si: ob.SpaceInformation,
        inflation_radius: float = INFLATION_RADIUS,
        cost_scaling_factor: float = COST_SCALING_FACTOR,
        cost_travel_multiplier: float = 2.0,
        integration_step: float | None = None,
    ) -> None:
        super().__init__(si)
        self.inflation_radius = positive_number(inflation_radius, "inflation_radius (m)")
        self.cost_scaling_factor = non_negative_number(
            cost_scaling_factor, "cost_scaling_factor (1/m)"
        )
        self.cost_travel_multiplier = non_negative_number(
            cost_travel_multiplier, "cost_travel_multiplier"
        )
        self.integration_step = (
            si.getStateValidityCheckingResolution() * si.getMaximumExtent()
            if integration_step is None
            else positive_number(integration_step, "integration_step (m)")
        )
        self.description = (
            f"clearance (inflation radius {self.inflation_radius:g} m, cost scaling "
            f"{self.cost_scaling_factor:g}/m, travel multiplier {self.cost_travel_multiplier:g}, "
            f"integration step {self.integration_step:g} m)"
        )
        checker = si.getStateValidityChecker()
        self.inscribed = float(getattr(getattr(checker, "model", None), "radius", 0.0))

    def factor(self, clearance: np.ndarray | float) -> np.ndarray:
        """The cost factor at positions of the given clearances (robot outline to
        obstacle; ``clearance + inscribed`` is Nav2's distance)."""
        clearance = np.asarray(clearance, dtype=float)
        inflated = 1.0 + self.cost_travel_multiplier * np.exp(-self.cost_scaling_factor * clearance)
        return np.where(clearance + self.inscribed < self.inflation_radius, inflated, 1.0)

    def stateCost(self, state: ob.State) -> ob.Cost:
        """The cost factor at the state (OMPL's C++ planners use ``motionCost``)."""
        return ob.Cost(float(self.factor(self._clearance(state))))

    def motionCost(self, a: ob.State, b: ob.State) -> ob.Cost:
        """The trapezoid rule of the cost factor along the motion (see the class)."""
        si = self.getSpaceInformation()
        length = si.distance(a, b)
        # A move exactly one step long is one piece, whatever the rounding of its length.
        pieces = max(1, math.ceil(length / self.integration_step - 1e-9))
        along = np.linspace(0.0, 1.0, pieces + 1)[:, None]
        points = (1.0 - along) * (a[0], a[1]) + along * (b[0], b[1])
        factors = self.factor(clearances(si, points, self.inflation_radius - self.inscribed))
        return ob.Cost(length / pieces * float(factors.sum() - 0.5 * (factors[0] + factors[-1])))

    def motionCostHeuristic(self, a: ob.State, b: ob.State) -> ob.Cost:
        """The motion's length: every factor is at least 1, so it never overestimates."""
        return ob.Cost(self.getSpaceInformation().distance(a, b))

    def _clearance(self, state: ob.State) -> float:
        return self.getSpaceInformation().getStateValidityChecker().clearance(state)


def is_path_length(objective: ob.OptimizationObjective | None) -> bool:
    """Is ``objective`` plain path length (what the planners optimise natively)?"""
    return objective is None or type(objective) is ob.PathLengthOptimizationObjective


def clearance_needed(objective: ob.OptimizationObjective | None) -> float:
    """How far from obstacles the objective's cost still varies (0 for path length)."""
    return max(
        (part.inflation_radius - part.inscribed for part, _ in _weighted_parts(objective) if part),
        default=0.0,
    )


def integration_step(objective: ob.OptimizationObjective | None) -> float:
    """The finest integration step of the objective's clearance parts (inf for length):
    a grid whose moves are longer weighs them only approximately."""
    steps = [part.integration_step for part, _ in _weighted_parts(objective) if part]
    return min(steps, default=math.inf)


def cell_factors(
    objective: ob.OptimizationObjective | None,
    clearance: Callable[[], np.ndarray],
) -> np.ndarray | None:
    """Per cell, the factor a move's length is multiplied by at its ends for
    ``objective``, given the cells' clearances (asked for only when needed); None where
    the objective weighs length alone (its best path is the shortest).
    GridplanInputError for an objective the grid planners cannot optimise exactly."""
    parts = _weighted_parts(objective)
    if all(part is None for part, _ in parts):
        return None
    clearances = clearance()
    factors = np.zeros(len(clearances))
    for part, weight in parts:
        factors += weight * (1.0 if part is None else part.factor(clearances))
    return factors


# A grid and its cells' cost factors, (nx, ny), as ``cost_field`` gives them.
CostField = tuple[GridSpec, np.ndarray]


def cost_field(
    si: ob.SpaceInformation, objective: ob.OptimizationObjective | None, resolution: float
) -> CostField | None:
    """What ``objective`` costs where, to be drawn: the grid of ``resolution`` over the
    space and its cells' cost factors (``cell_factors``), (nx, ny), NaN where the robot
    cannot stand; None where the objective weighs length alone (nothing to draw)."""
    spec = GridSpec.from_space(si.getStateSpace(), resolution)
    centres = spec.cell_centres().reshape(-1, 2)
    factors = cell_factors(objective, lambda: clearances(si, centres, clearance_needed(objective)))
    if factors is None:
        return None
    factors = np.where(states_valid(si, centres), factors, np.nan)
    return spec, factors.reshape(spec.shape)


def _weighted_parts(
    objective: ob.OptimizationObjective | None,
) -> list[tuple[ClearanceObjective | None, float]]:
    """The objective as (part, weight) pairs, None standing for path length; refused
    where a part is neither."""
    if is_path_length(objective):
        return [(None, 1.0)]
    if isinstance(objective, ob.MultiOptimizationObjective):
        parts = []
        for k in range(objective.getObjectiveCount()):
            parts += [
                (part, weight * objective.getObjectiveWeight(k))
                for part, weight in _weighted_parts(objective.getObjective(k))
            ]
        return parts
    if isinstance(objective, ClearanceObjective):
        return [(objective, 1.0)]
    name = type(objective).__name__
    if isinstance(objective, ob.StateCostIntegralObjective):
        raise GridplanInputError(
            f"objective {name} is a StateCostIntegralObjective written in Python, whose "
            "stateCost OMPL's C++ never calls (RRT* would optimise path length under its "
            "name); override motionCost instead, or use gridplan_ompl.ClearanceObjective"
        )
    raise GridplanInputError(
        f"the grid planners cannot optimise objective {name} exactly on their graph; they "
        "optimise path length, gridplan_ompl.ClearanceObjective and weighted sums of the two "
        "(ompl.base.MultiOptimizationObjective)"
    )
