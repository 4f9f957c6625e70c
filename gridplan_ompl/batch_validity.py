"""What a fast validity checker may offer, and the one way every caller uses it.

OMPL asks a ``StateValidityChecker`` one state at a time, which from Python costs a
binding call per state. A checker may also offer batch queries over numpy arrays (the
protocols below; ``FclValidityChecker`` offers all three). The functions here are how the grid
planners and the trajectory stage ask: the batch query where the checker offers it, else
``si.isValid`` / ``si.checkMotion`` one by one, with the same answers either way. Work is
split into chunks so that a caller can stop between them. A checker offers a query by
a method of its class (as ``issubclass`` sees the protocols).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, overload, runtime_checkable

import numpy as np
from ompl import base as ob

from .errors import GridplanInputError

# Points (or motions) per batch: a few ms of work even where many need FCL.
POINTS_PER_CHUNK = 20_000
# States checked one by one between two polls of should_stop.
STATES_PER_POLL = 500


@runtime_checkable
class BatchStateChecker(Protocol):
    """A checker that decides whole arrays of states at once (``are_valid``)."""

    def are_valid(self, points: np.ndarray) -> np.ndarray:
        """``isValid`` of each row (x, y) of an (N, 2) array, as an (N,) bool array."""
        ...


@runtime_checkable
class FreeRadiusChecker(Protocol):
    """A checker that certifies a free disk around each state (``free_radii``)."""

    def free_radii(self, points: np.ndarray) -> np.ndarray:
        """For each row (x, y) of an (N, 2) array: -inf where ``isValid`` is false, else a
        radius r >= 0 such that every state closer than r to it is valid too; (N,) float."""
        ...


@runtime_checkable
class BatchMotionChecker(Protocol):
    """A checker that decides straight motions in batches (``interior_motions_valid``)."""

    def interior_motions_valid(
        self, starts: np.ndarray, ends: np.ndarray, segments: int
    ) -> np.ndarray:
        """For straight motions between valid endpoints (rows of (N, 2) arrays): are the
        states at fractions k / segments, 0 < k < segments, all valid? (N,) bool."""
        ...


@runtime_checkable
class ClearanceChecker(Protocol):
    """A checker that gives the clearance of whole arrays of states (``clearances``)."""

    def clearances(self, points: np.ndarray, up_to: float) -> np.ndarray:
        """``clearance`` (OMPL's: the distance from the robot to the nearest obstacle) of
        each row of an (N, 2) array, exact where below ``up_to``; (N,) float."""
        ...


def _never() -> bool:
    return False


_OFFERS: dict[tuple[type, type], bool] = {}


def offers(checker: object, protocol: type) -> bool:
    """Does the checker's class offer ``protocol``? Decided once per class: typing's
    isinstance check of a protocol takes about 20 us on Python 3.11, a tenth of a warm
    query on a small map."""
    key = (type(checker), protocol)
    if key not in _OFFERS:
        _OFFERS[key] = issubclass(*key)
    return _OFFERS[key]


@overload
def states_valid(si: ob.SpaceInformation, points: np.ndarray) -> np.ndarray: ...
@overload
def states_valid(
    si: ob.SpaceInformation, points: np.ndarray, should_stop: Callable[[], bool]
) -> np.ndarray | None: ...
def states_valid(
    si: ob.SpaceInformation, points: np.ndarray, should_stop: Callable[[], bool] = _never
) -> np.ndarray | None:
    """Validity of each (x, y) row of ``points``, or None if ``should_stop()`` became true."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    checker = si.getStateValidityChecker()
    valid = np.empty(len(points), dtype=bool)
    if offers(checker, BatchStateChecker):
        for first in range(0, len(points), POINTS_PER_CHUNK):
            if should_stop():
                return None
            chunk = points[first : first + POINTS_PER_CHUNK]
            valid[first : first + len(chunk)] = _answer(
                checker.are_valid(chunk), len(chunk), "are_valid"
            )
        return valid
    # The Python wrapper owns this state: si.freeState on it would free it twice.
    state = si.allocState()
    # The checker's own isValid: si.isValid adds a third to a Python checker's call.
    is_valid = checker.isValid
    for k, (x, y) in enumerate(points.tolist()):
        if k % STATES_PER_POLL == 0 and should_stop():
            return None
        state[0], state[1] = x, y
        valid[k] = is_valid(state)
    return valid


@overload
def free_radii(si: ob.SpaceInformation, points: np.ndarray) -> np.ndarray: ...
@overload
def free_radii(
    si: ob.SpaceInformation, points: np.ndarray, should_stop: Callable[[], bool]
) -> np.ndarray | None: ...
def free_radii(
    si: ob.SpaceInformation, points: np.ndarray, should_stop: Callable[[], bool] = _never
) -> np.ndarray | None:
    """``FreeRadiusChecker.free_radii`` of each (x, y) row of ``points`` where the checker
    offers it, else 0 for valid and -inf for invalid states; None if ``should_stop()``
    became true."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    checker = si.getStateValidityChecker()
    if not offers(checker, FreeRadiusChecker):
        valid = states_valid(si, points, should_stop)
        return None if valid is None else np.where(valid, 0.0, -np.inf)
    radii = np.empty(len(points))
    for first in range(0, len(points), POINTS_PER_CHUNK):
        if should_stop():
            return None
        chunk = points[first : first + POINTS_PER_CHUNK]
        radii[first : first + len(chunk)] = _answer(
            checker.free_radii(chunk), len(chunk), "free_radii", float
        )
    return radii


@overload
def motions_valid(si: ob.SpaceInformation, starts: np.ndarray, ends: np.ndarray) -> np.ndarray: ...
@overload
def motions_valid(
    si: ob.SpaceInformation,
    starts: np.ndarray,
    ends: np.ndarray,
    should_stop: Callable[[], bool],
) -> np.ndarray | None: ...
def motions_valid(
    si: ob.SpaceInformation,
    starts: np.ndarray,
    ends: np.ndarray,
    should_stop: Callable[[], bool] = _never,
) -> np.ndarray | None:
    """``si.checkMotion`` of straight motions whose endpoints are known valid, or None if
    ``should_stop()`` became true."""
    starts = np.asarray(starts, dtype=float).reshape(-1, 2)
    ends = np.asarray(ends, dtype=float).reshape(-1, 2)
    checker = si.getStateValidityChecker()
    valid = np.empty(len(starts), dtype=bool)
    if offers(checker, BatchMotionChecker):
        counts = _segment_counts(si, starts, ends)
        for segments in np.unique(counts).tolist():
            members = np.flatnonzero(counts == segments)
            for first in range(0, len(members), POINTS_PER_CHUNK):
                if should_stop():
                    return None
                chunk = members[first : first + POINTS_PER_CHUNK]
                answer = checker.interior_motions_valid(starts[chunk], ends[chunk], segments)
                valid[chunk] = _answer(answer, len(chunk), "interior_motions_valid")
        return valid
    if type(si.getMotionValidator()) is not ob.MotionValidator:
        return _checked_motions(si, starts, ends, should_stop)
    return _interiors_one_by_one(si, checker, starts, ends, should_stop)


def _interiors_one_by_one(
    si: ob.SpaceInformation,
    checker: ob.StateValidityChecker,
    starts: np.ndarray,
    ends: np.ndarray,
    should_stop: Callable[[], bool],
) -> np.ndarray | None:
    """OMPL's discrete motion validator on motions between valid states, asking the
    checker about their interior states one by one (``checkMotion`` would ask about the
    end state again); a motion of one segment has none."""
    counts = _segment_counts(si, starts, ends)
    valid = np.ones(len(starts), dtype=bool)
    motions = np.flatnonzero(counts > 1)
    if len(motions) == 0:
        return valid
    interior = counts[motions] - 1
    owner = np.repeat(motions, interior)
    # Step k of each motion, k = 1 .. segments - 1, as OMPL interpolates it.
    steps = np.arange(len(owner)) - np.repeat(np.cumsum(interior) - interior, interior) + 1
    t = steps / counts[owner]
    points = starts[owner] + (ends[owner] - starts[owner]) * t[:, None]
    state = si.allocState()
    is_valid = checker.isValid
    failed = -1
    asked = 0
    for motion, x, y in zip(owner.tolist(), *points.T.tolist(), strict=True):
        if motion == failed:
            continue
        if asked % STATES_PER_POLL == 0 and should_stop():
            return None
        asked += 1
        state[0], state[1] = x, y
        if not is_valid(state):
            valid[motion] = False
            failed = motion
    return valid


def _checked_motions(
    si: ob.SpaceInformation,
    starts: np.ndarray,
    ends: np.ndarray,
    should_stop: Callable[[], bool],
) -> np.ndarray | None:
    """``si.checkMotion`` of each motion, for a motion validator of the user's own."""
    valid = np.empty(len(starts), dtype=bool)
    a, b = si.allocState(), si.allocState()
    for k in range(len(starts)):
        if k % STATES_PER_POLL == 0 and should_stop():
            return None
        a[0], a[1] = starts[k]
        b[0], b[1] = ends[k]
        valid[k] = si.checkMotion(a, b)
    return valid


def _segment_counts(si: ob.SpaceInformation, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """How many segments OMPL's discrete motion validator splits each motion into, computed
    as OMPL does (``StateSpace::validSegmentCount`` over ``RealVectorStateSpace::distance``,
    the same floating-point steps): a 5 cm grid move may be 5 or 6 segments depending on
    the last bits of its cell centres."""
    space = si.getStateSpace()
    diff = starts - ends
    distance = np.sqrt(diff[:, 0] * diff[:, 0] + diff[:, 1] * diff[:, 1])
    segments = np.ceil(distance / space.getLongestValidSegmentLength()).astype(np.int64)
    return space.getValidSegmentCountFactor() * segments


def _answer(answer: object, count: int, method: str, kind: type = bool) -> np.ndarray:
    values: np.ndarray = np.asarray(answer, dtype=kind)
    if values.shape != (count,):
        raise GridplanInputError(
            f"the validity checker's {method} returned shape {values.shape} for {count} "
            f"queries; it must return one {kind.__name__} per query"
        )
    return values


def clearances(si: ob.SpaceInformation, points: np.ndarray, up_to: float) -> np.ndarray:
    """The checker's clearance of each (x, y) row of ``points``: batched where it offers
    it, else ``clearance`` state by state (OMPL's StateValidityChecker has one; a checker
    that does not override it says 0 everywhere)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    checker = si.getStateValidityChecker()
    if offers(checker, ClearanceChecker):
        return _answer(checker.clearances(points, up_to), len(points), "clearances", float)
    state = si.allocState()
    answers = np.empty(len(points))
    for k, (x, y) in enumerate(points.tolist()):
        state[0], state[1] = x, y
        answers[k] = checker.clearance(state)
    return answers
