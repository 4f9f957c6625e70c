"""Exact validity of a robot cylinder standing at (x, y) in a world: FCL plus containment.

A position is valid when the robot's collision cylinder (radius inflated by the safety
margin, lifted to the robot's ground clearance) neither touches a mesh surface (FCL) nor
lies inside a solid (section raster, exact for collision-free cylinders; see
``raster.py``). ``is_valid`` asks FCL. The batch queries (``are_valid``, ``free_radii``,
``interior_motions_valid``) decide nearly every position from the exact floor geometry of
the surfaces (``footprint.py``) and ask FCL only within a millimetre of contact; their
answers equal ``is_valid``'s.
"""

from __future__ import annotations

import hashlib
import math

import fcl
import numpy as np

from ..checks import non_negative_number
from ..robot import Robot
from .footprint import build_footprint, surface_radii
from .raster import SectionRaster, build_section_raster
from .solids import solid_labels
from .triangles import TriangleMesh

# Answers decided without FCL keep this far from the decision boundary, so FCL's own
# tolerance can never disagree with them (its distances to vertical edges of the lab
# come out up to 8e-5 m longer than the exact ones).
_CERTAINTY = 1e-3
# Free radii are reported up to this much: enough to certify the motions between
# neighbouring cells of grids up to 14 cm without looking at their interior states.
_MAX_FREE_RADIUS = 0.1


class CollisionModel:
    """FCL scene of an obstacle mesh and the robot's collision cylinder, queried at (x, y).

    Every connected component of the mesh must be a watertight solid;
    ``component_labels`` (from ``solid_labels``) is computed and checked when omitted.
    ``fcl_queries`` counts the FCL collision queries made so far.
    """

    def __init__(
        self,
        mesh: TriangleMesh,
        robot: Robot,
        safety_margin: float = 0.0,
        component_labels: np.ndarray | None = None,
    ) -> None:
        if component_labels is None:
            component_labels = solid_labels(mesh)
        self.robot = robot
        self.safety_margin = non_negative_number(safety_margin, "safety margin (m)")
        self.radius = robot.radius + self.safety_margin
        band = (robot.ground_clearance, robot.height)
        self._digest = _digest(mesh, self.radius, band)
        self._z = (band[0] + band[1]) / 2

        bvh = fcl.BVHModel()
        bvh.beginModel(len(mesh.faces), len(mesh.vertices))
        bvh.addSubModel(np.asarray(mesh.vertices), np.asarray(mesh.faces))
        bvh.endModel()
        self._scene = fcl.CollisionObject(bvh)
        self._robot = fcl.CollisionObject(fcl.Cylinder(self.radius, band[1] - band[0]))
        self._position = np.array([0.0, 0.0, self._z])
        self._request = fcl.CollisionRequest()
        self.fcl_queries = 0
        self.raster: SectionRaster = build_section_raster(mesh, component_labels, band, self.radius)
        self.footprint = build_footprint(
            mesh, band, _CERTAINTY, self.radius + _CERTAINTY + _MAX_FREE_RADIUS
        )
        # Plain Python numbers: numpy scalar arithmetic would double the per-query cost.
        self._raster_x0, self._raster_y0 = (float(v) for v in self.raster.origin)
        self._raster_scale = 1.0 / self.raster.spacing
        self._raster_last_j, self._raster_last_i = (n - 1 for n in self.raster.shape)

    def content_digest(self) -> bytes:
        """A digest of all the answers depend on: the mesh, the cylinder's radius (with
        the margin) and its height band."""
        return self._digest

    def _place(self, x: float, y: float) -> None:
        self._position[0] = x
        self._position[1] = y
        self._robot.setTranslation(self._position)

    def collides(self, x: float, y: float) -> bool:
        """Does the cylinder at (x, y) touch a mesh surface? (FCL only, no containment.)"""
        self._place(x, y)
        self.fcl_queries += 1
        return fcl.collide(self._robot, self._scene, self._request) > 0

    def is_valid(self, x: float, y: float) -> bool:
        """Is the robot at (x, y) free of collision and outside every solid?"""
        if not (math.isfinite(x) and math.isfinite(y)):
            return False
        i = min(max(round((x - self._raster_x0) * self._raster_scale), 0), self._raster_last_i)
        j = min(max(round((y - self._raster_y0) * self._raster_scale), 0), self._raster_last_j)
        return not self.raster.inside[j, i] and not self.collides(x, y)

    def are_valid(self, points: np.ndarray) -> np.ndarray:
        """``is_valid`` of each row of an (N, 2) array, as an (N,) bool array."""
        return self.free_radii(points) >= 0

    def free_radii(self, points: np.ndarray) -> np.ndarray:
        """For each (x, y) row of an (N, 2) array: -inf if ``is_valid`` is false there, else
        a radius r >= 0 such that every position closer than r is valid too.

        A cylinder that moves less than its clearance from the surfaces touches none and
        so cannot enter a solid either: r is the certified clearance (at most 0.1 m), or 0
        where it is within the certainty margin and FCL decided.
        """
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        radii = surface_radii(self.footprint, points, self.radius, _CERTAINTY)
        self.raster.exclude_inside(points, radii)
        undecided = np.flatnonzero(np.isnan(radii))
        radii[undecided] = [
            0.0 if not self.collides(x, y) else -np.inf for x, y in points[undecided].tolist()
        ]
        return radii

    def interior_motions_valid(
        self, starts: np.ndarray, ends: np.ndarray, segments: int
    ) -> np.ndarray:
        """Are the states at fractions k / segments (0 < k < segments) of each motion valid?

        The endpoints (rows of the (N, 2) arrays) must be valid states; then this is what
        OMPL's discrete motion validator decides. A state closer to an endpoint than that
        endpoint's free radius is valid without a query.
        """
        starts = np.asarray(starts, dtype=float).reshape(-1, 2)
        ends = np.asarray(ends, dtype=float).reshape(-1, 2)
        valid = np.ones(len(starts), dtype=bool)
        fractions = np.arange(1, segments) / segments
        if len(starts) == 0 or len(fractions) == 0:
            return valid
        start_radius = np.maximum(self.free_radii(starts), 0.0)
        end_radius = np.maximum(self.free_radii(ends), 0.0)
        length = np.linalg.norm(ends - starts, axis=1)
        near_start = fractions[None, :] * length[:, None] < start_radius[:, None]
        near_end = (1 - fractions[None, :]) * length[:, None] < end_radius[:, None]
        motion, step = np.nonzero(~(near_start | near_end))
        points = starts[motion] + fractions[step, None] * (ends - starts)[motion]
        valid[motion[~self.are_valid(points)]] = False
        return valid

    def clearance(self, x: float, y: float) -> float:
        """FCL distance from the (margin-inflated) cylinder to the mesh; 0 when invalid."""
        if not self.is_valid(x, y):
            return 0.0
        self._place(x, y)
        return float(fcl.distance(self._robot, self._scene))

    def clearances(self, points: np.ndarray, up_to: float = math.inf) -> np.ndarray:
        """``clearance`` of each row of an (N, 2) array (``up_to`` is a hint that larger
        values need not be exact, which FCL's distances do not use)."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        return np.array([self.clearance(x, y) for x, y in points.tolist()])


def _digest(mesh: TriangleMesh, radius: float, band: tuple[float, float]) -> bytes:
    digest = hashlib.sha256(b"mesh")
    for array in (np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int64)):
        digest.update(np.ascontiguousarray(array).tobytes())
    digest.update(np.array([radius, *band]).tobytes())
    return digest.digest()
