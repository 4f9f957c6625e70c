"""The world's obstacles as convex solids, the only shape MuJoCo collides meshes as.

MuJoCo replaces every mesh geom by its convex hull for collision, so the world becomes one
geom per connected component of its mesh, and a component must be convex for its hull to
be the solid the planner's FCL model checks. A closed solid is convex exactly when its
volume equals its convex hull's; the check allows only floating-point round-off. A
non-convex component is refused rather than decomposed: an approximate decomposition
(V-HACD, CoACD) would give MuJoCo obstacles that differ from FCL's, and every world the
package ships or generates is made of convex solids.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from ..errors import GridplanInputError
from ..world import MeshWorld, OccupancyWorld, World, occupancy_mesh_world

# Relative volume gap between a solid and its convex hull that counts as round-off.
CONVEXITY_TOLERANCE = 1e-6


@dataclass(frozen=True)
class ConvexSolid:
    """One obstacle: a closed convex triangle mesh, in metres."""

    name: str
    vertices: np.ndarray  # (V, 3)
    faces: np.ndarray  # (F, 3)


def obstacle_mesh(world: World) -> tuple[trimesh.Trimesh, np.ndarray]:
    """The world's obstacle mesh and the solid each face belongs to: a mesh world's own,
    an occupancy grid's blocked cells extruded into boxes; GridplanInputError otherwise."""
    if isinstance(world, OccupancyWorld):
        world = occupancy_mesh_world(world)
    if not isinstance(world, MeshWorld):
        raise GridplanInputError(
            f"world {world.name!r} ({type(world).__name__}) has no obstacle mesh; the "
            "simulation builds MuJoCo obstacles from a mesh world's solids or a map's cells"
        )
    return world.mesh, world.component_labels


def convex_solids(world: World) -> list[ConvexSolid]:
    """The connected components of a mesh world's obstacles (see ``obstacle_mesh``), each
    checked to be convex; GridplanInputError when one is not."""
    mesh, labels = obstacle_mesh(world)
    solids = []
    for label in np.unique(labels):
        part = mesh.submesh([np.flatnonzero(labels == label)], append=True)
        assert isinstance(part, trimesh.Trimesh)  # one face group, appended: one mesh
        volume, hull_volume = abs(part.volume), part.convex_hull.volume
        if hull_volume - volume > CONVEXITY_TOLERANCE * hull_volume:
            (x0, y0, z0), (x1, y1, z1) = part.bounds
            raise GridplanInputError(
                f"world {world.name!r}: solid {label} (x {x0:g}..{x1:g}, y {y0:g}..{y1:g}, "
                f"z {z0:g}..{z1:g} m) is not convex (its volume is {volume / hull_volume:.4%} "
                "of its convex hull's), and MuJoCo would collide it as its hull; split it "
                "into convex solids"
            )
        solids.append(
            ConvexSolid(f"solid{label}", np.asarray(part.vertices), np.asarray(part.faces))
        )
    return solids
