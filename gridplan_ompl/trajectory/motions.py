"""The rest-to-rest pieces a trajectory is made of: drives and turns in place.

Each piece is a curve in (l, theta), distance travelled and heading, over a path parameter
``s`` in ``[0, length]``: arc length for a drive, turned angle for a turn. Pieces meet
where the robot is at rest, so each is time-parameterised on its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .geometry import COLLINEAR_ANGLE, Blend, FloatArray, Section

# TOPP-RA gridpoint spacing: lines and turns have constant joint-space direction, so a
# coarse grid is exact there; on clothoids the constraints change along the curve.
LINE_STEP = 0.02
CURVE_STEP = 0.005
TURN_STEP = 0.02
MIN_LINE_INTERVALS = 4
MIN_CURVE_INTERVALS = 16
MIN_TURN_INTERVALS = 8
# Fraction of the last grid interval of a section by which its end gridpoint precedes the break.
BREAK_OFFSET = 1e-3
# Blends leave gaps of rounding size where they meet; a line shorter than this is one.
GAP = 1e-9


@dataclass(frozen=True)
class Drive:
    """Driving forward along consecutive sections (lines and clothoids)."""

    sections: tuple[Section, ...]

    @cached_property
    def breaks(self) -> FloatArray:
        return np.concatenate(([0.0], np.cumsum([section.length for section in self.sections])))

    @property
    def length(self) -> float:
        """The drive's length (m): the sum of its sections'."""
        return float(self.breaks[-1])

    def gridpoints(self) -> FloatArray:
        """Gridpoints with a close pair at each break between sections.

        The curvature's slope (and so the wheel acceleration for a given path speed) jumps
        at a break, and toppra evaluates the path at gridpoints only: the extra point just
        before a break makes it constrain the interval ending there by the section it
        belongs to, not the next one.
        """
        pieces = []
        for section, start in zip(self.sections, self.breaks, strict=False):
            if section.kind == "line":
                n = max(math.ceil(section.length / LINE_STEP), MIN_LINE_INTERVALS)
            else:
                n = max(math.ceil(section.length / CURVE_STEP), MIN_CURVE_INTERVALS)
            grid = start + np.linspace(0.0, section.length, n + 1)
            grid[-1] = grid[-1] - BREAK_OFFSET * (grid[-1] - grid[-2])
            pieces.append(grid)
        pieces.append([self.length])
        return np.concatenate(pieces)

    def _split(self, s: FloatArray) -> tuple[np.ndarray, FloatArray]:
        index = np.searchsorted(self.breaks, s, side="right") - 1
        index = np.clip(index, 0, len(self.sections) - 1)
        return index, s - self.breaks[index]

    def travel_heading(self, s: FloatArray, order: int) -> FloatArray:
        """(l, theta) or their ``order``-th derivatives in s, shape (n, 2)."""
        index, arc = self._split(s)
        heading = np.empty_like(s)
        for i, section in enumerate(self.sections):
            here = index == i
            heading[here] = section.heading_at(arc[here], order)
        travel = (s, np.ones_like(s), np.zeros_like(s))[order]
        return np.stack((travel, heading), axis=1)

    def positions(self, s: FloatArray) -> FloatArray:
        """Positions (x, y in m), an (N, 2) array, at path positions ``s`` (arc length, m)."""
        index, arc = self._split(s)
        out = np.empty((len(s), 2))
        for i, section in enumerate(self.sections):
            here = index == i
            out[here] = section.positions(arc[here])
        return out


@dataclass(frozen=True)
class Turn:
    """Turning in place at ``position`` from ``heading`` by ``angle`` (signed, rad)."""

    position: FloatArray
    heading: float
    angle: float

    @property
    def length(self) -> float:
        """The turn's path length: its angle's magnitude (rad)."""
        return abs(self.angle)

    def gridpoints(self) -> FloatArray:
        """TOPP-RA's gridpoints along the turn (rad), at most TURN_STEP apart."""
        n = max(math.ceil(self.length / TURN_STEP), MIN_TURN_INTERVALS)
        return np.linspace(0.0, self.length, n + 1)

    def travel_heading(self, s: FloatArray, order: int) -> FloatArray:
        """Per path position ``s``: distance travelled (0) and heading (order 0), or their
        derivatives along ``s`` (orders 1 and 2), as an (N, 2) array."""
        sign = math.copysign(1.0, self.angle)
        heading = (self.heading + sign * s, np.full_like(s, sign), np.zeros_like(s))[order]
        return np.stack((np.zeros_like(s), heading), axis=1)

    def positions(self, s: FloatArray) -> FloatArray:
        """The turn's position (x, y in m) at every path position ``s``: it stands still."""
        return np.tile(self.position, (len(s), 1))


Motion = Drive | Turn


def plan_motions(
    points: FloatArray,
    headings: FloatArray,
    blends: list[Blend | None],
    start_heading: float | None,
) -> list[Motion]:
    """Drives along the polyline, rounded by ``blends`` (one per interior vertex, None to stop
    there), with turns in place at the start (towards ``headings[0]``) and at each stop."""
    motions: list[Motion] = []
    if len(points) < 2:
        return motions
    if start_heading is not None and abs(headings[0] - start_heading) > COLLINEAR_ANGLE:
        motions.append(Turn(points[0], start_heading, float(headings[0]) - start_heading))
    sections: list[Section] = []
    cursor = points[0]
    for i, heading in enumerate(headings):
        blend = blends[i] if i < len(blends) else None
        curve = blend.sections() if blend is not None else None
        line_end = curve[0].start if curve is not None else points[i + 1]
        if math.dist(cursor, line_end) > GAP:
            length = math.dist(cursor, line_end)
            sections.append(Section("line", cursor, line_end, float(heading), length))
        if curve is not None:
            sections.extend(curve)
            cursor = curve[1].end
            continue
        motions.append(Drive(tuple(sections)))
        sections = []
        cursor = points[i + 1]
        if i + 1 < len(headings):
            turn = float(headings[i + 1] - heading)
            motions.append(Turn(points[i + 1], float(heading), turn))
    return motions
