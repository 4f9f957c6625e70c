"""The ACE lab (UTSA) world from the paper, built deterministically from dimensioned solids.

Floor plan (metres; x east along the 47.6 ft side, y north, floor at z = 0): a 14.5 x 9.1 x
3.0 m shell with 0.15 m walls, the entrance door in the south wall, windows in the north
wall (sill 0.9 m), and an interior wall at x = 9.0 with a doorway splitting room A (west)
from room B (east). Room A holds the hexagonal table (a solid island, the paper's Case 1),
an island bench, a table on legs the robot can pass under, desks under the windows, a
bench along the west wall and two cabinets. Room B holds two tables on legs, an island
bench, benches along the south and east walls, a cabinet, and a storage closet whose
door is closed (a free region no path reaches).

Furniture keeps 1 cm from walls; pieces of one wall overlap by 1 mm; no two solids share
a vertex, so every solid stays its own watertight component after an STL round trip.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import trimesh

from .primitives import (
    OVERLAP,
    assert_disjoint_vertices,
    box,
    hexagonal_prism,
    table_on_legs,
    wall_with_openings,
)
from .sdf import sdf_world, static_mesh_model

LENGTH_X = 14.5  # 47.6 ft
WIDTH_Y = 9.1  # 29.9 ft
HEIGHT_Z = 3.0  # 9.7 ft
WALL = 0.15
INTERIOR_WALL_X = (9.0, 9.12)
DOOR_HEIGHT = 2.1
WINDOW_SILL, WINDOW_TOP = 0.9, 2.1
BENCH_HEIGHT = 0.9
DESK_HEIGHT = 0.75
CABINET_HEIGHT = 2.0
TABLE_TOP = (0.72, 0.76)

# Free space inside the outer walls: x in [WALL, LENGTH_X - WALL], y likewise.
INNER_X = (WALL, LENGTH_X - WALL)
INNER_Y = (WALL, WIDTH_Y - WALL)


@dataclass(frozen=True)
class Part:
    """One named piece of the lab: a list of watertight solids."""

    name: str
    solids: list[trimesh.Trimesh]


def _walls() -> list[Part]:
    full = (0.0, HEIGHT_Z)
    between_y = (INNER_Y[0] - OVERLAP, INNER_Y[1] + OVERLAP)
    windows = [(1.6, 3.1), (4.1, 5.6), (6.6, 8.1), (10.0, 11.5), (11.9, 12.8)]
    return [
        Part(
            "south wall with entrance door",
            wall_with_openings(
                "x", (0.0, LENGTH_X), (0.0, WALL), HEIGHT_Z, [(7.7, 8.7, 0.0, DOOR_HEIGHT)]
            ),
        ),
        Part(
            "north wall with windows",
            wall_with_openings(
                "x",
                (0.0, LENGTH_X),
                (WIDTH_Y - WALL, WIDTH_Y),
                HEIGHT_Z,
                [(a, b, WINDOW_SILL, WINDOW_TOP) for a, b in windows],
            ),
        ),
        Part("west wall", [box((0.0, WALL), between_y, full)]),
        Part("east wall", [box((LENGTH_X - WALL, LENGTH_X), between_y, full)]),
        Part(
            "interior wall with doorway",
            wall_with_openings(
                "y", between_y, INTERIOR_WALL_X, HEIGHT_Z, [(0.9, 1.9, 0.0, DOOR_HEIGHT)]
            ),
        ),
        Part(
            "storage closet walls (door closed)",
            [
                box((13.0, 13.1), (7.5, INNER_Y[1] + OVERLAP), full),
                box((13.1 - OVERLAP, INNER_X[1] + OVERLAP), (7.5, 7.6), full),
            ],
        ),
    ]


def _room_a() -> list[Part]:
    return [
        Part("hexagonal table", [hexagonal_prism((3.4, 4.8), 0.9, 0.76)]),
        Part("island bench A", [box((1.8, 5.2), (2.4, 3.1), (0.0, BENCH_HEIGHT))]),
        Part("table on legs A", table_on_legs((6.5, 5.0), (1.8, 0.9), TABLE_TOP)),
        Part("west wall bench", [box((0.16, 0.91), (1.2, 7.6), (0.0, BENCH_HEIGHT))]),
        Part("window desk A1", [box((1.4, 3.6), (8.19, 8.94), (0.0, DESK_HEIGHT))]),
        Part("window desk A2", [box((4.6, 7.4), (8.19, 8.94), (0.0, DESK_HEIGHT))]),
        Part("cabinet A1", [box((4.0, 5.2), (0.16, 0.76), (0.0, CABINET_HEIGHT))]),
        Part("cabinet A2", [box((8.39, 8.99), (5.5, 7.5), (0.0, CABINET_HEIGHT))]),
    ]


def _room_b() -> list[Part]:
    return [
        Part("table on legs B1", table_on_legs((11.0, 2.4), (1.6, 0.8), TABLE_TOP)),
        Part("island bench B", [box((10.2, 12.8), (3.4, 4.0), (0.0, BENCH_HEIGHT))]),
        Part("table on legs B2", table_on_legs((11.0, 6.2), (1.6, 0.8), TABLE_TOP)),
        Part("south wall bench B", [box((10.0, 13.0), (0.16, 0.76), (0.0, BENCH_HEIGHT))]),
        Part("east wall bench B", [box((13.59, 14.34), (1.0, 7.0), (0.0, BENCH_HEIGHT))]),
        Part("cabinet B1", [box((9.13, 9.73), (7.3, 8.94), (0.0, CABINET_HEIGHT))]),
    ]


def ace_lab_parts() -> list[Part]:
    """Every named part of the lab, walls first."""
    return _walls() + _room_a() + _room_b()


def build_ace_lab() -> trimesh.Trimesh:
    """The whole lab as one mesh whose connected components are the watertight solids."""
    solids = [solid for part in ace_lab_parts() for solid in part.solids]
    assert_disjoint_vertices(solids)
    mesh = trimesh.util.concatenate(solids)
    assert isinstance(mesh, trimesh.Trimesh)  # meshes concatenate to a mesh
    return mesh


def write_ace_lab(folder: str | Path) -> tuple[Path, Path]:
    """Write ``ace_lab.stl`` and the Gazebo world ``ace_lab.sdf`` into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    mesh_path = folder / "ace_lab.stl"
    sdf_path = folder / "ace_lab.sdf"
    mesh_path.write_bytes(trimesh.exchange.stl.export_stl(build_ace_lab()))
    lab = static_mesh_model("ace_lab", mesh_path.name)
    sdf_path.write_text(sdf_world("ace_lab", [lab], "gridplan_ompl.world.write_ace_lab"))
    return mesh_path, sdf_path
