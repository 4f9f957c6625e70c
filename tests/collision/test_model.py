"""The collision model (real FCL): on the lab mesh, known positions, margins, and batch
answers equal to per-state ones; on solids the lab does not have, sloped faces crossing the
robot's height band, horizontal faces inside it, solids above and below it.

The lab is made of boxes: every face in its band is vertical, so the clipping of sloped
and horizontal triangles to the band is not exercised there. Here each claim is checked
against references built in the test: python-fcl's own collision and distance queries
of the robot cylinder against the mesh, and an exact inside test of the convex solids
(every face plane has the point behind it).
"""

from __future__ import annotations

import dataclasses
import warnings

import fcl
import numpy as np
import pytest
import trimesh
from ompl import base as ob

from gridplan_ompl import GridplanInputError, load_robot
from gridplan_ompl.collision import CollisionModel, FclValidityChecker
from gridplan_ompl.collision.raster import _section_height
from gridplan_ompl.world import load_scenarios

ROOM_A_MIDDLE = (4.575, 4.55)


ROOM_B_MIDDLE = (11.735, 4.55)


@pytest.mark.parametrize("point", [ROOM_A_MIDDLE, ROOM_B_MIDDLE])
def test_middle_of_each_room_is_valid(lab_model, point):
    assert lab_model.is_valid(*point)
    assert lab_model.clearance(*point) > 0


@pytest.mark.parametrize(
    ("point", "what"),
    [
        ((5.0, 0.075), "inside the south wall"),
        ((9.06, 4.0), "inside the interior wall"),
        ((3.4, 4.8), "inside the hexagonal table"),
        ((4.6, 0.46), "inside cabinet A1"),
        ((8.69, 6.5), "inside cabinet A2"),
        ((5.67, 4.61), "on a leg of the table in room A"),
    ],
)
def test_points_in_obstacles_are_invalid(lab_model, point, what):
    assert not lab_model.is_valid(*point), what
    assert lab_model.clearance(*point) == 0.0


def test_containment_is_what_rejects_a_robot_enclosed_by_a_solid(lab_model):
    # FCL alone sees hollow surfaces: the enclosed robot touches none of them.
    for point in [(3.4, 4.8), (4.6, 0.46)]:
        assert not lab_model.collides(*point)
        assert not lab_model.is_valid(*point)


def test_robot_passes_under_a_table_between_its_legs(lab_model):
    assert lab_model.is_valid(6.5, 5.0)


@pytest.mark.parametrize(
    ("face", "axis", "sign", "other"),
    [
        (9.0, 0, -1, 3.5),  # interior wall, room A side
        (9.12, 0, +1, 5.0),  # interior wall, room B side
        (0.15, 1, +1, 6.5),  # south wall
        (8.95, 1, -1, 10.7),  # north wall below a window sill
    ],
)
def test_one_cm_inside_the_radius_is_invalid_one_cm_outside_is_valid(
    lab_model, turtlebot, face, axis, sign, other
):
    def at(distance: float) -> tuple[float, float]:
        across = face + sign * distance
        return (across, other) if axis == 0 else (other, across)

    assert not lab_model.is_valid(*at(turtlebot.radius - 0.01))
    assert lab_model.is_valid(*at(turtlebot.radius + 0.01))
    assert lab_model.clearance(*at(turtlebot.radius + 0.01)) == pytest.approx(0.01, abs=1e-4)


def test_safety_margin_inflates_the_robot(lab_world, turtlebot):
    near_wall = (9.0 - turtlebot.radius - 0.03, 3.5)
    assert CollisionModel(lab_world.mesh, turtlebot).is_valid(*near_wall)
    assert not CollisionModel(lab_world.mesh, turtlebot, safety_margin=0.05).is_valid(*near_wall)
    with pytest.raises(GridplanInputError, match="safety margin"):
        CollisionModel(lab_world.mesh, turtlebot, safety_margin=-0.1)


def test_batch_answers_equal_per_state_answers_on_random_positions(lab_model, lab_world):
    rng = np.random.default_rng(7)
    (x0, y0), (x1, y1) = lab_world.bounds
    points = rng.uniform([x0 - 0.5, y0 - 0.5], [x1 + 0.5, y1 + 0.5], size=(3000, 2))
    expected = np.array([lab_model.is_valid(x, y) for x, y in points])
    np.testing.assert_array_equal(lab_model.are_valid(points), expected)
    assert 0.3 < expected.mean() < 0.8  # the sample covers both answers


def test_batch_answers_equal_per_state_answers_on_the_whole_5cm_grid(lab_model, lab_world):
    (x0, y0), (x1, y1) = lab_world.bounds
    xs = x0 + (np.arange(int((x1 - x0) / 0.05 + 1e-9)) + 0.5) * 0.05
    ys = y0 + (np.arange(int((y1 - y0) / 0.05 + 1e-9)) + 0.5) * 0.05
    points = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    expected = np.array([lab_model.is_valid(x, y) for x, y in points])
    np.testing.assert_array_equal(lab_model.are_valid(points), expected)


def test_batch_answers_equal_per_state_answers_near_surfaces(lab_model):
    # Points spaced 0.1 mm across the decision boundary at a wall and a hexagon corner.
    offsets = np.linspace(-0.003, 0.003, 61)
    wall = np.stack([9.0 - 0.177 + offsets, np.full_like(offsets, 3.5)], axis=1)
    corner = np.array([2.5, 4.8]) + np.outer(0.177 + offsets, [-1.0, 0.0])
    points = np.concatenate([wall, corner])
    expected = np.array([lab_model.is_valid(x, y) for x, y in points])
    assert expected.any() and not expected.all()
    np.testing.assert_array_equal(lab_model.are_valid(points), expected)


def test_non_finite_positions_are_invalid(lab_model):
    assert not lab_model.is_valid(float("nan"), 1.0)
    assert not lab_model.are_valid(np.array([[np.nan, 1.0], [np.inf, 2.0]])).any()


def test_scenario_endpoints(lab_model):
    scenarios = load_scenarios()
    assert not lab_model.is_valid(*scenarios["case1"].start)
    for name in ("case2", "case3"):
        start, goal = scenarios[name]
        assert lab_model.is_valid(*start) and lab_model.is_valid(*goal), name


# Rotations (degrees about x, y) and places of the solids; each is the convex hull of
# its corners, far enough from the others that the robot never touches two at once.
TILTED_BOX = trimesh.creation.box((0.6, 0.4, 0.5))


TILTED_BOX.apply_transform(trimesh.transformations.euler_matrix(np.radians(35), np.radians(20), 0))


TILTED_BOX.apply_translation((0.0, 0.0, 0.2))


# Apex above the band, base below the floor: three sloped faces cross both band ends.
TETRAHEDRON = trimesh.convex.convex_hull(
    [(1.2, -0.3, -0.1), (1.8, -0.2, -0.1), (1.5, 0.4, -0.1), (1.45, 0.0, 0.7)]
)


PLATE_IN_BAND = trimesh.creation.box(
    (0.5, 0.3, 0.05), trimesh.transformations.translation_matrix((3.0, 0.0, 0.175))
)


BOX_ACROSS_THE_TOP = trimesh.creation.box(
    (0.4, 0.4, 0.3), trimesh.transformations.translation_matrix((0.0, 1.6, 0.45))
)


MAT_BELOW_THE_BAND = trimesh.creation.box(
    (0.6, 0.6, 0.01), trimesh.transformations.translation_matrix((1.5, 1.6, 0.0))
)


RANDOM_HULL = trimesh.convex.convex_hull(
    np.random.default_rng(5).uniform((2.7, 1.3, -0.1), (3.3, 1.9, 0.6), size=(12, 3))
)


# A shallow ramp: its sloped face crosses the band over 1.2 m, so the robot touches it far
# from the edges of that face's floor polygon, and at the raster's height it is outside.
RAMP = trimesh.convex.convex_hull(
    [(x, y, -0.05) for x in (4.0, 6.0) for y in (-0.5, 0.5)] + [(6.0, -0.5, 0.6), (6.0, 0.5, 0.6)]
)


# A pillar through the whole band: its sides are floor segments, with no face in the band
# to cover their ends.
PILLAR = trimesh.creation.box(
    (0.3, 0.2, 1.0), trimesh.transformations.translation_matrix((5.0, 1.5, 0.3))
)


# A tent: its gables are vertical triangles, base below the band and apex above, whose
# parts in the band are narrower than their bases.
TENT = trimesh.convex.convex_hull(
    [(x, y, -0.1) for x in (4.2, 4.8) for y in (-1.8, -1.2)] + [(4.5, -1.8, 0.7), (4.5, -1.2, 0.7)]
)


# A ball whose sections are polygons of single segments (a box's sides are pairs of
# collinear ones), with room inside it for the robot, so that only containment refuses
# it there; and a diagonal bar whose bounding box covers part of that room.
BALL = trimesh.creation.icosphere(subdivisions=2, radius=0.6).apply_translation((1.5, 3.0, 0.2))


BAR = trimesh.creation.box((2 * np.sqrt(2), 0.1, 1.0))


BAR.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 4, (0, 0, 1)))


BAR.apply_translation((2.0, 4.0, 0.3))


# Solids whose one vertex touches the band widened by the model's 1 mm margin exactly:
# the face parts within it are single points.
ROBOT = load_robot()


HANGING_PYRAMID = trimesh.convex.convex_hull(
    [(0.0, -1.6, ROBOT.height + 1e-3)]
    + [(0.3 * a, -1.6 + 0.3 * b, 0.7) for a in (-1, 1) for b in (-1, 1)]
)


BUMP = trimesh.convex.convex_hull(
    [(1.5, -1.6, ROBOT.ground_clearance - 1e-3)]
    + [(1.5 + 0.3 * a, -1.6 + 0.3 * b, -0.05) for a in (-1, 1) for b in (-1, 1)]
)


APEXES = [(0.0, -1.6), (1.5, -1.6)]


SOLIDS = [
    HANGING_PYRAMID,
    BUMP,
    TILTED_BOX,
    TETRAHEDRON,
    PLATE_IN_BAND,
    BOX_ACROSS_THE_TOP,
    MAT_BELOW_THE_BAND,
    RANDOM_HULL,
    RAMP,
    PILLAR,
    TENT,
    BALL,
    BAR,
]


@pytest.fixture(scope="module")
def scene():
    mesh = trimesh.util.concatenate(SOLIDS)
    assert all(solid.is_watertight and solid.is_convex for solid in SOLIDS)
    return mesh


@pytest.fixture(scope="module")
def model(scene, turtlebot):
    return CollisionModel(scene, turtlebot)


class FclReference:
    """The robot cylinder over its height band against the scene, in python-fcl alone."""

    def __init__(self, mesh: trimesh.Trimesh, radius: float, band: tuple[float, float]):
        bvh = fcl.BVHModel()
        bvh.beginModel(len(mesh.faces), len(mesh.vertices))
        bvh.addSubModel(mesh.vertices.astype(float), mesh.faces.astype(np.int32))
        bvh.endModel()
        self.scene = fcl.CollisionObject(bvh, fcl.Transform())
        self.robot = fcl.CollisionObject(fcl.Cylinder(radius, band[1] - band[0]))
        self.z = (band[0] + band[1]) / 2

    def _at(self, x: float, y: float) -> None:
        self.robot.setTranslation(np.array([x, y, self.z]))

    def touches(self, x: float, y: float) -> bool:
        self._at(x, y)
        return (
            fcl.collide(self.robot, self.scene, fcl.CollisionRequest(), fcl.CollisionResult()) > 0
        )

    def distance(self, x: float, y: float) -> float:
        self._at(x, y)
        return fcl.distance(self.robot, self.scene, fcl.DistanceRequest(), fcl.DistanceResult())


def inside_solids(solids: list[trimesh.Trimesh], points: np.ndarray, z: float) -> np.ndarray:
    """(N,) is each (x, y) at height z inside one of the convex solids (by its faces'
    planes)."""
    inside = np.zeros(len(points), dtype=bool)
    for solid in solids:
        near = np.flatnonzero(
            ((points >= solid.bounds[0, :2]) & (points <= solid.bounds[1, :2])).all(axis=1)
        )
        at = np.column_stack([points[near], np.full(len(near), z)])
        offsets = np.einsum("fi,fi->f", solid.face_normals, solid.triangles[:, 0])
        inside[near[(at @ solid.face_normals.T < offsets).all(axis=1)]] = True
    return inside


@pytest.fixture(scope="module")
def reference(scene, turtlebot):
    return FclReference(scene, turtlebot.radius, (turtlebot.ground_clearance, turtlebot.height))


@pytest.fixture(scope="module")
def points(scene):
    rng = np.random.default_rng(21)
    low, high = scene.bounds[0, :2] - 0.4, scene.bounds[1, :2] + 0.4
    # And points all round the two apexes, within the free radii's reach of them.
    angle = rng.uniform(0, 2 * np.pi, size=(2, 60))
    gap = ROBOT.radius + rng.uniform(0.002, 0.12, size=(2, 60))
    rings = np.array(APEXES)[:, None] + gap[..., None] * np.stack(
        [np.cos(angle), np.sin(angle)], axis=-1
    )
    return np.concatenate([rng.uniform(low, high, size=(3000, 2)), rings.reshape(-1, 2)])


def test_validity_is_fcl_contact_or_containment_of_the_centre(model, reference, points):
    inside = inside_solids(SOLIDS, points, reference.z)
    expected = [
        not reference.touches(x, y) and not enclosed
        for (x, y), enclosed in zip(points.tolist(), inside, strict=True)
    ]
    # Both answers occur, and each kind of solid decides some of them.
    assert 0.1 < np.mean(expected) < 0.9
    np.testing.assert_array_equal(model.are_valid(points), expected)
    np.testing.assert_array_equal([model.is_valid(x, y) for x, y in points.tolist()], expected)


def test_a_robot_of_three_metres_radius_is_refused_exactly_where_fcl_says(scene):
    """The footprint's buckets are half the robot's reach wide, here 1.55 m: each surface
    is still listed in every bucket within reach of it."""
    wide = dataclasses.replace(ROBOT, radius=3.0)
    model = CollisionModel(scene, wide)
    reference = FclReference(scene, wide.radius, (wide.ground_clearance, wide.height))
    rng = np.random.default_rng(8)
    points = rng.uniform(scene.bounds[0, :2] - 3.3, scene.bounds[1, :2] + 3.3, size=(1500, 2))
    expected = [not reference.touches(x, y) for x, y in points.tolist()]
    assert 0.1 < np.mean(expected) < 0.5
    np.testing.assert_array_equal(model.are_valid(points), expected)


def band_part(
    vertices: np.ndarray, faces: np.ndarray, band: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """The triangles' parts between the heights ``band``, by trimesh's slicing (which drops
    a part that only touches the band)."""
    for normal, height in (((0, 0, 1), band[0]), ((0, 0, -1), band[1])):
        vertices, faces, _ = trimesh.intersections.slice_faces_plane(
            vertices, faces, np.array(normal, dtype=float), np.array((0, 0, height))
        )
    return vertices, faces


def horizontal_gaps(
    mesh: trimesh.Trimesh, points: np.ndarray, band: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """(N,) distance on the floor from each point to the mesh's part within the heights
    ``band`` (trimesh slices it), and (N, 2) the nearest point of that part."""
    vertices, faces = band_part(mesh.vertices, mesh.faces, band)
    corners = vertices[faces][:, :, :2]  # (T, 3, 2); a vertical face is a flat triangle
    best = np.full(len(points), np.inf)
    nearest = np.zeros_like(points)
    sides = []
    for k in range(3):
        a, b = corners[None, :, k], corners[None, :, (k + 1) % 3]
        edge, offset = b - a, points[:, None] - a
        t = np.clip(
            np.einsum("pti,pti->pt", offset, np.broadcast_to(edge, offset.shape))
            / np.maximum(np.einsum("pti,pti->pt", edge, edge), 1e-300),
            0.0,
            1.0,
        )
        foot = a + t[:, :, None] * edge
        gap = np.linalg.norm(points[:, None] - foot, axis=2)
        closest = gap.argmin(axis=1)
        better = gap[np.arange(len(points)), closest] < best
        best[better] = gap[better, closest[better]]
        nearest[better] = foot[better, closest[better]]
        sides.append(edge[..., 0] * offset[..., 1] - edge[..., 1] * offset[..., 0])
    sides = np.stack(sides)
    inside = ((sides > 0).all(axis=0) | (sides < 0).all(axis=0)).any(axis=1)
    best[inside] = 0.0
    nearest[inside] = points[inside]
    # The band is closed: a vertex on its boundary, which slicing drops, belongs to it.
    z = mesh.vertices[:, 2]
    touching = mesh.vertices[(z >= band[0]) & (z <= band[1]), :2]
    if len(touching):
        gap = np.linalg.norm(points[:, None] - touching[None], axis=2)
        closest = gap.argmin(axis=1)
        better = gap[np.arange(len(points)), closest] < best
        best[better] = gap[better, closest[better]]
        nearest[better] = touching[closest[better]]
    return best, nearest


def test_free_radii_are_the_sideways_clearance_of_the_band_widened_by_the_margin(
    model, scene, turtlebot, points
):
    """A radius is the floor distance to the surfaces within the band widened by 1 mm at
    both ends, less the robot's radius and 1 mm, capped at 0.1 m: how far the robot may
    move sideways, which for a sloped face is more than FCL's 3D distance."""
    band = (turtlebot.ground_clearance, turtlebot.height)
    gaps, _ = horizontal_gaps(scene, points, (band[0] - 1e-3, band[1] + 1e-3))
    radii = model.free_radii(points)
    certified = radii > 0
    assert certified.sum() > 1000 and (radii[certified] < 0.1).sum() > 200
    expected = np.minimum(gaps - turtlebot.radius - 1e-3, 0.1)
    np.testing.assert_allclose(radii[certified], expected[certified], rtol=0, atol=1e-9)
    # Every point far enough from the widened band's surfaces and outside the solids
    # is certified.
    outside = ~inside_solids(SOLIDS, points, 0.2)
    assert (certified == (outside & (expected > 0))).all()


def test_the_robot_touches_a_surface_just_beyond_its_sideways_clearance(
    model, scene, reference, turtlebot, points
):
    """Moved towards the nearest surface within the band by its clearance less 0.2 mm, the
    robot touches nothing (FCL); by 0.2 mm more, it touches: the clearance is exact, and a
    free radius never exceeds it."""
    band = (turtlebot.ground_clearance, turtlebot.height)
    gaps, nearest = horizontal_gaps(scene, points, band)
    clearance = gaps - turtlebot.radius
    near = np.flatnonzero((clearance > 0.005) & (clearance < 0.09))[:150]
    assert len(near) == 150
    assert (model.free_radii(points[near]) <= clearance[near] - 1e-3 + 1e-12).all()
    towards = (nearest[near] - points[near]) / gaps[near, None]
    for margin, touches in ((-2e-4, False), (2e-4, True)):
        moved = points[near] + (clearance[near] + margin)[:, None] * towards
        assert [reference.touches(x, y) for x, y in moved.tolist()] == [touches] * len(near)
    # Sloped faces make FCL's 3D distance shorter than the sideways clearance somewhere
    # (FCL's distances run up to 1e-4 m long, as on the lab).
    distances = np.array([reference.distance(x, y) for x, y in points[near].tolist()])
    assert (distances <= clearance[near] + 1e-4).all()
    assert (distances < clearance[near] - 1e-3).any()


@pytest.mark.parametrize(
    ("solid", "what"),
    [
        (PLATE_IN_BAND, "a plate inside the band blocks the robot"),
        (BOX_ACROSS_THE_TOP, "a box whose underside is in the band blocks the robot"),
        (TETRAHEDRON, "a solid rising through the band blocks the robot"),
    ],
)
def test_the_band_decides_which_solids_block(model, solid, what):
    x, y = solid.centroid[:2]
    assert not model.is_valid(x, y), what
    assert model.free_radii(np.array([[x, y]]))[0] == -np.inf, what


def test_a_mat_below_the_band_is_driven_over(model):
    x, y = MAT_BELOW_THE_BAND.centroid[:2]
    assert model.is_valid(x, y)
    assert model.free_radii(np.array([[x, y]]))[0] > 0


def reference_hulls(mesh: trimesh.Trimesh, band: tuple[float, float]) -> list[np.ndarray]:
    """Per non-vertical face meeting the heights ``band``, in face order: the convex hull
    (counter-clockwise from its lowest-then-leftmost corner, collinear points dropped) of
    the floor projection of its part within them, by trimesh's slicing and scipy's Qhull."""
    from scipy.spatial import ConvexHull

    hulls = []
    for face in mesh.faces[np.abs(mesh.face_normals[:, 2]) > 1e-9]:
        corners = mesh.vertices[face]
        if corners[:, 2].max() < band[0] or corners[:, 2].min() > band[1]:
            continue
        vertices, faces = band_part(corners, np.array([[0, 1, 2]]), band)
        # The band is closed: a corner on its boundary, which slicing drops, is kept.
        on_band = corners[(corners[:, 2] >= band[0]) & (corners[:, 2] <= band[1])]
        points = np.unique(
            np.concatenate([vertices[np.unique(faces)], on_band])[:, :2].round(12), axis=0
        )
        if len(points) <= 2:
            hulls.append(points)
            continue
        ring = points[ConvexHull(points).vertices]  # counter-clockwise
        # Qhull keeps a corner that rounding put a hair outside the line of its neighbours.
        before, after = np.roll(ring, 1, axis=0) - ring, np.roll(ring, -1, axis=0) - ring
        turn = before[:, 0] * after[:, 1] - before[:, 1] * after[:, 0]
        ring = ring[np.abs(turn) > 1e-12]
        hulls.append(np.roll(ring, -np.lexsort((ring[:, 0], ring[:, 1]))[0], axis=0))
    return hulls


@pytest.mark.parametrize("widened", [True, False])
def test_sloped_and_level_faces_are_stored_as_counter_clockwise_hulls(scene, turtlebot, widened):
    """Each face that is not vertical becomes the convex hull of its part within the band
    (widened, or narrowed, by the 1 mm margin), counter-clockwise as the inside test of
    the distance kernel needs, collinear points dropped (the test builds its own model,
    so that a mutation run credits the build to it)."""
    model = CollisionModel(scene, turtlebot)
    margin = 1e-3 if widened else -1e-3
    band = (turtlebot.ground_clearance - margin, turtlebot.height + margin)
    expected = reference_hulls(scene, band)
    polygons = model.footprint.outer if widened else model.footprint.inner
    assert len(expected) > 20 and any(len(hull) >= 4 for hull in expected)
    for k, hull in enumerate(expected):
        stored = polygons.vertices[k, : polygons.counts[k]]
        if len(stored) >= 3:
            stored = np.roll(stored, -np.lexsort((stored[:, 0], stored[:, 1]))[0], axis=0)
        np.testing.assert_allclose(stored, hull, rtol=0, atol=1e-9, err_msg=f"face {k}")


def test_the_checkers_clearance_is_the_models_at_the_states_position(model, points):
    """OMPL asks ``clearance(state)`` (optimization objectives use it): FCL's distance at
    that state's (x, y), not at any other coordinate."""
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(-5.0)
    bounds.setHigh(5.0)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    checker = FclValidityChecker(si, model)
    state = si.allocState()
    free = points[model.free_radii(points) > 0.05][:20]
    assert len(free) == 20 and not np.isclose(free[:, 0], free[:, 1]).any()
    for x, y in free.tolist():
        state[0], state[1] = x, y
        assert checker.clearance(state) == model.clearance(x, y) > 0


def test_the_model_keeps_its_robot_and_margin_and_refuses_a_negative_margin(scene, turtlebot):
    model = CollisionModel(scene, turtlebot, safety_margin=0.02)
    assert model.robot is turtlebot and model.safety_margin == 0.02
    assert model.radius == turtlebot.radius + 0.02
    assert model.fcl_queries == 0  # counts FCL's queries from the start
    assert model.is_valid(-1.0, -1.0) and model.fcl_queries == 1
    message = r"^safety margin \(m\) must be a finite number >= 0, got -0.01$"
    with pytest.raises(GridplanInputError, match=message):
        CollisionModel(scene, turtlebot, safety_margin=-0.01)


def test_a_mesh_without_triangles_or_with_an_open_part_is_refused_by_name():
    from gridplan_ompl.collision.solids import solid_labels

    empty = trimesh.Trimesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=int), process=False)
    with pytest.raises(GridplanInputError, match=r"^world mesh holds no triangles$"):
        solid_labels(empty)
    with pytest.raises(GridplanInputError, match=r"^lab\.stl holds no triangles$"):
        solid_labels(empty, "lab.stl")
    one_triangle = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False)
    open_part = trimesh.util.concatenate([BALL, one_triangle])
    message = (
        "world mesh: 1 of 2 components are not watertight (validity needs closed solids to "
        "tell inside from outside); close the mesh, e.g. with trimesh's fill_holes() or a "
        "mesh repair tool"
    )
    with pytest.raises(GridplanInputError) as refused:
        solid_labels(open_part)
    assert str(refused.value) == message
    broken = trimesh.Trimesh(
        np.where(BALL.vertices == BALL.vertices.max(), np.nan, BALL.vertices),
        BALL.faces,
        process=False,
    )
    with pytest.raises(GridplanInputError, match=r"^ball\.stl has non-finite vertex coordinates$"):
        solid_labels(broken, "ball.stl")
    labels = solid_labels(trimesh.util.concatenate(SOLIDS))
    assert labels.max() + 1 == len(SOLIDS)


def test_batch_answers_are_one_bool_or_float_per_row_empty_batches_included(model, points):
    free = points[model.are_valid(points)]
    starts, ends = free[:50], free[50:100]
    for rows in (50, 0):
        valid = model.are_valid(starts[:rows])
        radii = model.free_radii(starts[:rows])
        motions = model.interior_motions_valid(starts[:rows], ends[:rows], 8)
        assert valid.dtype == motions.dtype == bool and radii.dtype == float
        assert valid.shape == radii.shape == motions.shape == (rows,)
    # Both answers occur among the motions, and those of single-segment motions (no
    # interior states) are all true.
    assert 0 < model.interior_motions_valid(starts, ends, 8).sum() < 50
    assert model.interior_motions_valid(starts, ends, 1).all()


def interior_states_valid(model, start, end, segments: int) -> bool:
    """Each interior state of the motion asked of ``is_valid``, one by one."""
    return all(model.is_valid(*(start + k / segments * (end - start))) for k in range(1, segments))


def test_interior_motion_checks_are_the_interior_states_validity(model, points):
    """Between valid states, certified by the endpoints' free radii or asked state by state:
    the answer is that of ``is_valid`` at each interior state; one motion alone and a
    single interior state included. Motions of every length from 2 cm to 3 m, motions
    that end just past a solid, and motions through the origin (where the tilted box is)."""
    rng = np.random.default_rng(8)
    radii = model.free_radii(points)
    free, near = points[radii >= 0], points[(radii > 0) & (radii < 0.1)]

    def unit(count: int) -> np.ndarray:
        heading = rng.uniform(0, 2 * np.pi, count)
        return np.stack([np.cos(heading), np.sin(heading)], axis=1)

    length = np.exp(rng.uniform(np.log(0.02), np.log(3.0), 300))
    anywhere = free[rng.choice(len(free), 300)]
    just_past = near[rng.choice(len(near), 300)]
    across = free[np.linalg.norm(free, axis=1) < 1.2][:100]
    starts = np.concatenate(
        [anywhere, just_past - rng.uniform(1.0, 3.0, (300, 1)) * unit(300), across]
    )
    ends = np.concatenate([anywhere + length[:, None] * unit(300), just_past, -across])
    keep = model.are_valid(starts) & model.are_valid(ends)
    starts, ends = starts[keep], ends[keep]
    for segments in (2, 3, 40):
        expected = [
            interior_states_valid(model, s, e, segments) for s, e in zip(starts, ends, strict=True)
        ]
        assert 5 <= len(expected) - sum(expected) <= len(expected) - 5
        np.testing.assert_array_equal(
            model.interior_motions_valid(starts, ends, segments), expected
        )
        for k in np.flatnonzero(~np.array(expected))[:5]:
            assert not model.interior_motions_valid(starts[k], ends[k], segments)[0]


def test_states_within_an_endpoints_free_radius_are_not_asked(scene, turtlebot, points):
    """Only the interior states at least an endpoint's free radius from both endpoints
    are asked of ``are_valid``."""
    model = CollisionModel(scene, turtlebot)
    rng = np.random.default_rng(3)
    free = points[model.free_radii(points) > 0.02]
    starts = free[rng.choice(len(free), 200)]
    ends = free[rng.choice(len(free), 200)]
    ends = starts + (ends - starts) * rng.uniform(0.05, 1.0, (200, 1))
    valid = model.are_valid(ends)
    starts, ends = starts[valid], ends[valid]
    segments = 20
    fractions = np.arange(1, segments) / segments
    length = np.linalg.norm(ends - starts, axis=1)[:, None]
    from_start = fractions * length >= model.free_radii(starts)[:, None]
    from_end = (1 - fractions) * length >= model.free_radii(ends)[:, None]
    motion, step = np.nonzero(from_start & from_end)
    expected = starts[motion] + fractions[step, None] * (ends - starts)[motion]
    assert 100 < len(expected) < 0.9 * len(starts) * (segments - 1)

    asked = []
    answer = model.are_valid

    def recording(states: np.ndarray) -> np.ndarray:
        asked.append(states)
        return answer(states)

    model.are_valid = recording
    model.interior_motions_valid(starts, ends, segments)
    np.testing.assert_allclose(np.concatenate(asked), expected, rtol=0, atol=1e-12)


def test_points_on_the_line_of_a_wall_face_beyond_its_end_are_as_far_as_its_corner(model):
    """The pillar's sides are vertical: each is a floor segment, and a point on that
    segment's line beyond its end is no nearer than the corner."""
    beyond = np.array([0.2, 0.25, 0.3])
    points = np.concatenate(
        [
            np.stack([5.15 + beyond, np.full(3, 1.6)], axis=1),
            np.stack([4.85 - beyond, np.full(3, 1.4)], axis=1),
            np.stack([np.full(3, 5.15), 1.6 + beyond], axis=1),
        ]
    )
    radius = ROBOT.radius + 1e-3
    np.testing.assert_allclose(
        model.free_radii(points), np.minimum(np.tile(beyond, 3) - radius, 0.1), rtol=0, atol=1e-12
    )


def test_non_finite_positions_are_invalid_and_leave_the_rest_of_a_batch_alone(model, points):
    batch = np.concatenate([[[np.nan, 0.0], [0.0, np.inf]], points[:300], [[-np.inf, 1.0]]])
    expected = [model.is_valid(x, y) for x, y in batch.tolist()]
    assert expected[:2] == [False, False] and 0 < sum(expected) < 300
    np.testing.assert_array_equal(model.are_valid(batch), expected)
    radii = model.free_radii(batch)
    assert (radii[[0, 1, -1]] == -np.inf).all()
    np.testing.assert_array_equal(radii[2:-1], model.free_radii(points[:300]))


def test_fcl_decides_exactly_the_positions_in_the_millimetre_band_of_contact(scene, points):
    """FCL is asked where the floor distance to the band widened by 1 mm is at most the
    radius plus 1 mm and that to the band narrowed by 1 mm at least the radius less 1 mm,
    and nowhere else (outside the solids)."""
    model = CollisionModel(scene, ROBOT)
    band = (ROBOT.ground_clearance, ROBOT.height)
    widened, narrowed = (band[0] - 1e-3, band[1] + 1e-3), (band[0] + 1e-3, band[1] - 1e-3)
    # Points 3 mm either side of contact, each moved from a free point along the line
    # from its nearest surface point.
    rng = np.random.default_rng(4)
    free = points[model.free_radii(points) > 0]
    gaps, nearest = horizontal_gaps(scene, free, widened)
    away = (free - nearest) / gaps[:, None]
    near = nearest + away * (ROBOT.radius + rng.uniform(-3e-3, 3e-3, len(free)))[:, None]
    outside = ~np.any([inside_solids(SOLIDS, near, z) for z in np.linspace(*widened, 9)], axis=0)
    near = np.concatenate([near[outside], free])
    outer, _ = horizontal_gaps(scene, near, widened)
    inner, _ = horizontal_gaps(scene, near, narrowed)
    asked = (outer <= ROBOT.radius + 1e-3) & (inner >= ROBOT.radius - 1e-3)
    assert asked.sum() > 50
    before = model.fcl_queries
    model.free_radii(near)
    assert model.fcl_queries - before == asked.sum()


def test_far_from_every_surface_the_free_radius_is_the_cap_inside_the_index_and_beyond(model):
    """Along the edge of the footprint's bucket index, 1 mm inside it and 1 mm beyond,
    corners included, the robot is farther than its reach from every surface."""
    footprint = model.footprint
    low = footprint.origin
    high = footprint.origin + np.array(footprint.shape) * footprint.size
    points = []
    for offset in (-1e-3, 1e-3):
        a, b = low - offset, high + offset
        along = np.linspace(0, 1, 25)[:, None]
        points += [a + along * [b[0] - a[0], 0], a + along * [0, b[1] - a[1]]]
        points += [b - along * [b[0] - a[0], 0], b - along * [0, b[1] - a[1]]]
    # And beside the corners: in the last bucket row or column, 1 mm beyond the other edge.
    points += [[[high[0] - 1e-3, high[1] + 1e-3], [high[0] + 1e-3, high[1] - 1e-3]]]
    points = np.concatenate(points)
    np.testing.assert_allclose(model.free_radii(points), 0.1, rtol=0, atol=1e-12)


def test_a_robot_narrower_than_the_default_raster_spacing_is_refused_inside_a_thin_solid():
    """A 4 mm robot on the centre line of an 8.4 mm wall, set diagonally to the raster,
    touches neither face: the raster, spaced finer than the robot's radius for it, refuses
    every such position; 5 mm outside the wall is free."""
    wall = trimesh.creation.box((0.0084, 1.0, 1.0))
    wall.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 4, (0, 0, 1)))
    wall.apply_translation((0, 0, 0.3))
    model = CollisionModel(wall, dataclasses.replace(ROBOT, radius=0.004))
    along = np.linspace(-0.3, 0.3, 400)[:, None] * [-np.sqrt(0.5), np.sqrt(0.5)]
    normal = np.array([np.sqrt(0.5), np.sqrt(0.5)])
    offsets = np.random.default_rng(2).uniform(-1.5e-4, 1.5e-4, (400, 1))
    inside = along + offsets * normal
    outside = along + np.where(offsets > 0, 0.0092, -0.0092) * normal
    assert not model.are_valid(inside).any()
    assert not any(model.is_valid(x, y) for x, y in inside.tolist())
    assert model.are_valid(outside).all()


def box_sides(box: trimesh.Trimesh) -> list[list[tuple[float, float]]]:
    """The floor sides of an upright box: the edges of its bottom face, each sorted."""
    bottom = box.vertices[box.vertices[:, 2] == box.vertices[:, 2].min(), :2]
    centre = bottom.mean(axis=0)
    corners = bottom[np.argsort(np.arctan2(*(bottom - centre).T[::-1]))]
    return [sorted(map(tuple, (corners[k], corners[(k + 1) % 4]))) for k in range(4)]


def stored_segments(polygons) -> list[list[tuple[float, float]]]:
    """The footprint's floor segments (all its polygons must be segments), each sorted."""
    assert polygons.counts.tolist() == [2] * len(polygons.counts)
    return sorted(sorted(map(tuple, segment[:2].tolist())) for segment in polygons.vertices)


@pytest.mark.parametrize("subdivisions", [0, 2])
def test_each_wall_face_is_one_floor_segment_its_triangles_merged(subdivisions):
    """A wall face of two triangles, or of 32 (pieces nested in others along the wall)."""
    pillar = PILLAR
    for _ in range(subdivisions):
        pillar = pillar.subdivide()
    model = CollisionModel(pillar, ROBOT)
    sides = sorted(box_sides(PILLAR))
    assert len(sides) == 4
    for polygons in (model.footprint.outer, model.footprint.inner):
        np.testing.assert_allclose(stored_segments(polygons), sides, rtol=0, atol=1e-9)


def test_building_a_model_warns_of_nothing(scene):
    """Level edges and axis-aligned section segments divide by zero where their answers
    are not used; the build says nothing of it."""
    # And a box whose top is level with the band widened by 1 mm: its side faces' top
    # edges lie at that height.
    box = trimesh.creation.box(bounds=[[0.0, 0.0, 0.0], [0.5, 0.5, ROBOT.height + 1e-3]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        CollisionModel(scene, ROBOT)
        CollisionModel(box, ROBOT)


def test_a_robot_clears_a_low_box_beneath_its_ground_clearance():
    """A robot whose body starts 30 cm up drives over a 25 cm box: the box is outside its
    band, so neither its faces nor its inside count, wherever the robot stands over it."""
    low_box = trimesh.creation.box(bounds=[[0.0, 0.0, 0.0], [1.0, 1.0, 0.25]])
    raised = dataclasses.replace(ROBOT, ground_clearance=0.3, height=0.4)
    model = CollisionModel(low_box, raised)
    over = np.random.default_rng(6).uniform(-0.5, 1.5, (200, 2))
    assert model.are_valid(over).all()
    assert all(model.is_valid(x, y) for x, y in over.tolist())


def raster_samples(raster) -> np.ndarray:
    rows, columns = raster.shape
    xs, ys = np.meshgrid(np.arange(columns), np.arange(rows))
    return raster.origin + raster.spacing * np.stack([xs.ravel(), ys.ravel()], axis=1)


def test_the_raster_marks_exactly_the_samples_inside_a_solid_at_its_height(model, scene):
    height = _section_height(scene, (ROBOT.ground_clearance, ROBOT.height))
    expected = inside_solids(SOLIDS, raster_samples(model.raster), height)
    assert 3000 < expected.sum() < expected.size / 4
    np.testing.assert_array_equal(model.raster.inside.ravel(), expected)


def section_containment(mesh: trimesh.Trimesh, height: float, samples: np.ndarray) -> np.ndarray:
    """Even-odd containment of each sample in trimesh's section loops of each solid, by
    matplotlib's point-in-polygon test, OR-ed over the solids."""
    from matplotlib.path import Path

    inside = np.zeros(len(samples), dtype=bool)
    for solid in mesh.split(only_watertight=False):
        section = solid.section(plane_origin=[0, 0, height], plane_normal=[0, 0, 1])
        if section is None:
            continue
        parity = np.zeros(len(samples), dtype=bool)
        for loop in section.discrete:
            parity ^= Path(loop[:, :2]).contains_points(samples)
        inside |= parity
    return inside


def test_the_lab_raster_marks_exactly_the_samples_inside_its_solids(lab_world, lab_model):
    height = _section_height(lab_world.mesh, (ROBOT.ground_clearance, ROBOT.height))
    expected = section_containment(lab_world.mesh, height, raster_samples(lab_model.raster))
    assert 10000 < expected.sum() < expected.size / 2
    np.testing.assert_array_equal(lab_model.raster.inside.ravel(), expected)


def test_the_raster_of_a_ring_marks_the_samples_inside_it_alone():
    """A ring's section is not convex: samples in its left part have three crossings to
    their right."""
    ring = trimesh.creation.annulus(r_min=0.4, r_max=0.8, height=1.0).apply_translation((0, 0, 0.3))
    model = CollisionModel(ring, ROBOT)
    samples = raster_samples(model.raster)
    height = _section_height(ring, (ROBOT.ground_clearance, ROBOT.height))
    expected = section_containment(ring, height, samples)
    assert 1000 < expected.sum() < expected.size / 2
    np.testing.assert_array_equal(model.raster.inside.ravel(), expected)


def test_a_rod_thinner_than_the_raster_spacing_leaves_the_solids_after_it_in_the_raster():
    """A 5 mm rod between two sample columns and rows has no sample inside it; the ball
    that follows it in the mesh is still rastered."""
    low = BALL.bounds[0, :2] - (ROBOT.radius + 2 * 0.02)  # the raster's origin (spacing 2 cm)
    centre = low + 0.02 * (np.floor((BALL.bounds[1, :2] - 0.05 - low) / 0.02) + 0.5)
    rod = trimesh.creation.box((0.005, 0.005, 1.0)).apply_translation((*centre, 0.3))
    mesh = trimesh.util.concatenate([rod, BALL])
    model = CollisionModel(mesh, ROBOT)
    np.testing.assert_array_equal(model.raster.origin, low)
    height = _section_height(mesh, (ROBOT.ground_clearance, ROBOT.height))
    expected = inside_solids([rod, BALL], raster_samples(model.raster), height)
    assert expected.sum() > 1000
    np.testing.assert_array_equal(model.raster.inside.ravel(), expected)


def spoke(degrees: float) -> trimesh.Trimesh:
    """A 10 cm thick bar whose centre line runs through the origin, 1.5 to 2.5 m out."""
    bar = trimesh.creation.box((1.0, 0.1, 1.0)).apply_translation((2.0, 0.0, 0.3))
    return bar.apply_transform(
        trimesh.transformations.rotation_matrix(np.radians(degrees), (0, 0, 1))
    )


def test_wall_faces_on_one_line_with_a_gap_and_diagonal_faces_stay_their_own_segments():
    """Two pillars in a row share the lines of two sides, with a gap between their pieces;
    the bar's faces are diagonal; two spokes' long faces lie on lines of different
    directions at the same distance from the origin: every face is still one segment, its
    own."""
    beside = PILLAR.copy().apply_translation((0.6, 0.0, 0.0))
    for boxes in ([PILLAR, beside], [BAR], [spoke(30), spoke(60)]):
        model = CollisionModel(trimesh.util.concatenate(boxes), ROBOT)
        sides = sorted(side for box in boxes for side in box_sides(box))
        np.testing.assert_allclose(stored_segments(model.footprint.outer), sides, rtol=0, atol=1e-9)
