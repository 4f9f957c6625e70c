"""Regular grids over a 2D state space: cell geometry, cell and move validity, move rules."""

from .spec import GridSpec
from .validity import ValidityGrid

__all__ = ["GridSpec", "ValidityGrid"]
