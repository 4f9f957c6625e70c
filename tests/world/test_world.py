"""The shipped ACE lab world: geometry, files on disk, scenarios, and bad world files."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh
from ompl import base as ob

from gridplan_ompl import GridplanInputError, ModifiedAStar, make_setup
from gridplan_ompl.collision import CollisionModel
from gridplan_ompl.resources import data_dir, default_world_file
from gridplan_ompl.world import (
    MeshWorld,
    ace_lab_parts,
    build_ace_lab,
    load_scenarios,
    load_world,
)
from gridplan_ompl.world.ace_lab import WALL


def test_lab_has_the_papers_dimensions_within_1cm(lab_world):
    low, high = lab_world.mesh.bounds
    np.testing.assert_allclose(low, [0.0, 0.0, 0.0], atol=0.01)
    np.testing.assert_allclose(high, [14.5, 9.1, 3.0], atol=0.01)  # 47.6 x 29.9 x 9.7 ft


def test_every_component_of_the_shipped_mesh_is_a_watertight_solid(lab_world):
    components = lab_world.mesh.split(only_watertight=False)
    solids = [s for part in ace_lab_parts() for s in part.solids]
    assert len(components) == len(solids)
    assert all(c.is_watertight and c.volume > 0 for c in components)


def test_committed_mesh_equals_a_fresh_build():
    assert default_world_file().read_bytes() == build_ace_lab().export(file_type="stl")


def test_sdf_world_loads_the_mesh_as_a_static_model():
    sdf = ET.parse(data_dir("lab_mesh") / "ace_lab.sdf").getroot()
    model = sdf.find("world/model")
    assert model.findtext("static") == "true"
    uris = [u.text for u in model.iter("uri")]
    assert uris == ["ace_lab.stl", "ace_lab.stl"]
    assert (data_dir("lab_mesh") / uris[0]).is_file()


def _inside_a_solid(components: list[trimesh.Trimesh], point: list[float]) -> bool:
    """Every solid of the lab is convex: inside means behind all of its face planes."""
    return any(
        bool(np.all(np.einsum("ij,ij->i", c.face_normals, point - c.triangles[:, 0]) < 0))
        for c in components
    )


def test_lab_has_a_door_windows_and_a_table_the_robot_fits_under(lab_world, turtlebot):
    solids = lab_world.mesh.split(only_watertight=False)
    mid_wall = WALL / 2
    # The entrance door in the south wall is open at robot height, the wall beside it is not.
    assert not _inside_a_solid(solids, [8.2, mid_wall, 0.2])
    assert _inside_a_solid(solids, [6.0, mid_wall, 0.2])
    # A window in the opposite (north) wall: open at 1.5 m, solid below the sill.
    assert not _inside_a_solid(solids, [2.3, 9.1 - mid_wall, 1.5])
    assert _inside_a_solid(solids, [2.3, 9.1 - mid_wall, 0.5])
    # The interior wall has a doorway; the hexagonal table is solid down to the floor.
    assert not _inside_a_solid(solids, [9.06, 1.4, 0.2])
    assert _inside_a_solid(solids, [9.06, 4.0, 0.2])
    assert _inside_a_solid(solids, [3.4, 4.8, 0.05])
    # A table on legs whose top is above the robot, with open space beneath it.
    table = next(p for p in ace_lab_parts() if p.name == "table on legs A")
    top = table.solids[0]
    assert top.bounds[0, 2] > turtlebot.height
    assert not _inside_a_solid(solids, [*top.centroid[:2], turtlebot.height / 2])


def test_scenarios_load_with_descriptions():
    scenarios = load_scenarios()
    assert set(scenarios) == {"case1", "case2", "case3"}
    for scenario in scenarios.values():
        start, goal = scenario
        assert len(start) == 2 and len(goal) == 2
        assert scenario.description


def test_broken_world_files_get_clear_errors(tmp_path):
    with pytest.raises(GridplanInputError, match="not found"):
        load_world(tmp_path / "missing.stl")
    garbage = tmp_path / "garbage.stl"
    garbage.write_bytes(b"\x00\x01 not a mesh")
    with pytest.raises(GridplanInputError, match=str(garbage)):
        load_world(garbage)
    open_box = trimesh.creation.box(extents=[1, 1, 1])
    open_box.update_faces(np.arange(len(open_box.faces)) > 1)  # drop two triangles
    leaky = tmp_path / "leaky.stl"
    open_box.export(leaky)
    with pytest.raises(GridplanInputError, match="not watertight"):
        load_world(leaky)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("case1: [1, 2", "not valid YAML"),
        ("- a\n- b\n", "must map scenario names"),
        ("case1: {start: [1, 2]}", "lacks"),
        ("case1: {start: [1, 2], goal: [1]}", "case1.goal must be an \\(x, y\\) pair"),
        ("case1: {start: [.nan, 2], goal: [1, 1]}", "must be finite"),
    ],
)
def test_broken_scenario_files_get_clear_errors(tmp_path, text, message):
    path = tmp_path / "scenarios.yaml"
    path.write_text(text)
    with pytest.raises(GridplanInputError, match=message):
        load_scenarios(path)


def test_a_mesh_world_built_directly_is_checked_and_plans(turtlebot):
    open_box = trimesh.creation.box(extents=[1, 1, 1])
    open_box.update_faces(np.arange(len(open_box.faces)) > 1)
    with pytest.raises(GridplanInputError, match="not watertight"):
        MeshWorld(open_box)
    with pytest.raises(GridplanInputError, match="not watertight"):
        CollisionModel(open_box, turtlebot)
    with pytest.raises(GridplanInputError, match="no triangles"):
        MeshWorld(trimesh.Trimesh())

    # A 4 x 3 m room: a 0.5 m pillar in its middle, walls around (the floor bounds).
    room = trimesh.util.concatenate(
        [
            trimesh.creation.box(bounds=[[0.0, 0.0, 0.0], [4.0, 0.1, 1.0]]),
            trimesh.creation.box(bounds=[[0.0, 2.9, 0.0], [4.0, 3.0, 1.0]]),
            trimesh.creation.box(bounds=[[1.75, 1.25, 0.0], [2.25, 1.75, 1.0]]),
        ]
    )
    world = MeshWorld(room, name="room")
    assert world.bounds == ((0.0, 0.0), (4.0, 3.0))
    ss = make_setup(start=(0.5, 1.5), goal=(3.5, 1.5), world=world, robot=turtlebot)
    ss.setPlanner(ModifiedAStar(ss.getSpaceInformation(), resolution=0.05))
    assert ss.solve(10.0) == ob.PlannerStatus.EXACT_SOLUTION
    path = ss.getSolutionPath()
    assert path.check()
    # Around the pillar, never through it: the path leaves the pillar's rows.
    ys = np.array([path.getState(k)[1] for k in range(path.getStateCount())])
    assert np.abs(ys - 1.5).max() > 0.25 + turtlebot.radius - 0.05


def test_unknown_world_kinds_are_refused(tmp_path):
    odd = tmp_path / "world.xyz"
    odd.write_text("1 2 3")
    with pytest.raises(GridplanInputError, match=r"unknown kind \(.xyz\).*\.stl"):
        load_world(odd)
