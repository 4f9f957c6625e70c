"""Independent Theta* and Lazy Theta*, line of sight and segment repair, from ThetaStar's
docstrings, in plain Python: the reference for exact counts and paths.

The search is the planners' documented one (closed list; a node's g lowered, and the node
regenerated, only by a route cheaper by more than 1e-9; the goal counted as expanded when
it is popped; the open list ordered by least f, f values within 1e-9 equal, then least h,
then most recently generated), with the Euclidean heuristic. Segment lengths are
Euclidean, so the costs are floats; the 1e-9 tolerance is what makes equal sums equal.
The open list is a list scanned for its first node, so no heap can hide an ordering bug.
Moves are tried in grid.directions' order, which decides between equally cheap offers.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction

from .astar import MOVES, Cell, MoveRules

TIE = 1e-9


def sight_line(a: Cell, b: Cell) -> list[tuple[Cell, Cell]]:
    """The steps (cell, move) of the walk from cell a to cell b along the segment between
    their centres: one per cell border the segment crosses, in order along it, and one
    diagonal step where it crosses a border of each axis at once (a cell corner). The
    borders are at the exact fractions (k + 1/2) / n of the way."""
    di, dj = b[0] - a[0], b[1] - a[1]
    si, sj = (di > 0) - (di < 0), (dj > 0) - (dj < 0)
    crossings: dict[Fraction, set[int]] = {}
    for axis, n in ((0, abs(di)), (1, abs(dj))):
        for k in range(n):
            crossings.setdefault(Fraction(2 * k + 1, 2 * n), set()).add(axis)
    steps, cell = [], a
    for fraction in sorted(crossings):
        axes = crossings[fraction]
        move = (si if 0 in axes else 0, sj if 1 in axes else 0)
        steps.append((cell, move))
        cell = (cell[0] + move[0], cell[1] + move[1])
    assert cell == b
    return steps


def sight_line_cells(a: Cell, b: Cell) -> list[Cell]:
    return [a] + [(c[0] + m[0], c[1] + m[1]) for c, m in sight_line(a, b)]


def sees(rules: MoveRules, a: Cell, b: Cell) -> bool:
    return all(rules.allowed(cell, move) for cell, move in sight_line(a, b))


def distance(a: Cell, b: Cell) -> float:
    di, dj = b[0] - a[0], b[1] - a[1]
    return math.sqrt(di * di + dj * dj)


@dataclass
class ThetaResult:
    expanded: int
    generated: int
    path: list[Cell] | None  # the parents' chain from the start, None if unreachable
    reparented: int = 0  # Lazy Theta*: expanded nodes that could not see their parent


@dataclass
class _Search:
    rules: MoveRules
    goal: Cell
    g: dict[Cell, float] = field(default_factory=dict)
    parent: dict[Cell, Cell] = field(default_factory=dict)
    number: dict[Cell, int] = field(default_factory=dict)
    closed: set[Cell] = field(default_factory=set)
    reparented: int = 0

    def set_vertex(self, cell: Cell) -> None:
        """Lazy Theta*: a node that cannot see its parent takes as parent the expanded
        neighbour it is reached from most cheaply by one move (the first of equals)."""
        back = self.parent[cell]
        if back == cell or sees(self.rules, back, cell):
            return
        best, best_cost = None, math.inf
        for move in MOVES:
            neighbour = (cell[0] + move[0], cell[1] + move[1])
            if self.rules.allowed(cell, move) and neighbour in self.closed:
                cost = self.g[neighbour] + math.hypot(*move)
                if cost < best_cost:
                    best, best_cost = neighbour, cost
        assert best is not None
        self.parent[cell], self.g[cell] = best, best_cost
        self.reparented += 1


def theta_star(rules: MoveRules, start: Cell, goal: Cell, lazy: bool) -> ThetaResult:
    search = _Search(rules, goal)
    g, parent, number, closed = search.g, search.parent, search.number, search.closed
    g[start], parent[start], number[start] = 0.0, start, 0
    generations = 1
    open_cells = [start]

    def before(a: Cell, b: Cell) -> bool:
        ha, hb = distance(a, goal), distance(b, goal)
        difference = (g[a] + ha) - (g[b] + hb)
        if abs(difference) > TIE:
            return difference < 0
        return (ha, -number[a]) < (hb, -number[b])

    while open_cells:
        current = open_cells[0]
        for cell in open_cells[1:]:
            if before(cell, current):
                current = cell
        open_cells.remove(current)
        closed.add(current)
        if current == goal:
            if lazy:
                search.set_vertex(goal)
            path = [goal]
            while parent[path[-1]] != path[-1]:
                path.append(parent[path[-1]])
            return ThetaResult(len(closed), len(g), path[::-1], search.reparented)
        if lazy:
            search.set_vertex(current)
        back = parent[current]
        for move in MOVES:
            neighbour = (current[0] + move[0], current[1] + move[1])
            if not rules.allowed(current, move) or neighbour in closed:
                continue
            via = back if lazy or (back != current and sees(rules, back, neighbour)) else current
            candidate = g[via] + distance(via, neighbour)
            if neighbour in g and candidate >= g[neighbour] - TIE:
                continue
            if neighbour not in g:
                open_cells.append(neighbour)
            g[neighbour], parent[neighbour] = candidate, via
            number[neighbour] = generations
            generations += 1
    return ThetaResult(len(closed), len(g), None, search.reparented)


def repaired(
    cells: list[Cell], motion_ok: Callable[[Cell, Cell], bool]
) -> tuple[list[Cell], list[int]]:
    """The cells a path keeps of a chain whose ends' motion failed: each piece whose
    motion fails is split in halves (at the middle cell, rounded down) until it passes
    or is a single move. Also returns the move counts of the pieces that failed."""
    failed: list[int] = []

    def keep(first: int, last: int) -> list[Cell]:
        if last - first > 1 and not motion_ok(cells[first], cells[last]):
            failed.append(last - first)
            middle = (first + last) // 2
            return keep(first, middle) + keep(middle, last)
        return [cells[last]]

    return [cells[0], *keep(0, len(cells) - 1)], failed
