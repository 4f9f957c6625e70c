"""The one best-first search loop every grid planner runs, compiled with numba.

The search runs on a flattened grid (cell ``(i, j)`` is node ``i * ny + j``) with an
indexed binary heap ordered by least f, then least h, then most recently generated. It
owns the open list, the closed set, g-values, parents and the expansion budget; what a
planner changes is its *expansion rule*: given the node being expanded, which nodes it
offers, through which parent and at what cost. Each planner defines its rule in its own
file as a numba ``cfunc`` of signature ``EXPANSION_RULE``, and the loop calls it through
a function pointer once per expansion (a few nanoseconds), which keeps one compiled and
cached loop for all planners.

The search is resumable: each call expands at most ``budget`` nodes and keeps everything
in ``SearchState``'s arrays, so the Python side can poll OMPL's termination condition
between calls. The arrays are reused from one search to the next: after
``SearchState.reset``, the kernel's first call restores only the entries the last search
wrote (those of the nodes it generated, which it lists), not the whole grid.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import types

from ..compilation import cached_cfunc

OCTILE = 0
EUCLIDEAN = 1
HALF_MANHATTAN = 2

RUNNING = 0
FOUND = 1
EXHAUSTED = 2

# Slots of SearchState.counters.
HEAP_SIZE = 0
GENERATIONS = 1  # pushes and decrease-keys so far: the tie-break's "most recent"
EXPANDED = 2
GENERATED = 3  # distinct nodes pushed so far, listed in SearchState.generated_nodes

# Most offers one expansion may make: two per direction.
MAX_OFFERS = 16

_F_TIE = 1e-9  # f values closer than this are equal: they are sums of 1, sqrt(2) and so on

# Columns of SearchState.heap_key.
_F, _H, _SEQ = 0, 1, 2

# rule(current, goal, ny, g, parent, move_ok, marks, offsets, costs, out_node, out_via, out_cost)
# writes up to MAX_OFFERS offers and returns how many: node ``out_node[k]`` reached from
# ``out_via[k]`` (an expanded node, usually ``current``) at cost ``out_cost[k]`` in cells.
# Nodes are ``i * ny + j``. ``marks`` is the planner's own per-node array (JumpAStar's key
# cells), ``move_ok[d, n]`` says the single move ``d`` (node offset ``offsets[d]``, cost
# ``costs[d]``) from ``n`` is allowed. ``g`` and ``parent`` are the search's own arrays,
# to read (any-angle rules look at the parent) or, for the node being expanded, to correct.
EXPANSION_RULE = types.int64(
    types.int64,
    types.int64,
    types.int64,
    types.float64[::1],
    types.int64[::1],
    types.boolean[:, ::1],
    types.boolean[::1],
    types.int64[::1],
    types.float64[::1],
    types.int64[::1],
    types.int64[::1],
    types.float64[::1],
)


def expansion_rule(function):
    """Compile ``function`` as an expansion rule (a cached numba cfunc)."""
    return cached_cfunc(EXPANSION_RULE, function)


class SearchState:
    """Arrays of one search, kept between calls of the kernel and reused by later searches.

    ``heap_key[slot]`` is (f, h, -generation number) of the node in heap ``slot``;
    ``counters`` is indexed by HEAP_SIZE, GENERATIONS, EXPANDED and GENERATED. The heap
    arrays and the node lists are allocated untouched (zero pages), so only the part a
    search uses takes memory.
    """

    def __init__(self, node_count: int) -> None:
        self.node_count = node_count
        self.g = np.full(node_count, np.inf)
        self.parent = np.full(node_count, -1, dtype=np.int64)
        self.closed = np.zeros(node_count, dtype=np.bool_)
        self.position = np.full(node_count, -1, dtype=np.int32)  # heap slot, or -1
        self.heap_node = np.zeros(node_count, dtype=np.int32)
        self.heap_key = np.zeros((node_count, 3))
        self.generated_nodes = np.zeros(node_count, dtype=np.int32)
        self.expanded_order = np.zeros(node_count, dtype=np.int32)
        self.counters = np.zeros(4, dtype=np.int64)

    @property
    def arrays(self) -> tuple:
        return (
            self.g, self.parent, self.closed, self.position,
            self.heap_node, self.heap_key, self.generated_nodes, self.expanded_order,
            self.counters,
        )  # fmt: skip

    @property
    def expanded(self) -> int:
        return int(self.counters[EXPANDED])

    @property
    def generated(self) -> int:
        # Before its first kernel call, a reset search still lists the last one's nodes.
        return int(self.counters[GENERATED]) if self.counters[GENERATIONS] else 0

    def expanded_nodes(self) -> np.ndarray:
        """The nodes the search expanded, in the order it expanded them (a copy)."""
        return self.expanded_order[: self.expanded].astype(np.int64)

    def reset(self) -> None:
        """Make the arrays those of a search that has not started: the kernel's next call
        first undoes what the last search wrote (the entries of the nodes it generated)."""
        self.counters[HEAP_SIZE] = self.counters[GENERATIONS] = self.counters[EXPANDED] = 0


def search_kernel(rule, move_ok, marks, offsets, costs, start, goal, ny, kind, budget, state):
    """Expand up to ``budget`` nodes with expansion rule ``rule``; return RUNNING, FOUND or
    EXHAUSTED.

    ``kind`` is the heuristic (OCTILE, EUCLIDEAN or HALF_MANHATTAN, in cells to the goal);
    ``state`` is ``SearchState.arrays``. The heap helpers are closures so that numba
    inlines them: as separate functions taking the arrays they cost five times the search.
    """
    g, parent, closed, position, heap_node, key, generated_nodes, expanded_order, counters = state
    goal_i, goal_j = goal // ny, goal % ny
    out_node = np.empty(MAX_OFFERS, dtype=np.int64)
    out_via = np.empty(MAX_OFFERS, dtype=np.int64)
    out_cost = np.empty(MAX_OFFERS)

    def heuristic(node):
        di = abs(node // ny - goal_i)
        dj = abs(node % ny - goal_j)
        if kind == OCTILE:
            return max(di, dj) - min(di, dj) + math.sqrt(2.0) * min(di, dj)
        if kind == EUCLIDEAN:
            return math.sqrt(di * di + dj * dj)
        return (di + dj) / 2.0

    def before(f, h, seq, b):
        """Does key (f, h, seq) come before the key in heap slot ``b``?"""
        difference = f - key[b, _F]
        if difference < -_F_TIE:
            return True
        if difference > _F_TIE:
            return False
        if h != key[b, _H]:
            return h < key[b, _H]
        return seq < key[b, _SEQ]

    def child_before(a, b):
        return before(key[a, _F], key[a, _H], key[a, _SEQ], b)

    def put(slot, node, f, h, seq):
        heap_node[slot] = node
        position[node] = slot
        key[slot, _F], key[slot, _H], key[slot, _SEQ] = f, h, seq

    def place(slot, source):
        """Copy the node in heap slot ``source`` into ``slot``."""
        put(slot, heap_node[source], key[source, _F], key[source, _H], key[source, _SEQ])

    def sift_up(slot):
        """Move the node in ``slot`` up to its place (hole sifting: one write per level)."""
        node = heap_node[slot]
        f, h, seq = key[slot, _F], key[slot, _H], key[slot, _SEQ]
        while slot > 0:
            up = (slot - 1) // 2
            if not before(f, h, seq, up):
                break
            place(slot, up)
            slot = up
        put(slot, node, f, h, seq)

    def sift_down(slot):
        node = heap_node[slot]
        f, h, seq = key[slot, _F], key[slot, _H], key[slot, _SEQ]
        size = counters[HEAP_SIZE]
        while True:
            child = 2 * slot + 1
            if child >= size:
                break
            if child + 1 < size and child_before(child + 1, child):
                child += 1
            if before(f, h, seq, child):
                break
            place(slot, child)
            slot = child
        put(slot, node, f, h, seq)

    def offer(node, via, cost):
        """Push ``node`` or lower its g, reached from ``via`` at extra ``cost``."""
        candidate = g[via] + cost
        if closed[node] or candidate >= g[node] - _F_TIE:
            return
        g[node] = candidate
        parent[node] = via
        slot = position[node]
        if slot < 0:
            slot = counters[HEAP_SIZE]
            counters[HEAP_SIZE] += 1
            generated_nodes[counters[GENERATED]] = node
            counters[GENERATED] += 1
            heap_node[slot] = node
            position[node] = slot
            h = heuristic(node)
        else:  # a lower g for a node in the heap: its h is there already
            h = key[slot, _H]
        key[slot, _F] = candidate + h
        key[slot, _H] = h
        key[slot, _SEQ] = -counters[GENERATIONS]
        counters[GENERATIONS] += 1
        sift_up(slot)

    def pop():
        top = heap_node[0]
        counters[HEAP_SIZE] -= 1
        position[top] = -1
        if counters[HEAP_SIZE] > 0:
            place(0, counters[HEAP_SIZE])
            sift_down(0)
        closed[top] = True
        expanded_order[counters[EXPANDED]] = top
        counters[EXPANDED] += 1
        return top

    if counters[GENERATIONS] == 0:
        for k in range(counters[GENERATED]):
            node = generated_nodes[k]
            g[node] = np.inf
            parent[node] = -1
            closed[node] = False
            position[node] = -1
        g[start] = 0.0
        parent[start] = start
        heap_node[0] = start
        position[start] = 0
        generated_nodes[0] = start
        key[0, _F] = key[0, _H] = heuristic(start)
        key[0, _SEQ] = 0.0
        counters[HEAP_SIZE] = counters[GENERATIONS] = counters[GENERATED] = 1
    for _ in range(budget):
        if counters[HEAP_SIZE] == 0:
            return EXHAUSTED
        current = pop()
        if current == goal:
            return FOUND
        count = rule(
            current, goal, ny, g, parent, move_ok, marks, offsets, costs,
            out_node, out_via, out_cost,
        )  # fmt: skip
        for k in range(count):
            offer(out_node[k], out_via[k], out_cost[k])
    return RUNNING


# Compiled by a call, not a decorator, so that mutmut mutates it (see compilation.py).
search_kernel = numba.njit(cache=True)(search_kernel)


def trace_path(parent, goal):
    """Nodes from the start (its own parent) to ``goal``, following ``parent``."""
    length = 1
    node = goal
    while parent[node] != node:
        node = parent[node]
        length += 1
    nodes = np.empty(length, dtype=np.int64)
    node = goal
    for k in range(length - 1, -1, -1):
        nodes[k] = node
        node = parent[node]
    return nodes


trace_path = numba.njit(cache=True)(trace_path)
