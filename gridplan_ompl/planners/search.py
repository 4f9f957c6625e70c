"""The one best-first search loop every grid planner runs, compiled with numba.

The search runs on a flattened grid (cell ``(i, j)`` is node ``i * ny + j``) with an
indexed binary heap ordered by least f, then least h, then most recently generated. It
owns the open list, the closed set, g-values, parents and the expansion budget; what a
planner changes is its *expansion rule*: given the node being expanded, which nodes it
offers, through which parent and at what cost. The loop's own rule, ``SINGLE_STEPS``, is
A*'s: every allowed single move. A planner with another rule defines it in its own file
as a numba ``cfunc`` of signature ``EXPANSION_RULE``, and the loop calls it through a
function pointer once per expansion, which keeps one compiled and cached loop for all
rules (the call costs about 20 ns, a sixth of an A* expansion: hence the built-in rule).

The search is resumable: each call expands at most ``budget`` nodes and keeps everything
in ``SearchState``'s arrays, so the Python side can poll OMPL's termination condition
between calls. The arrays are reused from one search to the next: after
``SearchState.reset``, the kernel's first call restores only the entries the last search
wrote (those of the nodes it generated, which it lists), not the whole grid.

The heap helpers are module functions inlined into the loop (``inline="always"``), not
closures: numba 0.68's closure inlining drops stores into arrays unpacked from a tuple
argument when nothing reads them afterwards.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import cached_property
from typing import Any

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

# The loop indexes its arrays through _u (as unsigned): numba wraps negative signed indices
# around, a compare and a select per access that cost a fifth of the search; its indices
# are never negative.
_u = np.uint64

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


# The expansion rule built into the loop: every allowed single move from the expanded
# node, at its cost (A*'s successors).
SINGLE_STEPS: ExpansionRule | None = None


class ExpansionRule(types.WrapperAddressProtocol):
    """An expansion rule: ``function`` as a numba cfunc of signature EXPANSION_RULE,
    compiled (or loaded from numba's cache) when the search first calls it, so that
    importing the planners compiles and loads nothing. Numba passes it to the search as
    it passes a cfunc (its wrapper address protocol); Python calls it as ``function``."""

    def __init__(self, function: Callable) -> None:
        self.function = function
        self.__doc__ = function.__doc__

    @cached_property
    def compiled(self) -> Any:
        return cached_cfunc(EXPANSION_RULE, self.function)

    def __wrapper_address__(self) -> int:
        return self.compiled.address

    def signature(self) -> Any:
        return EXPANSION_RULE

    def __call__(self, *arguments: Any) -> int:
        # Only under NUMBA_DISABLE_JIT (the mutation run), where the search runs as Python.
        return self.function(*arguments)


def expansion_rule(function: Callable) -> ExpansionRule:
    """``function`` as an expansion rule (see ExpansionRule)."""
    return ExpansionRule(function)


class SearchState:
    """Arrays of one search, kept between calls of the kernel and reused by later searches.

    ``heap_key[slot]`` is (f, h, -generation number) of the node in heap ``slot``;
    ``counters`` is indexed by HEAP_SIZE, GENERATIONS, EXPANDED and GENERATED. The heap
    arrays and the node lists are allocated untouched (zero pages), so only the part a
    search uses takes memory.
    """

    def __init__(self, node_count: int) -> None:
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


def _heuristic(node, ny, goal_i, goal_j, kind):
    di = abs(node // ny - goal_i)
    dj = abs(node % ny - goal_j)
    if kind == OCTILE:
        return max(di, dj) - min(di, dj) + math.sqrt(2.0) * min(di, dj)
    if kind == EUCLIDEAN:
        return math.sqrt(di * di + dj * dj)
    return (di + dj) / 2.0


_heuristic = numba.njit(inline="always")(_heuristic)


def _before(f, h, seq, key, slot):
    """Does key (f, h, seq) come before the key in heap ``slot``? f values within _F_TIE
    are equal (they are finite). Bitwise, not short-circuit: no branch to mispredict."""
    difference = f - key[_u(slot), _F]
    other_h = key[_u(slot), _H]
    later = (h < other_h) | ((h == other_h) & (seq < key[_u(slot), _SEQ]))
    return (difference < -_F_TIE) | ((difference <= _F_TIE) & later)


_before = numba.njit(inline="always")(_before)


def _put(heap_node, position, key, slot, node, f, h, seq):
    heap_node[_u(slot)] = node
    position[_u(node)] = slot
    key[_u(slot), _F], key[_u(slot), _H], key[_u(slot), _SEQ] = f, h, seq


_put = numba.njit(inline="always")(_put)


def _move(heap_node, position, key, slot, source):
    """Copy the node in heap slot ``source`` into ``slot``."""
    _put(
        heap_node, position, key, slot, heap_node[_u(source)],
        key[_u(source), _F], key[_u(source), _H], key[_u(source), _SEQ],
    )  # fmt: skip


_move = numba.njit(inline="always")(_move)


def _sift_up(heap_node, position, key, slot, node, f, h, seq):
    """Put ``node`` with key (f, h, seq) at ``slot`` or above it (hole sifting: one write
    per level)."""
    while slot > 0:
        up = (slot - 1) // 2
        if not _before(f, h, seq, key, up):
            break
        _move(heap_node, position, key, slot, up)
        slot = up
    _put(heap_node, position, key, slot, node, f, h, seq)


_sift_up = numba.njit(inline="always")(_sift_up)


def _sift_down(heap_node, position, key, size):
    """Put the node in heap slot ``size`` (just past the heap's end) at the root or below."""
    node = heap_node[_u(size)]
    f, h, seq = key[_u(size), _F], key[_u(size), _H], key[_u(size), _SEQ]
    slot = 0
    while True:
        child = 2 * slot + 1
        if child >= size:
            break
        right = child + 1
        if right < size:
            child += _before(
                key[_u(right), _F], key[_u(right), _H], key[_u(right), _SEQ], key, child
            )
        if _before(f, h, seq, key, child):
            break
        _move(heap_node, position, key, slot, child)
        slot = child
    _put(heap_node, position, key, slot, node, f, h, seq)


_sift_down = numba.njit(inline="always")(_sift_down)


def search_kernel(rule, move_ok, marks, offsets, costs, start, goal, ny, kind, budget, state):
    """Expand up to ``budget`` nodes with expansion rule ``rule`` (SINGLE_STEPS or a
    compiled rule); return RUNNING, FOUND or EXHAUSTED.

    ``kind`` is the heuristic (OCTILE, EUCLIDEAN or HALF_MANHATTAN, in cells to the goal);
    ``state`` is ``SearchState.arrays``. The counters live in locals while the loop runs,
    so that stores into the arrays do not make the compiler reload them.
    """
    g, parent, closed, position, heap_node, key, generated_nodes, expanded_order, counters = state
    goal_i, goal_j = goal // ny, goal % ny
    out_node = np.empty(MAX_OFFERS, dtype=np.int64)
    out_via = np.empty(MAX_OFFERS, dtype=np.int64)
    out_cost = np.empty(MAX_OFFERS)
    size, generations = counters[HEAP_SIZE], counters[GENERATIONS]
    expanded, generated = counters[EXPANDED], counters[GENERATED]
    if generations == 0:
        for k in range(generated):
            node = generated_nodes[k]
            g[_u(node)] = np.inf
            parent[_u(node)] = -1
            closed[_u(node)] = False
            position[_u(node)] = -1
        g[_u(start)] = 0.0
        parent[_u(start)] = start
        generated_nodes[0] = start
        h = _heuristic(start, ny, goal_i, goal_j, kind)
        _put(heap_node, position, key, 0, start, h, h, 0.0)
        size = generations = generated = 1
    outcome = RUNNING
    for _ in range(budget):
        if size == 0:
            outcome = EXHAUSTED
            break
        current = heap_node[0]
        size -= 1
        position[_u(current)] = -1
        if size > 0:
            _sift_down(heap_node, position, key, size)
        closed[_u(current)] = True
        expanded_order[_u(expanded)] = current
        expanded += 1
        if current == goal:
            outcome = FOUND
            break
        if rule is None:
            count = 0
            for d in range(8):
                if move_ok[d, _u(current)]:
                    out_node[_u(count)] = current + offsets[d]
                    out_via[_u(count)] = current
                    out_cost[_u(count)] = costs[d]
                    count += 1
        else:
            count = rule(
                current, goal, ny, g, parent, move_ok, marks, offsets, costs,
                out_node, out_via, out_cost,
            )  # fmt: skip
        for k in range(count):
            node, via = out_node[k], out_via[k]
            candidate = g[_u(via)] + out_cost[k]
            if closed[_u(node)] or candidate >= g[_u(node)] - _F_TIE:
                continue
            g[_u(node)] = candidate
            parent[_u(node)] = via
            slot = position[_u(node)]
            if slot < 0:
                slot = size
                size += 1
                generated_nodes[_u(generated)] = node
                generated += 1
                h = _heuristic(node, ny, goal_i, goal_j, kind)
            else:  # a lower g for a node in the heap: its h is there already
                h = key[_u(slot), _H]
            _sift_up(heap_node, position, key, slot, node, candidate + h, h, float(-generations))
            generations += 1
    counters[HEAP_SIZE], counters[GENERATIONS] = size, generations
    counters[EXPANDED], counters[GENERATED] = expanded, generated
    return outcome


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
