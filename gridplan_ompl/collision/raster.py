"""An inside/outside raster of a world's solids at one height: the containment test.

A robot cylinder that touches no mesh surface is either entirely inside a solid or
entirely outside all of them, and then its centre lies farther than its radius from the
cross-section of the solids at any height inside the cylinder. So, with samples spaced
``spacing`` < radius * sqrt(2), the sample nearest the centre is on the same side as the
centre: an inside/outside raster of that cross-section is an exact containment test for
every query FCL reports collision-free.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from .triangles import TriangleMesh, bounds, plane_section


@dataclass(frozen=True)
class SectionRaster:
    """Samples ``origin + (i, j) * spacing`` (arrays indexed ``[j, i]``)."""

    origin: np.ndarray  # (2,) x, y of sample (0, 0)
    spacing: float
    inside: np.ndarray  # bool (ny, nx): sample inside a solid at the section height

    @property
    def shape(self) -> tuple[int, int]:
        """The raster's size in pixels, as ``inside.shape``."""
        return self.inside.shape

    def exclude_inside(self, points: np.ndarray, radii: np.ndarray) -> None:
        """Set ``radii[k]`` to -inf where the sample nearest ``points[k]`` is inside a solid
        or the point is not finite."""
        _exclude_inside(
            np.ascontiguousarray(points, dtype=float), radii, self.inside, self.origin,
            self.spacing,
        )  # fmt: skip


@numba.njit(cache=True)
def _exclude_inside(points, radii, inside, origin, spacing):
    rows, columns = inside.shape
    for k in range(len(points)):
        x, y = points[k, 0], points[k, 1]
        if not (math.isfinite(x) and math.isfinite(y)):
            radii[k] = -math.inf
            continue
        # Halves round to even, as Python's round() in CollisionModel.is_valid.
        i = min(max(int(np.rint((x - origin[0]) / spacing)), 0), columns - 1)
        j = min(max(int(np.rint((y - origin[1]) / spacing)), 0), rows - 1)
        if inside[j, i]:
            radii[k] = -math.inf


def build_section_raster(
    mesh: TriangleMesh,
    component_labels: np.ndarray,
    band: tuple[float, float],
    reach: float,
) -> SectionRaster:
    """The raster of ``mesh`` for a robot of radius ``reach`` occupying heights ``band``."""
    spacing = min(0.02, reach / 2)
    extent = bounds(mesh)
    low = extent[0, :2] - (reach + 2 * spacing)
    high = extent[1, :2] + (reach + 2 * spacing)
    nx, ny = (np.ceil((high - low) / spacing).astype(int) + 1).tolist()
    xs = low[0] + np.arange(nx) * spacing
    ys = low[1] + np.arange(ny) * spacing
    inside = _inside_section(mesh, component_labels, _section_height(mesh, band), xs, ys)
    return SectionRaster(origin=low, spacing=float(spacing), inside=inside)


def _section_height(mesh: TriangleMesh, band: tuple[float, float]) -> float:
    """A height inside ``band`` as far as possible from every vertex height.

    Slicing exactly through a horizontal face or a vertex gives degenerate segments.
    """
    heights = np.unique(np.asarray(mesh.vertices)[:, 2])
    levels = np.concatenate(
        [[band[0]], heights[(heights > band[0]) & (heights < band[1])], [band[1]]]
    )
    widest = int(np.argmax(np.diff(levels)))
    return float((levels[widest] + levels[widest + 1]) / 2)


def _inside_section(
    mesh: TriangleMesh,
    component_labels: np.ndarray,
    height: float,
    xs: np.ndarray,
    ys: np.ndarray,
) -> np.ndarray:
    """Even-odd point-in-section test of every sample, solid by solid.

    Solids may overlap, so parity is taken per component and the results OR-ed.
    """
    inside = np.zeros((len(ys), len(xs)), dtype=bool)
    segments, faces = plane_section(mesh, height)
    if len(segments) == 0:
        return inside
    segments = segments[:, :, :2]
    labels = component_labels[faces]
    for label in np.unique(labels):
        segs = segments[labels == label]
        lo, hi = segs.reshape(-1, 2).min(axis=0), segs.reshape(-1, 2).max(axis=0)
        cols = np.flatnonzero((xs >= lo[0]) & (xs <= hi[0]))
        rows = np.flatnonzero((ys >= lo[1]) & (ys <= hi[1]))
        if len(cols) == 0 or len(rows) == 0:
            continue
        y0, y1 = segs[:, 0, 1], segs[:, 1, 1]
        x0, x1 = segs[:, 0, 0], segs[:, 1, 0]
        y = ys[rows][:, None]
        # Half-open rule: a vertex shared by two segments is crossed once.
        crosses = (y0 <= y) != (y1 <= y)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = np.where(crosses, x0 + (y - y0) * (x1 - x0) / (y1 - y0), -np.inf)
        count = (x_cross[:, None, :] > xs[cols][None, :, None]).sum(axis=2)
        inside[np.ix_(rows, cols)] |= (count % 2) == 1
    return inside
