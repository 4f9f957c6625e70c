"""An independent, exact A* over a grid's allowed moves: the reference for expanded-node counts.

It follows the planners' documented search, in plain Python: a closed list, a node's g
lowered (and the node regenerated) only by a strictly cheaper route, the goal counted
as expanded when it is popped, and the open list ordered by least f, then least h, then
most recently generated. Costs and heuristics are exact numbers a + b*sqrt(2), so ties
are real ties, not float accidents. Other orderings (``TIE_BREAKS``) show a test grid
tells the documented one apart.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

Cell = tuple[int, int]
# The eight moves; the order only matters for ties the tie-break leaves open.
MOVES: tuple[Cell, ...] = ((1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1))


@dataclass(frozen=True)
class Surd:
    """The exact number a + b*sqrt(2), a and b rational."""

    a: Fraction = Fraction(0)
    b: Fraction = Fraction(0)

    def __add__(self, other: Surd) -> Surd:
        return Surd(self.a + other.a, self.b + other.b)

    def __neg__(self) -> Surd:
        return Surd(-self.a, -self.b)

    def __lt__(self, other: Surd) -> bool:
        return _positive(other.a - self.a, other.b - self.b)


def _positive(a: Fraction, b: Fraction) -> bool:
    """Is a + b*sqrt(2) > 0?"""
    if a >= 0 and b >= 0:
        return a > 0 or b > 0
    if a <= 0 and b <= 0:
        return False
    return a * a > 2 * b * b if a > 0 else 2 * b * b > a * a


ZERO = Surd()


def step_cost(di: int, dj: int) -> Surd:
    """Cost of a straight move by (di, dj) along an axis or a diagonal, in cells."""
    n = max(abs(di), abs(dj))
    return Surd(b=Fraction(n)) if di and dj else Surd(a=Fraction(n))


def octile(cell: Cell, goal: Cell) -> Surd:
    di, dj = abs(cell[0] - goal[0]), abs(cell[1] - goal[1])
    return Surd(Fraction(max(di, dj) - min(di, dj)), Fraction(min(di, dj)))


def half_manhattan(cell: Cell, goal: Cell) -> Surd:
    return Surd(Fraction(abs(cell[0] - goal[0]) + abs(cell[1] - goal[1]), 2))


# Open-list keys from (f, h, generation number): the documented one first.
TIE_BREAKS: dict[str, Callable[[Surd, Surd, int], tuple]] = {
    "least f, least h, most recent": lambda f, h, n: (f, h, -n),
    "least f, least h, least recent": lambda f, h, n: (f, h, n),
    "least f, most recent": lambda f, h, n: (f, -n),
    "least f, greatest h, most recent": lambda f, h, n: (f, -h, -n),
}
DOCUMENTED = "least f, least h, most recent"


@dataclass(frozen=True)
class Result:
    expanded: int
    generated: int
    cost: Surd | None  # None when the goal is unreachable


Successors = Callable[[Cell], Iterable[tuple[Cell, Surd]]]


def astar(
    start: Cell,
    goal: Cell,
    successors: Successors,
    heuristic: Callable[[Cell, Cell], Surd] = octile,
    tie_break: str = DOCUMENTED,
) -> Result:
    key = TIE_BREAKS[tie_break]
    g = {start: ZERO}
    generation = {start: 0}
    numbers = itertools.count(1)
    closed: set[Cell] = set()
    h = heuristic(start, goal)
    heap = [(key(h, h, 0), start, 0)]
    while heap:
        _, cell, number = heapq.heappop(heap)
        if cell in closed or number != generation[cell]:
            continue  # an entry superseded by a cheaper route
        closed.add(cell)
        if cell == goal:
            return Result(len(closed), len(g), g[goal])
        for neighbour, cost in successors(cell):
            candidate = g[cell] + cost
            if neighbour in closed or (neighbour in g and not candidate < g[neighbour]):
                continue
            g[neighbour] = candidate
            generation[neighbour] = number = next(numbers)
            h = heuristic(neighbour, goal)
            heapq.heappush(heap, (key(candidate + h, h, number), neighbour, number))
    return Result(len(closed), len(g), None)


# --- the planners' move rules, from their docstrings ------------------------------------


class MoveRules:
    """Allowed single moves on a grid of accepted cells, under one planner's rule.

    ``motion_ok(cell, move)`` says whether the straight motion from a cell's centre to
    its neighbour's is valid (default: always, as on an occupancy grid whose free cells
    are closed). ``corner_cutting=False`` is ModifiedAStar's rule: a diagonal move also
    needs both orthogonal cells it passes to be accepted.
    """

    def __init__(
        self,
        accepted: np.ndarray,
        corner_cutting: bool,
        motion_ok: Callable[[Cell, Cell], bool] | None = None,
        order: Sequence[Cell] = MOVES,
    ) -> None:
        self.accepted = accepted
        self.corner_cutting = corner_cutting
        self.motion_ok = motion_ok or (lambda cell, move: True)
        self.order = tuple(order)

    def is_accepted(self, cell: Cell) -> bool:
        nx, ny = self.accepted.shape
        return 0 <= cell[0] < nx and 0 <= cell[1] < ny and bool(self.accepted[cell])

    def allowed(self, cell: Cell, move: Cell) -> bool:
        di, dj = move
        target = (cell[0] + di, cell[1] + dj)
        if not (self.is_accepted(cell) and self.is_accepted(target)):
            return False
        if di and dj and not self.corner_cutting:
            side_ok = self.is_accepted((cell[0] + di, cell[1])) and self.is_accepted(
                (cell[0], cell[1] + dj)
            )
            if not side_ok:
                return False
        return self.motion_ok(cell, move)

    def single_steps(self, cell: Cell) -> Iterator[tuple[Cell, Surd]]:
        for di, dj in self.order:
            if self.allowed(cell, (di, dj)):
                yield (cell[0] + di, cell[1] + dj), step_cost(di, dj)

    def is_frontier(self, cell: Cell) -> bool:
        """Some move between two cells of the 3 x 3 block around ``cell`` is not allowed."""
        block = [(cell[0] + a, cell[1] + b) for a in (-1, 0, 1) for b in (-1, 0, 1)]
        inside = set(block)
        return any(
            (c[0] + di, c[1] + dj) in inside and not self.allowed(c, (di, dj))
            for c in block
            for di, dj in MOVES
        )

    def jumps(self, start: Cell, goal: Cell, far_first: bool = True) -> Successors:
        """JumpAStar's successors: key cells two steps or one step away in each direction."""

        def is_key(cell: Cell) -> bool:
            on_lattice = (cell[0] - start[0]) % 2 == 0 and (cell[1] - start[1]) % 2 == 0
            return cell == goal or on_lattice or self.is_frontier(cell)

        def successors(cell: Cell) -> Iterator[tuple[Cell, Surd]]:
            for di, dj in self.order:
                if not self.allowed(cell, (di, dj)):
                    continue
                near = (cell[0] + di, cell[1] + dj)
                far = (near[0] + di, near[1] + dj)
                offers = []
                if self.allowed(near, (di, dj)) and is_key(far):
                    offers.append((far, step_cost(2 * di, 2 * dj)))
                if is_key(near):
                    offers.append((near, step_cost(di, dj)))
                yield from offers if far_first else reversed(offers)

        return successors
