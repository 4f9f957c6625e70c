"""The batch validity paths equal OMPL's state-by-state answers on the real lab mesh.

``FclValidityChecker.are_valid`` must answer as ``si.isValid`` does and
``interior_motions_valid`` as ``si.checkMotion`` does, above all near obstacles, where
the rasters' shortcuts stop and FCL decides: the random states here lie within 0.3 m
of an obstacle's surface (measured beyond the robot's radius), both sides of it, and
the motions graze surfaces or pass corners within millimetres of touching them. The
grid planners build their move graph with the batch calls; the graph rebuilt here with
``si.isValid`` and ``si.checkMotion`` and searched by the independent reference A* must
give the same expanded-node counts and path costs, and a move must be allowed exactly
when ``si.checkMotion`` allows it, whatever number of segments OMPL splits it into."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ompl import base as ob
from ompl import geometric as og

from gridplan_ompl import FclValidityChecker, GridAStar, JumpAStar, ModifiedAStar, make_setup

from ..reference.astar import MOVES, MoveRules, astar

NEAR = 0.3  # how far beyond the robot's radius from a surface the states are drawn (m)
PROPERTY = settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


@pytest.fixture(scope="module")
def lab_si():
    """The lab's SpaceInformation with its FCL checker, as make_setup builds it, set up."""
    ss = make_setup(scenario="case2")
    si = ss.getSpaceInformation()
    # Until it is set up (solve() does it), si.checkMotion checks the end state alone.
    si.setup()
    return ss, si


@pytest.fixture(scope="module")
def surfaces(lab_world, turtlebot) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) of points on the obstacle walls the robot's cylinder can touch, and the unit
    horizontal direction out of the obstacle there."""
    mesh = lab_world.mesh
    z = mesh.triangles[:, :, 2]
    in_band = (z.min(axis=1) < turtlebot.height) & (z.max(axis=1) > turtlebot.ground_clearance)
    upright = np.linalg.norm(mesh.face_normals[:, :2], axis=1) > 0.5
    weight = mesh.area_faces * (in_band & upright)
    points, faces = trimesh.sample.sample_surface(mesh, 4000, face_weight=weight, seed=3)
    outward = mesh.face_normals[faces, :2]
    return points[:, :2], outward / np.linalg.norm(outward, axis=1, keepdims=True)


@pytest.fixture(scope="module")
def corners(lab_world, turtlebot) -> np.ndarray:
    """(x, y) of the obstacles' vertical edges the robot's cylinder can touch (their
    lower vertices)."""
    vertices = lab_world.mesh.vertices
    return np.unique(vertices[vertices[:, 2] < turtlebot.height, :2], axis=0)


def _turned(vector: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]])


def near_obstacles(surfaces, radius: float):
    """Strategy: a state within radius + NEAR of a surface point, in any direction or
    nearly straight out of the obstacle, often within 1 cm of the radius (where validity
    changes)."""
    points, normals = surfaces
    turn = st.floats(-math.pi, math.pi) | st.floats(-0.3, 0.3)
    distance = st.floats(0.0, radius + NEAR) | st.floats(radius - 0.01, radius + 0.01)
    return st.tuples(st.integers(0, len(points) - 1), turn, distance).map(
        lambda d: points[d[0]] + d[2] * _turned(normals[d[0]], d[1])
    )


def motions_near_obstacles(surfaces, corners: np.ndarray, radius: float):
    """Strategy: (anchor, unit direction, fraction) of a motion whose state at ``fraction``
    of its length is the anchor. Either the motion starts one radius or more out of a
    surface (often at most 1 cm more) and goes in any direction or grazes along it, or it
    passes an obstacle's corner within 3 mm of touching it, anywhere along the motion:
    such a motion collides over a few cm or less, and only checks close enough together
    see it."""
    points, normals = surfaces
    along = st.sampled_from([-1.0, 1.0]).flatmap(
        lambda side: st.floats(side * math.pi / 2 - 0.2, side * math.pi / 2 + 0.2)
    )
    turn = st.floats(-math.pi, math.pi) | along
    clearance = st.floats(0.0, NEAR) | st.floats(0.0, 0.01)

    def from_surface(draw: tuple[int, float, float]):
        k, angle, extra = draw
        return points[k] + (radius + extra) * normals[k], _turned(normals[k], angle), 0.0

    def past_corner(draw: tuple[int, float, float, float]):
        k, heading, offset, fraction = draw
        direction = np.array([math.cos(heading), math.sin(heading)])
        return corners[k] + offset * _turned(direction, math.pi / 2), direction, fraction

    surface_motions = st.tuples(st.integers(0, len(points) - 1), turn, clearance).map(from_surface)
    corner_motions = st.tuples(
        st.integers(0, len(corners) - 1),
        st.floats(-math.pi, math.pi),
        st.floats(radius - 0.003, radius + 0.001) | st.floats(-radius - 0.001, -radius + 0.003),
        st.floats(0.0, 1.0),
    ).map(past_corner)
    return surface_motions | corner_motions


def set_state(state: ob.State, point) -> ob.State:
    state[0], state[1] = float(point[0]), float(point[1])
    return state


def per_state(si: ob.SpaceInformation, points: np.ndarray) -> np.ndarray:
    state = si.allocState()
    return np.array([si.isValid(set_state(state, p)) for p in points], dtype=bool)


def per_motion(si: ob.SpaceInformation, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    a, b = si.allocState(), si.allocState()
    return np.array(
        [
            si.checkMotion(set_state(a, p), set_state(b, q))
            for p, q in zip(starts, ends, strict=True)
        ],
        dtype=bool,
    )


def segment_count(si: ob.SpaceInformation, start, end) -> int:
    a, b = set_state(si.allocState(), start), set_state(si.allocState(), end)
    return int(si.getStateSpace().validSegmentCount(a, b))


def test_near_obstacle_states_cover_both_answers_and_agree(lab_si, surfaces, turtlebot):
    _, si = lab_si
    rng = np.random.default_rng(11)
    surface = surfaces[0][rng.integers(len(surfaces[0]), size=4000)]
    angle = rng.uniform(0, 2 * math.pi, size=4000)
    distance = rng.uniform(0, turtlebot.radius + NEAR, size=4000)
    points = surface + distance[:, None] * np.column_stack((np.cos(angle), np.sin(angle)))
    expected = per_state(si, points)
    assert 0.1 < expected.mean() < 0.9
    checker = si.getStateValidityChecker()
    assert isinstance(checker, FclValidityChecker)
    np.testing.assert_array_equal(checker.are_valid(points), expected)


def test_are_valid_equals_is_valid_near_obstacles(lab_si, surfaces, turtlebot):
    _, si = lab_si
    checker = si.getStateValidityChecker()

    @PROPERTY
    @given(st.lists(near_obstacles(surfaces, turtlebot.radius), min_size=1, max_size=40))
    def check(points):
        points = np.array(points)
        np.testing.assert_array_equal(checker.are_valid(points), per_state(si, points))

    check()


def test_interior_motions_valid_equals_check_motion_near_obstacles(
    lab_si, surfaces, corners, turtlebot
):
    _, si = lab_si
    checker = si.getStateValidityChecker()
    seen = {True: 0, False: 0}

    @PROPERTY
    @given(
        motions=st.lists(
            motions_near_obstacles(surfaces, corners, turtlebot.radius), min_size=10, max_size=40
        ),
        length=st.floats(0.005, 0.8),
    )
    def check(motions, length):
        anchors, directions, fractions = (np.array(column) for column in zip(*motions, strict=True))
        starts = anchors - (length * fractions)[:, None] * directions
        ends = starts + length * directions
        # interior_motions_valid takes motions between valid states, as the planners ask it.
        valid = per_state(si, starts) & per_state(si, ends)
        starts, ends = starts[valid], ends[valid]
        counts = np.array([segment_count(si, a, b) for a, b in zip(starts, ends, strict=True)])
        expected = per_motion(si, starts, ends)
        for segments in np.unique(counts):
            same = counts == segments
            got = checker.interior_motions_valid(starts[same], ends[same], int(segments))
            np.testing.assert_array_equal(got, expected[same])
        for answer in expected.tolist():
            seen[answer] += 1

    check()
    assert seen[True] > 0 and seen[False] > 0, seen


def test_interior_motions_valid_equals_check_motion_past_many_corners(lab_si, corners, turtlebot):
    """A large sample of the corner-passing motions, most of which collide over a few cm or
    less: a batch that checks fewer states, or skips more near an endpoint, than OMPL's
    motion validator gets some of them wrong."""
    _, si = lab_si
    rng = np.random.default_rng(5)
    n = 10_000
    heading = rng.uniform(-math.pi, math.pi, n)
    direction = np.column_stack((np.cos(heading), np.sin(heading)))
    side = rng.choice([-1.0, 1.0], n) * rng.uniform(-0.003, 0.001, n) + turtlebot.radius
    across = np.column_stack((-direction[:, 1], direction[:, 0]))
    anchors = corners[rng.integers(len(corners), size=n)] + side[:, None] * across
    length = rng.uniform(0.05, 0.6, n)
    starts = anchors - (length * rng.uniform(0.0, 1.0, n))[:, None] * direction
    ends = starts + length[:, None] * direction
    valid = per_state(si, starts) & per_state(si, ends)
    starts, ends = starts[valid], ends[valid]
    counts = np.array([segment_count(si, a, b) for a, b in zip(starts, ends, strict=True)])
    expected = per_motion(si, starts, ends)
    assert len(expected) > 1000 and 0.2 < expected.mean() < 0.9
    checker = si.getStateValidityChecker()
    got = np.empty(len(starts), dtype=bool)
    for segments in np.unique(counts):
        same = counts == segments
        got[same] = checker.interior_motions_valid(starts[same], ends[same], int(segments))
    np.testing.assert_array_equal(got, expected)


# --- the grid planners' move graph ------------------------------------------------------

# Squares of the lab (low corner, side in m) where 25 cm cells have valid centres joined
# by invalid motions: table legs between them, obstacle corners clipped by a diagonal.
WINDOWS = {
    "room A, table legs": ((5.0, 4.0), 2.5),
    "room A, near the interior wall": ((7.0, 4.0), 2.5),
    "room A, west of the table": ((4.0, 3.0), 2.5),
}
RESOLUTION = 0.25
PLANNERS = (GridAStar, ModifiedAStar, JumpAStar)


def window_setup(lab_model, low, size: float) -> og.SimpleSetup:
    """A SimpleSetup on a square of the lab with the lab's FCL checker and motion step."""
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    for axis in range(2):
        bounds.setLow(axis, low[axis])
        bounds.setHigh(axis, low[axis] + size)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    ss.setStateValidityChecker(FclValidityChecker(si, lab_model))
    si.setStateValidityCheckingResolution(0.01 / space.getMaximumExtent())
    si.setup()  # ss.setup() before a query is set crashes the process
    return ss


class ReferenceGraph:
    """Cells and moves of a grid decided one by one with si.isValid and si.checkMotion."""

    def __init__(self, si: ob.SpaceInformation, low, size: float, resolution: float) -> None:
        self.n = math.floor(size / resolution + 1e-9)
        # Cell centres as the grid computes them (lo + (i + 0.5) r), to the last bit.
        x, y = (low[axis] + (np.arange(self.n) + 0.5) * resolution for axis in range(2))
        self.centres = np.stack(np.meshgrid(x, y, indexing="ij"), axis=-1)
        self.valid = per_state(si, self.centres.reshape(-1, 2)).reshape(self.n, self.n)
        self.motion = {}
        a, b = si.allocState(), si.allocState()
        for i, j in zip(*np.nonzero(self.valid), strict=True):
            for di, dj in MOVES:
                k, m = i + di, j + dj
                if 0 <= k < self.n and 0 <= m < self.n and self.valid[k, m]:
                    ok = si.checkMotion(
                        set_state(a, self.centres[i, j]), set_state(b, self.centres[k, m])
                    )
                    self.motion[(int(i), int(j)), (di, dj)] = ok

    def rules(self, corner_cutting: bool, order=MOVES) -> MoveRules:
        return MoveRules(
            self.valid, corner_cutting, lambda cell, move: self.motion[cell, move], order
        )


@pytest.fixture(scope="module", params=list(WINDOWS))
def window(request, lab_model):
    low, size = WINDOWS[request.param]
    ss = window_setup(lab_model, low, size)
    return request.param, ss, ReferenceGraph(ss.getSpaceInformation(), low, size, RESOLUTION)


def test_windows_have_valid_cells_joined_by_invalid_motions(window):
    _, _, graph = window
    assert 0.5 < graph.valid.mean() < 1.0
    assert not all(graph.motion.values())  # the batch motion check has something to reject


@pytest.mark.parametrize("planner_class", PLANNERS)
def test_planners_on_the_batch_graph_search_as_on_the_check_motion_graph(window, planner_class):
    name, ss, graph = window
    si = ss.getSpaceInformation()
    rng = np.random.default_rng(len(name))
    cells = [tuple(int(v) for v in c) for c in np.argwhere(graph.valid)]
    compared = 0
    for _ in range(6):
        start, goal = (cells[k] for k in rng.choice(len(cells), 2, replace=False))
        results = set()
        for order in (MOVES, MOVES[::-1]):
            rules = graph.rules(corner_cutting=planner_class is GridAStar, order=order)
            successors = (
                rules.jumps(start, goal) if planner_class is JumpAStar else rules.single_steps
            )
            results.add(astar(start, goal, successors))
        if len(results) > 1:
            continue  # the move order decides a tie: no count to compare
        expected = results.pop()
        a, b = (
            set_state(si.allocState(), graph.centres[start]),
            set_state(si.allocState(), graph.centres[goal]),
        )
        ss.clear()
        ss.setStartAndGoalStates(a, b)
        planner = planner_class(si, resolution=RESOLUTION)
        ss.setPlanner(planner)
        status = ss.solve(10.0).getStatus()
        assert (planner.stats.expanded, planner.stats.generated) == (
            expected.expanded,
            expected.generated,
        ), (start, goal)
        if expected.cost is None:
            assert status == ob.PlannerStatus.INFEASIBLE
        else:
            cost = RESOLUTION * (float(expected.cost.a) + math.sqrt(2) * float(expected.cost.b))
            assert ss.getSolutionPath().length() == pytest.approx(cost)
        compared += 1
    assert compared >= 3


# --- one segment count per move ---------------------------------------------------------

POST_ROW = 10  # the row of 5 cm cells the posts stand beside


def posts_world(path, robot_radius: float, resolution: float, columns) -> None:
    """A 2 m square floor (marked by corner blocks) with a 2 mm post beside each move from
    cell (i, POST_ROW) to (i + 1, POST_ROW), i in ``columns``: its face 10 um inside the
    robot's reach from the move's line, at the move's middle, so the robot touches it only
    within 3 mm of there."""
    y = (POST_ROW + 0.5) * resolution + robot_radius + 0.001 - 1e-5
    centres = [(0.01, 0.01), (1.99, 0.01), (0.01, 1.99), (1.99, 1.99)]
    sizes = [(0.02, 0.02)] * 4
    centres += [((i + 1) * resolution, y) for i in columns]
    sizes += [(0.002, 0.002)] * len(columns)
    boxes = [
        trimesh.creation.box((*size, 1.0), trimesh.transformations.translation_matrix((*c, 0.5)))
        for c, size in zip(centres, sizes, strict=True)
    ]
    trimesh.util.concatenate(boxes).export(path)


def test_a_grid_move_is_allowed_exactly_when_check_motion_allows_it(tmp_path, turtlebot):
    resolution = 0.05
    columns = range(4, 37, 4)
    posts_world(tmp_path / "posts.stl", turtlebot.radius, resolution, columns)
    checked, counts = {}, set()
    for i in columns:
        a = ((i + 0.5) * resolution, (POST_ROW + 0.5) * resolution)
        b = ((i + 1.5) * resolution, a[1])  # as the grid computes centres, to the last bit
        ss = make_setup(start=a, goal=b, world=tmp_path / "posts.stl")
        si = ss.getSpaceInformation()
        planner = GridAStar(si, resolution=resolution)
        ss.setPlanner(planner)
        assert ss.solve(5.0).getStatus() == ob.PlannerStatus.EXACT_SOLUTION
        direct = ss.getSolutionPath().length() == pytest.approx(resolution)
        counts.add(segment_count(si, a, b))
        checked[i] = (direct, bool(per_motion(si, np.array([a]), np.array([b]))[0]))
    assert counts == {5, 6}  # both counts occur along the row
    assert all(direct == allowed for direct, allowed in checked.values()), checked
