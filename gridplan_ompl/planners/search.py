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

What the loop reads comes in three records: the planner's ``Graph`` (allowed moves as
one bit per direction, the planner's marks, which nodes are ready), the ``Query`` (start,
goal, heuristic) and the ``SearchArrays`` of one search.

The graph may be built as the search goes (a validity checker without batch queries
is asked only about the cells the search reaches): a node whose moves and marks are not
known yet is not *ready*. The loop looks at the best open node before it takes it; when
that node, or a node the rule must read, is not ready, the call returns ``NEEDS`` with
the node in ``counters[NEEDED]``, having changed nothing, and the caller makes it ready
and calls again. Rules therefore read only ready nodes and may be run again on the same
node.

The search is resumable: each call expands at most ``budget`` nodes and keeps everything
in the arrays, so the Python side can poll OMPL's termination condition between calls.
A node's g, parent and heap slot mean something only once it is ``seen`` (generated):
the arrays are allocated untouched, so a search on a grid of millions of cells pays, in
time and in memory, only for the nodes it reaches. They are reused from one search to
the next: after ``SearchState.reset``, the kernel's first call clears only the marks of
the nodes the last search generated (which it lists), not the whole grid.

The heap helpers are module functions inlined into the loop (``inline="always"``), not
closures: numba 0.68's closure inlining drops stores into arrays unpacked from a tuple
argument when nothing reads them afterwards.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import cached_property
from typing import Any, NamedTuple

import numba
import numpy as np
from numba import types

from ..compilation import cached_cfunc

OCTILE = 0
EUCLIDEAN = 1
HALF_MANHATTAN = 2
ZERO = 3

RUNNING = 0
FOUND = 1
EXHAUSTED = 2
NEEDS = 3

# Slots of SearchArrays.counters.
HEAP_SIZE = 0
GENERATIONS = 1  # pushes and decrease-keys so far: the tie-break's "most recent"
EXPANDED = 2
GENERATED = 3  # distinct nodes pushed so far, listed in SearchArrays.generated_nodes
NEEDED = 4  # the node a NEEDS outcome asks for

# Most offers one expansion may make: two per direction.
MAX_OFFERS = 16

_F_TIE = 1e-9  # f values closer than this are equal: they are sums of 1, sqrt(2) and so on

# Columns of SearchArrays.heap_key.
_F, _H, _SEQ = 0, 1, 2

# The loop indexes its arrays through _u (as unsigned): numba wraps negative signed indices
# around, a compare and a select per access that cost a fifth of the search; its indices
# are never negative.
_u = np.uint64


class Graph(NamedTuple):
    """What the loop and the expansion rules read of a planner's graph, per node."""

    moves: np.ndarray  # uint8: bit d set where move d (grid.directions) is allowed
    marks: np.ndarray  # uint8: the planner's own marks (JumpAStar's frontier, ...)
    ready: np.ndarray  # bool: moves and marks of the node are final
    offsets: np.ndarray  # int64 (8,): node offset of each move
    costs: np.ndarray  # float64 (8,): length of each move in cells
    ny: int


_NO_NODES = np.zeros(0, dtype=np.int64)
_NO_CELLS = np.zeros(0, dtype=np.uint8)
_NO_COSTS = np.zeros(0)


class Query(NamedTuple):
    """What one search looks for and how it weighs it. A node is a goal where it is
    ``goal`` or marked in ``goal_cells`` (empty: ``goal`` alone). The heuristic is the
    distance (``heuristic``: OCTILE, EUCLIDEAN, HALF_MANHATTAN, or ZERO for none) to the
    nearest of ``goal`` and ``goals``, less ``reach``, times ``scale``: the heuristic
    weight times the least cost factor of a cell, so that it stays admissible on a
    weighted graph. A move costs its length in cells, times the mean ``cell_cost`` of its
    two ends where that is given (empty: 1 everywhere)."""

    start: int
    goal: int
    heuristic: int
    goals: np.ndarray = _NO_NODES
    reach: float = 0.0
    scale: float = 1.0
    goal_cells: np.ndarray = _NO_CELLS
    cell_cost: np.ndarray = _NO_COSTS


class SearchArrays(NamedTuple):
    """The arrays of one search: ``g``, ``parent`` and ``position`` (heap slot, -1 once
    expanded) are a node's only where ``seen`` is set; ``heap_key[slot]`` is (f, h,
    -generation number) of the node in heap ``slot``; ``counters`` is indexed by
    HEAP_SIZE ... NEEDED."""

    g: np.ndarray
    parent: np.ndarray
    closed: np.ndarray
    seen: np.ndarray
    position: np.ndarray
    heap_node: np.ndarray
    heap_key: np.ndarray
    generated_nodes: np.ndarray
    expanded_order: np.ndarray
    counters: np.ndarray


class Offers(NamedTuple):
    """Where a rule writes its offers: node ``node[k]`` reached from ``via[k]`` (an
    expanded node, usually the current one) at cost ``cost[k]`` in cells."""

    node: np.ndarray
    via: np.ndarray
    cost: np.ndarray


def _record_type(record: tuple) -> Any:
    return numba.typeof(record)


_SAMPLE_GRAPH = Graph(
    np.zeros(1, np.uint8), np.zeros(1, np.uint8), np.zeros(1, np.bool_),
    np.zeros(8, np.int64), np.zeros(8), 1,
)  # fmt: skip
_SAMPLE_SEARCH = SearchArrays(
    np.zeros(1), np.zeros(1, np.int64), np.zeros(1, np.bool_), np.zeros(1, np.bool_),
    np.zeros(1, np.int32),
    np.zeros(1, np.int32), np.zeros((1, 3)), np.zeros(1, np.int32), np.zeros(1, np.int32),
    np.zeros(5, np.int64),
)  # fmt: skip
_SAMPLE_OFFERS = Offers(np.zeros(1, np.int64), np.zeros(1, np.int64), np.zeros(1))

# rule(current, graph, query, state, offers) writes up to MAX_OFFERS offers into
# ``offers`` and returns how many, or -(m + 1) when it must read node m, which is not
# ready. ``state`` is the SearchArrays: ``state.g`` and ``state.parent`` may be read
# (any-angle rules look at the parent) or, for the node being expanded, corrected, but
# only for nodes seen; ``state.closed`` says which nodes were expanded (``current`` is
# not closed yet while the rule runs). A rule that returns -(m + 1) runs again on the
# same node once m is ready, so what it corrected before must stay correct.
EXPANSION_RULE = types.int64(
    types.int64,
    _record_type(_SAMPLE_GRAPH),
    _record_type(Query(0, 0, 0)),
    _record_type(_SAMPLE_SEARCH),
    _record_type(_SAMPLE_OFFERS),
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
        """The numba signature numba reads off the rule (EXPANSION_RULE)."""
        return EXPANSION_RULE

    def __call__(self, *arguments: Any) -> int:
        # Only under NUMBA_DISABLE_JIT, where the search runs as Python.
        return self.function(*arguments)


def expansion_rule(function: Callable) -> ExpansionRule:
    """``function`` as an expansion rule (see ExpansionRule)."""
    return ExpansionRule(function)


class SearchState:
    """The arrays of one search (``arrays``), kept between calls of the kernel and reused
    by later searches. They are allocated untouched (zero pages, or not even those), so
    only the part a search uses takes memory."""

    def __init__(self, node_count: int) -> None:
        self.arrays = SearchArrays(
            g=np.empty(node_count),
            parent=np.empty(node_count, dtype=np.int64),
            closed=np.zeros(node_count, dtype=np.bool_),
            seen=np.zeros(node_count, dtype=np.bool_),
            position=np.empty(node_count, dtype=np.int32),
            heap_node=np.zeros(node_count, dtype=np.int32),
            heap_key=np.zeros((node_count, 3)),
            generated_nodes=np.zeros(node_count, dtype=np.int32),
            expanded_order=np.zeros(node_count, dtype=np.int32),
            counters=np.zeros(5, dtype=np.int64),
        )

    @property
    def g(self) -> np.ndarray:
        """Each node's g (inf where not seen), a copy."""
        return np.where(self.arrays.seen, self.arrays.g, np.inf)

    @property
    def parent(self) -> np.ndarray:
        """Each node's parent (-1 where not seen), a copy."""
        return np.where(self.arrays.seen, self.arrays.parent, -1)

    @property
    def closed(self) -> np.ndarray:
        """Per node, whether the search has expanded (closed) it."""
        return self.arrays.closed

    @property
    def counters(self) -> np.ndarray:
        """The search's counters (expanded, generated, ...), indexed by the module's constants."""
        return self.arrays.counters

    @property
    def expanded(self) -> int:
        """Nodes expanded so far by this search."""
        return int(self.counters[EXPANDED])

    @property
    def generated(self) -> int:
        """Nodes generated so far by this search (0 before its first kernel call)."""
        # Before its first kernel call, a reset search still lists the last one's nodes.
        return int(self.counters[GENERATED]) if self.counters[GENERATIONS] else 0

    @property
    def needed(self) -> int:
        """The node the last NEEDS outcome asked for."""
        return int(self.counters[NEEDED])

    def expanded_nodes(self) -> np.ndarray:
        """The nodes the search expanded, in the order it expanded them (a copy)."""
        return self.arrays.expanded_order[: self.expanded].astype(np.int64)

    def reset(self) -> None:
        """Make the arrays those of a search that has not started: the kernel's next call
        first undoes what the last search wrote (the entries of the nodes it generated)."""
        self.counters[HEAP_SIZE] = self.counters[GENERATIONS] = self.counters[EXPANDED] = 0


@numba.njit(inline="always")
def _distance(node, ny, goal, kind):
    di = abs(node // ny - goal // ny)
    dj = abs(node % ny - goal % ny)
    if kind == OCTILE:
        return max(di, dj) - min(di, dj) + math.sqrt(2.0) * min(di, dj)
    if kind == EUCLIDEAN:
        return math.sqrt(di * di + dj * dj)
    return (di + dj) / 2.0


@numba.njit(inline="always")
def _heuristic(node, ny, query):
    """The query's heuristic at ``node`` (see Query)."""
    if query.heuristic == ZERO:
        return 0.0
    nearest = _distance(node, ny, query.goal, query.heuristic)
    for other in query.goals:
        nearest = min(nearest, _distance(node, ny, other, query.heuristic))
    return max(0.0, nearest - query.reach) * query.scale


@numba.njit(inline="always")
def is_goal(node, query):
    """Does reaching ``node`` end the search?"""
    return node == query.goal or (len(query.goal_cells) > 0 and query.goal_cells[node] != 0)


@numba.njit(inline="always")
def move_cost(a, b, length, query):
    """The cost of the move from node a to node b, ``length`` cells long."""
    cell_cost = query.cell_cost
    if len(cell_cost) == 0:
        return length
    return length * 0.5 * (cell_cost[a] + cell_cost[b])


@numba.njit(inline="always")
def _before(f, h, seq, key, slot):
    """Does key (f, h, seq) come before the key in heap ``slot``? f values within _F_TIE
    are equal (they are finite). Bitwise, not short-circuit: no branch to mispredict."""
    difference = f - key[_u(slot), _F]
    other_h = key[_u(slot), _H]
    later = (h < other_h) | ((h == other_h) & (seq < key[_u(slot), _SEQ]))
    return (difference < -_F_TIE) | ((difference <= _F_TIE) & later)


@numba.njit(inline="always")
def _put(heap_node, position, key, slot, node, f, h, seq):
    heap_node[_u(slot)] = node
    position[_u(node)] = slot
    key[_u(slot), _F], key[_u(slot), _H], key[_u(slot), _SEQ] = f, h, seq


@numba.njit(inline="always")
def _move(heap_node, position, key, slot, source):
    """Copy the node in heap slot ``source`` into ``slot``."""
    _put(
        heap_node, position, key, slot, heap_node[_u(source)],
        key[_u(source), _F], key[_u(source), _H], key[_u(source), _SEQ],
    )  # fmt: skip


@numba.njit(inline="always")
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


@numba.njit(inline="always")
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


@numba.njit(cache=True)
def search_kernel(rule, graph, query, search, budget):
    """Expand up to ``budget`` nodes with expansion rule ``rule`` (SINGLE_STEPS or a
    compiled rule); return RUNNING, FOUND, EXHAUSTED or NEEDS.

    The counters live in locals while the loop runs, so that stores into the arrays do
    not make the compiler reload them.
    """
    g, parent, closed, seen, position = (
        search.g, search.parent, search.closed, search.seen, search.position
    )  # fmt: skip
    heap_node, key, generated_nodes, expanded_order, counters = (
        search.heap_node, search.heap_key, search.generated_nodes, search.expanded_order,
        search.counters,
    )  # fmt: skip
    moves, ready, offsets, costs, ny = (
        graph.moves, graph.ready, graph.offsets, graph.costs, graph.ny
    )  # fmt: skip
    start = query.start
    offers = Offers(
        np.empty(MAX_OFFERS, dtype=np.int64),
        np.empty(MAX_OFFERS, dtype=np.int64),
        np.empty(MAX_OFFERS),
    )
    out_node, out_via, out_cost = offers
    size, generations = counters[HEAP_SIZE], counters[GENERATIONS]
    expanded, generated = counters[EXPANDED], counters[GENERATED]
    if generations == 0:
        for k in range(generated):
            node = generated_nodes[k]
            seen[_u(node)] = False
            closed[_u(node)] = False
        seen[_u(start)] = True
        g[_u(start)] = 0.0
        parent[_u(start)] = start
        generated_nodes[0] = start
        h = _heuristic(start, ny, query)
        _put(heap_node, position, key, 0, start, h, h, 0.0)
        size = generations = generated = 1
    outcome = RUNNING
    for _ in range(budget):
        if size == 0:
            outcome = EXHAUSTED
            break
        current = heap_node[0]
        if not ready[_u(current)]:
            counters[NEEDED] = current
            outcome = NEEDS
            break
        count = 0
        reached = is_goal(current, query)
        if not reached:
            if rule is None:
                allowed = moves[_u(current)]
                for d in range(8):
                    if (allowed >> d) & 1:
                        node = current + offsets[d]
                        out_node[_u(count)] = node
                        out_via[_u(count)] = current
                        out_cost[_u(count)] = move_cost(current, node, costs[d], query)
                        count += 1
            else:
                count = rule(current, graph, query, search, offers)
                if count < 0:
                    counters[NEEDED] = -count - 1
                    outcome = NEEDS
                    break
        size -= 1
        position[_u(current)] = -1
        if size > 0:
            _sift_down(heap_node, position, key, size)
        closed[_u(current)] = True
        expanded_order[_u(expanded)] = current
        expanded += 1
        if reached:
            outcome = FOUND
            break
        for k in range(count):
            node, via = out_node[k], out_via[k]
            candidate = g[_u(via)] + out_cost[k]
            known = seen[_u(node)]
            if closed[_u(node)] or (known and candidate >= g[_u(node)] - _F_TIE):
                continue
            g[_u(node)] = candidate
            parent[_u(node)] = via
            if not known:
                seen[_u(node)] = True
                slot = size
                size += 1
                generated_nodes[_u(generated)] = node
                generated += 1
                h = _heuristic(node, ny, query)
            else:  # a lower g for a node in the heap: its h is there already
                slot = position[_u(node)]
                h = key[_u(slot), _H]
            _sift_up(heap_node, position, key, slot, node, candidate + h, h, float(-generations))
            generations += 1
    counters[HEAP_SIZE], counters[GENERATIONS] = size, generations
    counters[EXPANDED], counters[GENERATED] = expanded, generated
    return outcome


_ENTRY_POINTS: dict[bool, Callable[..., int]] = {}


def run_search(
    rule: ExpansionRule | None, graph: Graph, query: Query, search: SearchArrays, budget: int
) -> int:
    """``search_kernel(rule, graph, query, search, budget)``, through the compiled code's
    entry point once there is one: numba's dispatch on the argument types costs some 5 us
    a call, which a lazily built graph pays at every tile it makes ready."""
    single_steps = rule is None
    entry = _ENTRY_POINTS.get(single_steps)
    if entry is not None:
        return entry(rule, graph, query, search, budget)
    outcome = search_kernel(rule, graph, query, search, budget)
    for argument_types, compiled in search_kernel.overloads.items():
        if (argument_types[0] == types.none) == single_steps:
            # numba's CompileResult has its entry point, which its type stubs omit.
            _ENTRY_POINTS[single_steps] = compiled.entry_point  # type: ignore[attr-defined]
    return outcome


@numba.njit(cache=True)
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
