"""Test helpers: OMPL SpaceInformations on a square, free or with disc obstacles."""

from __future__ import annotations

import numpy as np
from ompl import base as ob


def free_si(half_side: float = 10.0) -> ob.SpaceInformation:
    """A set-up 2D SpaceInformation on [-half_side, half_side]^2 where every state is valid."""
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(-half_side)
    bounds.setHigh(half_side)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda state: True)
    si.setup()
    return si


class DiscChecker(ob.StateValidityChecker):
    """Valid outside the discs (x, y, radius): a point robot among round obstacles."""

    def __init__(self, si: ob.SpaceInformation, discs) -> None:
        super().__init__(si)
        self.discs = np.asarray(discs, dtype=float).reshape(-1, 3)

    def isValid(self, state: ob.State) -> bool:
        return bool(self.are_valid(np.array([[state[0], state[1]]]))[0])

    def are_valid(self, points: np.ndarray) -> np.ndarray:
        offsets = points[:, None, :] - self.discs[None, :, :2]
        return np.all(np.linalg.norm(offsets, axis=2) > self.discs[None, :, 2], axis=1)


def disc_si(discs, half_side: float = 10.0) -> ob.SpaceInformation:
    """Like free_si, with the discs (x, y, radius) as obstacles."""
    si = free_si(half_side)
    si.setStateValidityChecker(DiscChecker(si, discs))
    si.setup()
    return si
