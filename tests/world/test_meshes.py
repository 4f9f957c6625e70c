"""Meshes without trimesh on the planning path: the STL reader, plane sections and solid
labels give what trimesh gives (trimesh itself is the reference), and a world read from
STL plans without importing it."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
import trimesh

from gridplan_ompl import GridplanInputError, load_world
from gridplan_ompl.collision import solid_labels
from gridplan_ompl.collision.triangles import MeshArrays, bounds, plane_section
from gridplan_ompl.resources import default_world_file
from gridplan_ompl.world.stl import read_stl


def trimesh_labels(mesh: trimesh.Trimesh) -> np.ndarray:
    return trimesh.graph.connected_component_labels(mesh.face_adjacency, node_count=len(mesh.faces))


def shuffled_solids(seed: int) -> trimesh.Trimesh:
    """Boxes (two sharing an edge, whose four faces there make it no one's adjacency),
    a sphere and an annulus, faces shuffled so solids interleave in face order."""
    rng = np.random.default_rng(seed)
    parts = [
        trimesh.creation.box(bounds=[[0, 0, 0], [1, 1, 1]]),
        trimesh.creation.box(bounds=[[1, 1, 0], [2, 2, 1.5]]),  # touches the first along z
        trimesh.creation.icosphere(2, radius=0.4).apply_translation([3, 0.5, 0.5]),
        trimesh.creation.annulus(r_min=0.3, r_max=0.6, height=0.5).apply_translation([5, 1, 0]),
    ]
    joined = trimesh.util.concatenate(parts)
    joined.merge_vertices()
    order = rng.permutation(len(joined.faces))
    return trimesh.Trimesh(joined.vertices, joined.faces[order], process=False)


def test_the_lab_reads_as_trimesh_reads_it():
    expected = trimesh.load(default_world_file(), force="mesh")
    mesh = read_stl(default_world_file())
    np.testing.assert_array_equal(mesh.vertices, expected.vertices)
    np.testing.assert_array_equal(mesh.faces, expected.faces)
    world = load_world()
    np.testing.assert_array_equal(world.mesh.vertices, expected.vertices)
    np.testing.assert_array_equal(world.component_labels, trimesh_labels(expected))
    assert world.component_labels.max() == 51  # the lab's 52 solids


@pytest.mark.parametrize("form", ["binary", "ascii"])
@pytest.mark.parametrize("seed", [0, 1])
def test_stl_files_read_as_trimesh_reads_them(tmp_path, form, seed):
    mesh = shuffled_solids(seed)
    path = tmp_path / "solids.stl"
    if form == "binary":
        path.write_bytes(trimesh.exchange.stl.export_stl(mesh))
    else:
        path.write_text(trimesh.exchange.stl.export_stl_ascii(mesh))
    expected = trimesh.load(path, force="mesh")
    read = read_stl(path)
    np.testing.assert_array_equal(read.vertices, expected.vertices)
    np.testing.assert_array_equal(read.faces, expected.faces)
    np.testing.assert_array_equal(solid_labels(read), trimesh_labels(expected))


def test_ascii_solids_are_merged_each_on_its_own_and_joined_in_file_order(tmp_path):
    touching = [
        trimesh.creation.box(bounds=[[0, 0, 0], [1, 1, 1]]),
        trimesh.creation.box(bounds=[[1, 0, 0], [2, 1, 1]]),  # shares a face's corners
    ]
    text = "".join(
        trimesh.exchange.stl.export_stl_ascii(box).replace("solid", f"solid box{k}", 1)
        for k, box in enumerate(touching)
    )
    path = tmp_path / "two.stl"
    path.write_text(text.upper())  # keywords in any case
    expected = trimesh.load(path, force="mesh")
    read = read_stl(path)
    assert len(read.vertices) == 16  # the shared corners stay two vertices each
    np.testing.assert_array_equal(read.vertices, expected.vertices)
    np.testing.assert_array_equal(read.faces, expected.faces)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"\x00\x01 not a mesh", "neither a binary STL"),
        (b"solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 one\nendsolid x\n", "unreadable"),
        (b"solid x\n vertex 0 0 0\n vertex 1 0 0\n vertex 0 1 0\n vertex 1 1\nendsolid", "three"),
        (bytes(80) + (0).to_bytes(4, "little"), "no triangles"),
    ],
)
def test_broken_stl_files_get_clear_errors(tmp_path, content, message):
    path = tmp_path / "broken.stl"
    path.write_bytes(content)
    with pytest.raises(GridplanInputError, match=message) as error:
        load_world(path)
    assert str(path) in str(error.value)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_plane_sections_equal_trimesh_mesh_plane(seed):
    mesh = shuffled_solids(seed)
    corners = np.unique(mesh.vertices[:, 2])
    heights = np.concatenate([corners, np.random.default_rng(seed).uniform(-0.1, 1.6, 40)])
    arrays = MeshArrays(np.asarray(mesh.vertices), np.asarray(mesh.faces))
    for height in heights:  # through vertices and edges too
        lines, faces = trimesh.intersections.mesh_plane(
            mesh, plane_normal=[0, 0, 1], plane_origin=[0, 0, height], return_faces=True
        )
        ours, our_faces = plane_section(arrays, height)
        np.testing.assert_array_equal(ours, np.asarray(lines).reshape(-1, 2, 3))
        np.testing.assert_array_equal(our_faces, faces)


def test_bounds_are_those_of_the_faces_corners():
    box = trimesh.creation.box(bounds=[[0, 0, 0], [1, 2, 3]])
    stray = MeshArrays(np.vstack([box.vertices, [[9.0, 9.0, 9.0]]]), np.asarray(box.faces))
    np.testing.assert_array_equal(bounds(stray), box.bounds)


def test_planning_on_the_lab_imports_neither_trimesh_nor_scipy_ndimage(tmp_path):
    # The first process reads the robot's URDF with yourdfpy, which imports trimesh; later
    # processes read the robot back from the cache folder (this one's own).
    script = """
import json, sys
from gridplan_ompl import JumpAStar, ModifiedAStar, make_setup

for planner in (ModifiedAStar, JumpAStar):
    ss = make_setup(scenario="case2")
    ss.setPlanner(planner(ss.getSpaceInformation()))
    ss.solve(60.0)
    assert ss.haveExactSolutionPath()
print(json.dumps([m for m in ("trimesh", "scipy.ndimage", "yourdfpy") if m in sys.modules]))
"""
    environment = {**os.environ, "GRIDPLAN_CACHE_DIR": str(tmp_path)}
    loaded = [
        json.loads(
            subprocess.run(
                [sys.executable, "-c", script],
                capture_output=True, text=True, check=True, timeout=600, env=environment,
            ).stdout.strip().splitlines()[-1]
        )
        for _ in range(2)
    ]  # fmt: skip
    assert "yourdfpy" in loaded[0] and loaded[1] == []
