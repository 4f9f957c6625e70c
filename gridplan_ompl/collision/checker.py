"""OMPL state validity checkers backed by a validity model (FCL, or the occupancy disk test).

A model answers ``is_valid(x, y)``, ``are_valid(points)``,
``interior_motions_valid(starts, ends, segments)``, ``free_radii(points)`` and
``clearance(x, y)`` / ``clearances(points, up_to)``; the checker hands OMPL's per-state
queries (``isValid``, ``clearance``) to the model and offers the others as the batch
queries of ``batch_validity``.
Its ``content_digest`` names everything the answers depend on, so that a grid built from
them can be kept on disk (``grid/cache.py``).
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np
from ompl import base as ob

from .model import CollisionModel


class ValidityModel(Protocol):
    """What a validity checker asks its model: points (x, y in m) valid or not, one by one
    or in batches, and a digest of what the answers depend on."""

    def is_valid(self, x: float, y: float) -> bool:
        """Is the robot standing at (x, y) (m) collision-free?"""

    def content_digest(self) -> bytes:
        """A digest of everything the answers depend on: equal digests, equal answers."""

    def are_valid(self, points: np.ndarray) -> np.ndarray:
        """``is_valid`` of each row (x, y) of an (N, 2) array, as an (N,) bool array."""

    def interior_motions_valid(
        self, starts: np.ndarray, ends: np.ndarray, segments: int
    ) -> np.ndarray:
        """For straight motions between the rows of ``starts`` and ``ends``: are the states at
        fractions k / segments, 0 < k < segments, all valid? (N,) bool."""

    def free_radii(self, points: np.ndarray) -> np.ndarray:
        """Per row (x, y): -inf where invalid, else a radius (m) within which every
        position is valid."""

    def clearance(self, x: float, y: float) -> float:
        """The distance (m) from the robot's outline at (x, y) to the nearest obstacle."""

    def clearances(self, points: np.ndarray, up_to: float = math.inf) -> np.ndarray:
        """``clearance`` of each row (x, y), exact where below ``up_to``."""


class ModelValidityChecker(ob.StateValidityChecker):
    """Valid states are the ones ``model`` accepts; its batch answers equal ``isValid``'s
    state by state (and ``checkMotion``'s motion by motion)."""

    def __init__(self, si: ob.SpaceInformation, model: ValidityModel) -> None:
        super().__init__(si)
        self.model = model

    def isValid(self, state: ob.State) -> bool:
        """Is the robot at the state's (x, y) collision-free? OMPL's per-state query."""
        return self.model.is_valid(state[0], state[1])

    def are_valid(self, points: np.ndarray) -> np.ndarray:
        """``isValid`` of each row (x, y) of an (N, 2) array, as an (N,) bool array."""
        return self.model.are_valid(points)

    def content_digest(self) -> bytes:
        """A digest of everything the answers depend on (the model's geometry, robot and margin)."""
        return self.model.content_digest()

    def interior_motions_valid(
        self, starts: np.ndarray, ends: np.ndarray, segments: int
    ) -> np.ndarray:
        """For straight motions between the rows of ``starts`` and ``ends``: are the states at
        fractions k / segments, 0 < k < segments, all valid? (N,) bool."""
        return self.model.interior_motions_valid(starts, ends, segments)

    def free_radii(self, points: np.ndarray) -> np.ndarray:
        """Per row (x, y): -inf where invalid, else a radius (m) within which every state is
        valid."""
        return self.model.free_radii(points)

    def clearance(self, state: ob.State) -> float:
        """OMPL's clearance: the distance (m) from the robot's outline to the nearest
        obstacle."""
        return self.model.clearance(state[0], state[1])

    def clearances(self, points: np.ndarray, up_to: float = math.inf) -> np.ndarray:
        """``clearance`` of each row (x, y) of an (N, 2) array, exact where below ``up_to``."""
        return self.model.clearances(points, up_to)


class FclValidityChecker(ModelValidityChecker):
    """Valid states place the robot cylinder free of the world's surfaces and solids;
    ``clearance`` is FCL's distance from the cylinder to the mesh, and ``free_radii``
    offers batch_validity's free-radius query (how far each position may move and stay
    valid), which certifies grid moves without their intermediate states."""

    model: CollisionModel

    def __init__(self, si: ob.SpaceInformation, model: CollisionModel) -> None:
        super().__init__(si, model)
