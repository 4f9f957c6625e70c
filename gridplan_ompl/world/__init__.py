"""Worlds the robot plans in (any kind behind one interface), and named queries in them."""

from typing import TYPE_CHECKING, Any

from .floor_plan import (
    ZOOM_MARGIN,
    draw_cost_field,
    draw_floor_plan,
    draw_footprint,
    floor_plan_figure,
    footprint_radius,
    view_box,
)
from .mesh import MeshWorld, load_mesh_world
from .movingai import MovingAIQuery, load_movingai_map, load_movingai_queries
from .occupancy import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    OccupancyWorld,
    blocked_rectangles,
    occupancy_mesh,
    occupancy_mesh_world,
)
from .ros_bag import load_ros_bag
from .ros_map import load_ros_map, map_server_values, read_map_yaml
from .scenarios import (
    Scenario,
    load_scenarios,
    own_scenarios,
    scenarios_beside,
    write_scenarios,
)
from .world import (
    Bounds,
    World,
    default_resolution,
    first_off_floor,
    floor_text,
    load_world,
    world_digest,
)

if TYPE_CHECKING:
    from .ace_lab import ace_lab_parts, build_ace_lab, write_ace_lab

__all__ = [
    "FREE",
    "OCCUPIED",
    "UNKNOWN",
    "ZOOM_MARGIN",
    "Bounds",
    "MeshWorld",
    "MovingAIQuery",
    "OccupancyWorld",
    "Scenario",
    "World",
    "ace_lab_parts",
    "blocked_rectangles",
    "build_ace_lab",
    "default_resolution",
    "draw_cost_field",
    "draw_floor_plan",
    "draw_footprint",
    "first_off_floor",
    "floor_plan_figure",
    "floor_text",
    "footprint_radius",
    "load_mesh_world",
    "load_movingai_map",
    "load_movingai_queries",
    "load_ros_bag",
    "load_ros_map",
    "load_scenarios",
    "load_world",
    "map_server_values",
    "occupancy_mesh",
    "occupancy_mesh_world",
    "own_scenarios",
    "read_map_yaml",
    "scenarios_beside",
    "view_box",
    "world_digest",
    "write_ace_lab",
    "write_scenarios",
]

# The lab generator builds its solids with trimesh: loaded on first use, so that planning
# does not import trimesh.
_LAB_GENERATOR = {"ace_lab_parts", "build_ace_lab", "write_ace_lab"}


def __getattr__(name: str) -> Any:
    if name in _LAB_GENERATOR:
        from . import ace_lab

        return getattr(ace_lab, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
