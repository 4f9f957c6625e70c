"""Checks of user-supplied values: one rule for what counts as a number or a point.

Each check returns the value as a plain float (or pair of floats) or raises
GridplanInputError naming the value, what it must be and, where given, how to fix it.
Booleans are not numbers here, although Python lets ``True`` pass as 1.
"""

from __future__ import annotations

import math
from numbers import Real

from .errors import GridplanInputError

Point = tuple[float, float]

# The seed of the commands that draw random numbers, unless given one: the same command
# gives the same files.
DEFAULT_SEED = 1
# OMPL's seeds are unsigned 32-bit numbers, and it ignores 0.
MAX_SEED = 2**32 - 1


def is_finite_number(value: object) -> bool:
    """Is ``value`` a real, finite number (and not a bool)?"""
    return isinstance(value, Real) and not isinstance(value, bool) and math.isfinite(value)


def finite_number(value: object, what: str, fix: str = "") -> float:
    """``value`` as a float, if it is a finite number."""
    if not is_finite_number(value):
        raise GridplanInputError(f"{what} must be a finite number, got {value!r}{_hint(fix)}")
    return float(value)  # type: ignore[arg-type]


def positive_number(value: object, what: str, fix: str = "") -> float:
    """``value`` as a float, if it is a finite number > 0."""
    if not (is_finite_number(value) and value > 0):  # type: ignore[operator]
        raise GridplanInputError(f"{what} must be a finite number > 0, got {value!r}{_hint(fix)}")
    return float(value)  # type: ignore[arg-type]


def non_negative_number(value: object, what: str, fix: str = "") -> float:
    """``value`` as a float, if it is a finite number >= 0."""
    if not (is_finite_number(value) and value >= 0):  # type: ignore[operator]
        raise GridplanInputError(f"{what} must be a finite number >= 0, got {value!r}{_hint(fix)}")
    return float(value)  # type: ignore[arg-type]


def point(value: object, what: str) -> Point:
    """An (x, y) pair of finite floats from a pair of numbers or numeric strings."""
    try:
        x, y = (float(v) for v in value)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise GridplanInputError(
            f"{what} must be an (x, y) pair in metres, got {value!r}"
        ) from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise GridplanInputError(f"{what} must be finite, got ({x:g}, {y:g})")
    return (x, y)


def seed(value: object) -> int:
    """``value`` if it is a seed OMPL takes: a whole number from 1 to MAX_SEED."""
    if not (isinstance(value, int) and not isinstance(value, bool) and 1 <= value <= MAX_SEED):
        raise GridplanInputError(
            f"the seed must be a whole number from 1 to {MAX_SEED}, got {value!r}"
        )
    return value


def _hint(fix: str) -> str:
    return f"; {fix}" if fix else ""
