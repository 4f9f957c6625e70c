"""Polyline cleanup and curvature-continuous corner blends (symmetric clothoid pairs).

A corner is blended by two clothoids: curvature rises linearly from zero to a peak and
falls back to zero, so the heading's derivative stays continuous where the blend meets
the straight segments (a curvature jump would make the wheel speeds jump). The blend's
shape depends only on the corner's deflection; its size scales with the clothoid length.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from itertools import pairwise
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from scipy.special import fresnel

FloatArray = NDArray[np.float64]

# Points closer than this are one point: TOPP-RA cannot parameterise shorter motions.
REPEAT_DISTANCE = 1e-6
# Interior points whose direction change is below this are on a straight line.
COLLINEAR_ANGLE = 1e-6
# Tightest blend radius; a corner needing a tighter one is taken stop-turn-go. Such
# blends save only tenths of a second over stopping while their curvature grows as 1/R.
# With the default tolerance, corners beyond about 155 degrees end up here.
MIN_BLEND_RADIUS = 0.01
# Spacing of the points at which a blend is checked for collision.
CHECK_SPACING = 0.01


def clean_polyline(points: FloatArray) -> FloatArray:
    """Drop repeated consecutive points and interior points on a straight line. The first
    and the last point are kept as they are: of the points that repeat the path's end,
    the last one stays, so that a trajectory ends exactly where its path does."""
    kept = [points[0]]
    for point in points[1:]:
        if math.dist(point, kept[-1]) > REPEAT_DISTANCE:
            kept.append(point)
    while len(kept) > 1 and math.dist(kept[-2], points[-1]) <= REPEAT_DISTANCE:
        kept.pop()
    if len(kept) > 1:
        kept[-1] = points[-1]
    # Dropping a point changes its neighbours' turns, which may then fall below the angle.
    while True:
        cleaned = _drop_collinear(kept)
        if len(cleaned) == len(kept):
            return np.array(cleaned, dtype=float)
        kept = cleaned


def _drop_collinear(points: list[FloatArray]) -> list[FloatArray]:
    cleaned = points[:1]
    for here, ahead in pairwise(points[1:]):
        before = here - cleaned[-1]
        after = ahead - here
        turn = math.atan2(_cross(before, after), float(np.dot(before, after)))
        if abs(turn) > COLLINEAR_ANGLE:
            cleaned.append(here)
    return cleaned + points[-1:] if len(points) > 1 else cleaned


def wrap_angle(angle: float) -> float:
    """The angle in [-pi, pi)."""
    return angle - 2 * math.pi * math.floor((angle + math.pi) / (2 * math.pi))


def segment_headings(points: FloatArray, start_heading: float | None) -> FloatArray:
    """Heading of each segment, unwrapped so that consecutive headings differ by their turn.

    The first heading is the one closest to ``start_heading`` so that the initial turn in
    place is the shorter way round.
    """
    steps = np.diff(points, axis=0)
    raw = np.arctan2(steps[:, 1], steps[:, 0])
    first = (
        float(raw[0])
        if start_heading is None
        else start_heading + wrap_angle(float(raw[0]) - start_heading)
    )
    turns = [wrap_angle(float(b - a)) for a, b in pairwise(raw)]
    return first + np.concatenate(([0.0], np.cumsum(turns)))


def clothoid_offset(arc: FloatArray, sharpness: float) -> FloatArray:
    """Displacement (local frame, heading 0) after ``arc`` metres along a clothoid that
    starts with zero curvature and has curvature ``sharpness * arc``."""
    scale = math.sqrt(abs(sharpness) / math.pi)
    sin_part, cos_part = fresnel(scale * arc)
    return np.stack((cos_part / scale, math.copysign(1.0, sharpness) * sin_part / scale), axis=-1)


def _rotate(heading: float, vectors: FloatArray) -> FloatArray:
    c, s = math.cos(heading), math.sin(heading)
    return vectors @ np.array([[c, s], [-s, c]])


def _cross(a: FloatArray, b: FloatArray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


@dataclass(frozen=True)
class Section:
    """A piece of a drive: a line, or a clothoid whose curvature rises from zero
    (``entry``) or falls to zero at its end (``exit``).

    ``heading`` is the (unwrapped) heading at the start; ``sharpness`` is the rate of change
    of curvature, signed like the turn (0 for a line).
    """

    kind: Literal["line", "entry", "exit"]
    start: FloatArray
    end: FloatArray
    heading: float
    length: float
    sharpness: float = 0.0

    @property
    def end_heading(self) -> float:
        """The heading (rad, unwrapped) at the section's end."""
        if self.kind == "line":
            return self.heading
        return self.heading + self.sharpness * self.length**2 / 2

    def heading_at(self, arc: FloatArray, order: int) -> FloatArray:
        """Heading (order 0), curvature (1) or its arc-length derivative (2) at ``arc``."""
        c = self.sharpness
        if self.kind == "line":
            return np.full_like(arc, self.heading if order == 0 else 0.0)
        if self.kind == "entry":
            return (self.heading + c * arc**2 / 2, c * arc, np.full_like(arc, c))[order]
        rest = self.length - arc
        return (self.end_heading - c * rest**2 / 2, c * rest, np.full_like(arc, -c))[order]

    def positions(self, arc: FloatArray) -> FloatArray:
        """Positions (x, y in m), an (N, 2) array, at arc lengths ``arc`` from the section's
        start."""
        if self.kind == "line":
            return self.start + np.outer(arc / self.length, self.end - self.start)
        if self.kind == "entry":
            return self.start + _rotate(self.heading, clothoid_offset(arc, self.sharpness))
        # Walked backwards from its zero-curvature end, an exit is an entry turning the other way.
        backwards = clothoid_offset(self.length - arc, -self.sharpness)
        return self.end - _rotate(self.end_heading, backwards)


def blend_shape(deflection: float) -> tuple[float, float]:
    """(tangent length, corner distance) per metre of clothoid length for a symmetric
    clothoid pair turning by ``deflection``.

    The tangent length is how far from the vertex the blend leaves each segment; the corner
    distance is how far the blend passes from the vertex. The corner distance bounds the
    deviation both ways: every blend point is within it of the polyline, and the vertex (the
    polyline point farthest from the blend) is within it of the blend.
    """
    half = abs(deflection) / 2
    z = math.sqrt(abs(deflection) / math.pi)
    sin_part, cos_part = fresnel(z)
    x, y = float(cos_part) / z, float(sin_part) / z
    return x + y * math.tan(half), y / math.cos(half)


@dataclass(frozen=True)
class Blend:
    """A clothoid pair rounding the corner at ``vertex``; each clothoid is ``length`` long."""

    vertex: FloatArray
    heading_in: float
    deflection: float
    length: float

    @property
    def tangent_length(self) -> float:
        """Distance (m) from the corner to where the blend leaves each straight segment."""
        return self.length * blend_shape(self.deflection)[0]

    @property
    def corner_distance(self) -> float:
        """How close (m) the blend passes to the corner ``vertex``."""
        return self.length * blend_shape(self.deflection)[1]

    def sections(self) -> tuple[Section, Section]:
        """The blend's entry and exit clothoids, from the tangent point before the corner to the
        one after it."""
        heading_out = self.heading_in + self.deflection
        sharpness = self.deflection / self.length**2
        d = self.tangent_length
        start = self.vertex - d * np.array([math.cos(self.heading_in), math.sin(self.heading_in)])
        end = self.vertex + d * np.array([math.cos(heading_out), math.sin(heading_out)])
        middle = clothoid_offset(np.array(self.length), sharpness)
        entry_end = start + _rotate(self.heading_in, middle)
        entry = Section("entry", start, entry_end, self.heading_in, self.length, sharpness)
        exit_ = Section("exit", entry_end, end, entry.end_heading, self.length, sharpness)
        return entry, exit_

    def check_points(self) -> FloatArray:
        """Points along the blend no more than ``CHECK_SPACING`` apart, ends included."""
        arc = np.linspace(0.0, self.length, math.ceil(self.length / CHECK_SPACING) + 1)
        return np.concatenate([section.positions(arc) for section in self.sections()])


def corner_blends(
    points: FloatArray,
    headings: FloatArray,
    tolerance: float,
    are_valid: Callable[[FloatArray], NDArray[np.bool_]],
) -> list[Blend | None]:
    """For each interior vertex, the largest collision-free blend within ``tolerance``, or
    None where the robot must stop and turn in place.

    A blend may use half of each segment it touches (all of the first and last segments).
    A blend that collides is retried at half its corner distance until it is valid or
    tighter than ``MIN_BLEND_RADIUS``.
    """
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    room = lengths / 2
    room[[0, -1]] = lengths[[0, -1]]
    blends: list[Blend | None] = []
    for i in range(1, len(points) - 1):
        deflection = float(headings[i] - headings[i - 1])
        tangent_per_length, distance_per_length = blend_shape(deflection)
        longest = min(room[i - 1], room[i]) / tangent_per_length
        limit = tolerance
        while True:
            length = min(limit / distance_per_length, longest)
            if length / abs(deflection) < MIN_BLEND_RADIUS:
                blend = None
                break
            blend = Blend(points[i], float(headings[i - 1]), deflection, length)
            if np.all(are_valid(blend.check_points())):
                break
            limit = blend.corner_distance / 2
        blends.append(blend)
    return blends
