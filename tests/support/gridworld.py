"""Test helpers: OMPL problems on occupancy arrays (random ones for hypothesis, MovingAI
maps, posts that break single moves), and independent Dijkstra references."""

from __future__ import annotations

import itertools
import math

import numpy as np
from hypothesis import strategies as st
from ompl import base as ob
from ompl import geometric as og
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from gridplan_ompl.trajectory.geometry import clean_polyline

from .data import MOVINGAI

EXACT = ob.PlannerStatus.EXACT_SOLUTION
INFEASIBLE = ob.PlannerStatus.INFEASIBLE


class ArrayChecker(ob.StateValidityChecker):
    """A state is valid when it lies in a free unit cell, closed: a point on the border of
    cells is valid if any cell it touches is free, so a straight move between two free
    cells (diagonal ones included) is always a valid motion."""

    def __init__(self, si: ob.SpaceInformation, free: np.ndarray) -> None:
        super().__init__(si)
        self.free = free

    def isValid(self, state: ob.State) -> bool:
        nx, ny = self.free.shape
        return any(
            0 <= i < nx and 0 <= j < ny and bool(self.free[i, j])
            for i in _touched(state[0])
            for j in _touched(state[1])
        )


def _touched(v: float) -> tuple[int, ...]:
    cell = math.floor(v)
    return (cell, cell - 1) if v == cell else (cell,)


class PostsChecker(ArrayChecker):
    """ArrayChecker's free cells, less the discs of ``radius`` around ``posts`` ((K, 2)
    points). A post on a cell corner or edge leaves the cell centres valid but makes the
    motion between two of them invalid: a graph that is not the plain grid's. Answers
    in batches too (the batch_validity protocols), the same as one by one."""

    def __init__(self, si: ob.SpaceInformation, free: np.ndarray, posts, radius: float) -> None:
        super().__init__(si, free)
        self.posts = np.asarray(posts, dtype=float).reshape(-1, 2)
        self.radius = radius

    def isValid(self, state: ob.State) -> bool:
        return bool(self.are_valid(np.array([[state[0], state[1]]]))[0])

    def are_valid(self, points: np.ndarray) -> np.ndarray:
        x, y = points[:, 0], points[:, 1]
        i, j = np.floor(x).astype(int), np.floor(y).astype(int)
        on_i, on_j = x == i, y == j
        in_cell = (
            self._free_at(i, j)
            | (on_i & self._free_at(i - 1, j))
            | (on_j & self._free_at(i, j - 1))
            | (on_i & on_j & self._free_at(i - 1, j - 1))
        )
        gaps = np.linalg.norm(points[:, None, :] - self.posts[None, :, :], axis=2)
        return in_cell & (gaps > self.radius).all(axis=1)

    def interior_motions_valid(
        self, starts: np.ndarray, ends: np.ndarray, segments: int
    ) -> np.ndarray:
        fractions = np.arange(1, segments) / segments
        points = starts[:, None, :] + fractions[None, :, None] * (ends - starts)[:, None, :]
        return self.are_valid(points.reshape(-1, 2)).reshape(len(starts), -1).all(axis=1)

    def _free_at(self, i: np.ndarray, j: np.ndarray) -> np.ndarray:
        nx, ny = self.free.shape
        inside = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
        return inside & self.free[np.clip(i, 0, nx - 1), np.clip(j, 0, ny - 1)]


def parse_drawn_map(text: str) -> tuple[np.ndarray, tuple[int, int], tuple[int, int]]:
    """(free[x, y], start, goal) of a map drawn with y increasing upwards (# blocked, S the
    start, G the goal; the top line is the highest y)."""
    rows = [line.strip() for line in text.strip().splitlines()][::-1]
    free = np.array([[row[x] != "#" for row in rows] for x in range(len(rows[0]))])
    marks = {row[x]: (x, y) for y, row in enumerate(rows) for x in range(len(row))}
    return free, marks["S"], marks["G"]


def path_cells(planner) -> list[tuple[int, int]]:
    """The unit cells of a grid planner's last path (its waypoints are cell centres)."""
    return [(int(x), int(y)) for x, y in np.floor(planner.last_path).tolist()]


def assert_searched_as(planner, status, expanded: int, generated: int, cells) -> None:
    """The planner's last solve expanded and generated what a reference did, and ended
    with its path's cells (``cells``), or infeasible where it found none (None)."""
    assert (planner.stats.expanded, planner.stats.generated) == (expanded, generated)
    if cells is None:
        assert status == INFEASIBLE
    else:
        assert status == EXACT
        assert path_cells(planner) == cells


def array_setup(
    free: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    posts: np.ndarray | None = None,
    post_radius: float = 0.15,
) -> og.SimpleSetup:
    """SimpleSetup on [0, nx] x [0, ny] with the array checker (PostsChecker if ``posts``
    are given, with motions checked every 0.05 cells); start and goal at cell centres."""
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    for axis, n in enumerate(free.shape):
        bounds.setLow(axis, 0.0)
        bounds.setHigh(axis, float(n))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    if posts is None:
        ss.setStateValidityChecker(ArrayChecker(si, free))
    else:
        ss.setStateValidityChecker(PostsChecker(si, free, posts, post_radius))
        si.setStateValidityCheckingResolution(0.05 / space.getMaximumExtent())
    set_query(ss, start, goal)
    return ss


def set_query(ss: og.SimpleSetup, start: tuple[int, int], goal: tuple[int, int]) -> None:
    si = ss.getSpaceInformation()
    a, b = si.allocState(), si.allocState()
    a[0], a[1] = start[0] + 0.5, start[1] + 0.5
    b[0], b[1] = goal[0] + 0.5, goal[1] + 0.5
    ss.clear()
    ss.setStartAndGoalStates(a, b)


def inflate(free: np.ndarray, radius: float) -> np.ndarray:
    """Cells all of whose cells with centres within ``radius`` are free (outside blocked)."""
    nx, ny = free.shape
    out = np.zeros_like(free)
    reach = int(radius)
    for i in range(nx):
        for j in range(ny):
            ok = True
            for di in range(-reach, reach + 1):
                for dj in range(-reach, reach + 1):
                    if di * di + dj * dj <= radius * radius + 1e-9:
                        a, b = i + di, j + dj
                        if not (0 <= a < nx and 0 <= b < ny and free[a, b]):
                            ok = False
            out[i, j] = ok
    return out


def dijkstra_length(
    free: np.ndarray, start: tuple[int, int], goal: tuple[int, int], corner_cutting: bool
) -> float:
    """Shortest 8-connected path length (costs 1 and sqrt(2)) between two cells."""
    nx, ny = free.shape
    rows, cols, weights = [], [], []
    for i in range(nx):
        for j in range(ny):
            if not free[i, j]:
                continue
            for di, dj in [(1, 0), (0, 1), (1, 1), (1, -1)]:
                a, b = i + di, j + dj
                if not (0 <= a < nx and 0 <= b < ny and free[a, b]):
                    continue
                diagonal = di != 0 and dj != 0
                if diagonal and not corner_cutting and not (free[i + di, j] and free[i, j + dj]):
                    continue
                rows.append(i * ny + j)
                cols.append(a * ny + b)
                weights.append(math.sqrt(2.0) if diagonal else 1.0)
    graph = coo_matrix((weights, (rows, cols)), shape=(nx * ny, nx * ny)).tocsr()
    distances = dijkstra(graph, directed=False, indices=start[0] * ny + start[1])
    return float(distances[goal[0] * ny + goal[1]])


def read_movingai_map(path) -> np.ndarray:
    """free[x, y] of a MovingAI .map file (x column, y row)."""
    lines = path.read_text().splitlines()
    height = int(lines[1].split()[1])
    width = int(lines[2].split()[1])
    rows = [line.rstrip("\r") for line in lines[4 : 4 + height]]
    return np.array([[rows[y][x] in ".GS" for y in range(height)] for x in range(width)])


def graph_dijkstra_length(
    move_ok: np.ndarray, start: tuple[int, int], goal: tuple[int, int]
) -> float:
    """Shortest path length between two cells over a planner's own allowed moves
    ((8, nx, ny) bool; move d goes by DIRECTIONS[d] at its length), by scipy's Dijkstra."""
    from gridplan_ompl.grid.directions import DIRECTIONS

    _, nx, ny = move_ok.shape
    sources, targets, weights = [], [], []
    for d, (di, dj) in enumerate(DIRECTIONS.tolist()):
        i, j = np.nonzero(move_ok[d])
        sources.append(i * ny + j)
        targets.append((i + di) * ny + (j + dj))
        weights.append(np.full(len(i), math.hypot(di, dj)))
    graph = coo_matrix(
        (np.concatenate(weights), (np.concatenate(sources), np.concatenate(targets))),
        shape=(nx * ny, nx * ny),
    ).tocsr()
    distances = dijkstra(graph, directed=True, indices=start[0] * ny + start[1])
    return float(distances[goal[0] * ny + goal[1]])


@st.composite
def occupancy_problems(draw, max_size: int = 128, max_blocked: float = 0.4):
    nx = draw(st.integers(2, max_size))
    ny = draw(st.integers(2, max_size))
    blocked = draw(st.floats(0.0, max_blocked))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    free = rng.random((nx, ny)) >= blocked
    cells = np.argwhere(free)
    if len(cells) < 2:
        free[0, 0] = free[nx - 1, ny - 1] = True
        cells = np.argwhere(free)
    start, goal = (
        tuple(int(v) for v in cells[k]) for k in rng.choice(len(cells), 2, replace=False)
    )
    return free, start, goal


def solve(ss, planner):
    ss.setPlanner(planner)
    status = ss.solve(30.0).getStatus()
    length = ss.getSolutionPath().length() if status == EXACT else math.inf
    return status, length


def movingai_queries(name: str):
    """(start, goal, optimal length, tolerance) of each scenario line of a shipped map."""
    for line in (MOVINGAI / f"{name}.map.scen").read_text().splitlines()[1:]:
        fields = line.split("\t")
        if len(fields) == 9:
            sx, sy, gx, gy = (int(v) for v in fields[4:8])
            decimals = len(fields[8].partition(".")[2])
            # The files print six significant digits: 1e-4, or half the last digit printed.
            tolerance = max(1e-4, 0.5 * 10.0**-decimals + 1e-9)
            yield (sx, sy), (gx, gy), float(fields[8]), tolerance


def dense(points: np.ndarray, step: float) -> np.ndarray:
    """Points along each segment of a polyline at most ``step`` apart, ends included."""
    samples = [points[:1]]
    for a, b in itertools.pairwise(points):
        n = max(1, math.ceil(np.linalg.norm(b - a) / step))
        samples.append(a + np.outer(np.arange(1, n + 1) / n, b - a))
    return np.concatenate(samples)


def turns(points: np.ndarray) -> int:
    """The corners of a polyline: its points where the heading changes (as the trajectory
    stage sees them)."""
    return max(0, len(clean_polyline(points)) - 2)
