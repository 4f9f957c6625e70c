"""Helpers for the planner tests: random free arrays, and search graphs (the one a planner
built, made ready everywhere, or one made from an array of allowed moves)."""

from __future__ import annotations

import numpy as np

from gridplan_ompl.grid.directions import MOVE_COSTS, node_offsets
from gridplan_ompl.planners import search


def random_free(seed: int, shape=(14, 11), blocked=0.25) -> np.ndarray:
    return np.random.default_rng(seed).random(shape) >= blocked


def whole_graph(ss, planner):
    """The planner's graph after its last solve, made ready everywhere (a checker without
    batch queries has it made ready only where the search went)."""
    graph = planner.search_graph()
    assert graph.make_all_ready(ss.getSpaceInformation())
    return graph


def graph_of(move_ok: np.ndarray) -> search.Graph:
    """A search graph record of (8, nx, ny) allowed moves, every node ready."""
    _, nx, ny = move_ok.shape
    bits = move_ok.reshape(8, -1).astype(np.uint8) << np.arange(8, dtype=np.uint8)[:, None]
    return search.Graph(
        moves=np.bitwise_or.reduce(bits, axis=0).astype(np.uint8),
        marks=np.zeros(nx * ny, dtype=np.uint8),
        ready=np.ones(nx * ny, dtype=np.bool_),
        offsets=node_offsets(ny),
        costs=MOVE_COSTS,
        ny=ny,
    )
