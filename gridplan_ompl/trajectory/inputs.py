"""Reads the path given to time_parameterize and checks its options."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..checks import is_finite_number
from ..errors import GridplanInputError
from .geometry import FloatArray

MODES = ("smooth", "exact")


def path_points(path: Any) -> FloatArray:
    """(N, 2) float array of an ``og.PathGeometric`` or of an (N, 2) array-like."""
    if hasattr(path, "getStateCount") and hasattr(path, "getState"):
        states = (path.getState(i) for i in range(path.getStateCount()))
        points = np.array([(s[0], s[1]) for s in states], dtype=float).reshape(-1, 2)
    else:
        try:
            points = np.asarray(path, dtype=float)
        except (TypeError, ValueError) as err:
            raise GridplanInputError(
                f"path must be an og.PathGeometric or an (N, 2) array of x, y in metres ({err})"
            ) from None
    if points.ndim != 2 or points.shape[1] != 2:
        raise GridplanInputError(
            f"path has shape {points.shape}; pass an og.PathGeometric or an (N, 2) array of x, y"
        )
    if len(points) == 0:
        raise GridplanInputError("path has no points; pass at least the start point")
    bad = np.flatnonzero(~np.isfinite(points).all(axis=1))
    if bad.size:
        i = int(bad[0])
        raise GridplanInputError(
            f"path point {i} is ({points[i, 0]}, {points[i, 1]}); coordinates must be finite"
        )
    return points


def check_options(mode: Any, si: Any, tolerance: Any, start_heading: Any) -> None:
    """GridplanInputError unless ``mode`` is a known one, smooth mode has ``si`` and a finite
    positive ``tolerance`` (m), and ``start_heading`` is None or finite (rad)."""
    if mode not in MODES:
        raise GridplanInputError(f"mode is {mode!r}; use one of {', '.join(map(repr, MODES))}")
    if mode == "smooth":
        if si is None:
            raise GridplanInputError(
                "smooth mode needs si to re-check blended corners; "
                "pass si=ss.getSpaceInformation() or use mode='exact'"
            )
        if not is_finite_number(tolerance) or tolerance <= 0:
            raise GridplanInputError(
                f"tolerance is {tolerance!r}; smooth mode needs a finite deviation > 0 in metres"
            )
    if start_heading is not None and not is_finite_number(start_heading):
        raise GridplanInputError(
            f"start_heading is {start_heading!r}; give a finite heading in radians or None"
        )
