"""An independent Jump Point Search from JumpPointSearch's docstrings, in plain Python: the
reference for its exact expanded and generated counts and its paths.

Cells are (i, j) tuples and moves (di, dj) vectors; costs are exact numbers a + b*sqrt(2)
(reference.astar.Surd), so ties are real ties. The search is the planners' documented one
(closed list, strictly cheaper routes only, least f, then least h, then most recent, the
octile heuristic). The rules, as documented:

- the start and the irregular cells try all eight moves (in grid.directions' order);
  a node reached along a diagonal tries that diagonal and its two straight parts (along
  i, then along j); one reached along a straight move tries it, then for each side (left,
  then right) whose side cell the cell behind cannot step to, that side and the diagonal
  between it and the move;
- a straight jump stops at the goal, at an irregular cell, or at a cell with a forced
  neighbour (a side cell it can step to and the cell behind cannot); it fails at a move
  that is not allowed;
- a diagonal scan stops at the goal or an irregular cell (offering it); at each of its
  cells it jumps along both parts and offers the jump points found there, reached diagonal
  first, then straight; where the offers so far, those found, the diagonal cell and one
  for each move still to try would not fit in 16, it offers the diagonal cell instead and
  stops.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction

from .astar import MOVES, ZERO, Cell, Surd, octile

MAX_OFFERS = 16
Allowed = Callable[[Cell, Cell], bool]


def _add(cell: Cell, move: Cell, times: int = 1) -> Cell:
    return (cell[0] + times * move[0], cell[1] + times * move[1])


def _sign(v: int) -> int:
    return (v > 0) - (v < 0)


@dataclass(frozen=True)
class JpsResult:
    expanded: int
    generated: int
    jump_points: list[Cell] | None  # None when the goal is unreachable
    overflows: int = 0  # diagonal scans ended because the offers would not have fitted


class _Rules:
    def __init__(self, allowed: Allowed, irregular: set[Cell], goal: Cell) -> None:
        self.allowed = allowed
        self.irregular = irregular
        self.goal = goal
        self.overflows = 0

    def stops(self, cell: Cell) -> bool:
        return cell == self.goal or cell in self.irregular

    def forced(self, cell: Cell, move: Cell, side: Cell) -> bool:
        return self.allowed(cell, side) and not self.allowed(_add(cell, move, -1), side)

    def jump_straight(self, cell: Cell, move: Cell) -> tuple[Cell, int] | None:
        """The jump point reached from the cell just entered along ``move``, and the steps."""
        steps = 1
        while True:
            left, right = (-move[1], move[0]), (move[1], -move[0])
            if self.stops(cell) or self.forced(cell, move, left) or self.forced(cell, move, right):
                return cell, steps
            if not self.allowed(cell, move):
                return None
            cell, steps = _add(cell, move), steps + 1

    def offers(self, current: Cell, move: Cell | None, later: int, offered: list) -> None:
        if move is None or not self.allowed(current, move):
            return
        cell = _add(current, move)
        if 0 in move:
            found = self.jump_straight(cell, move)
            if found is not None:
                offered.append((found[0], Surd(a=Fraction(found[1]))))
            return
        parts = ((move[0], 0), (0, move[1]))
        steps = 1
        while True:
            diagonal = Surd(b=Fraction(steps))
            if self.stops(cell):
                offered.append((cell, diagonal))
                return
            ends = [
                self.jump_straight(_add(cell, part), part) if self.allowed(cell, part) else None
                for part in parts
            ]
            ends = [end for end in ends if end is not None]
            if ends and len(offered) + len(ends) + 1 + later > MAX_OFFERS:
                self.overflows += 1
                offered.append((cell, diagonal))
                return
            offered += [(end, diagonal + Surd(a=Fraction(n))) for end, n in ends]
            if not self.allowed(cell, move):
                return
            cell, steps = _add(cell, move), steps + 1

    def successors(self, current: Cell, back: Cell | None) -> list[tuple[Cell, Surd]]:
        offered: list = []
        if back is None or current in self.irregular:
            for k, move in enumerate(MOVES):
                self.offers(current, move, 7 - k, offered)
            return offered
        di, dj = current[0] - back[0], current[1] - back[1]
        if abs(di) > abs(dj):
            dj = 0
        elif abs(dj) > abs(di):
            di = 0
        move = (_sign(di), _sign(dj))
        if 0 not in move:
            tries: list[Cell | None] = [move, (move[0], 0), (0, move[1]), None, None]
        else:
            tries = [move]
            for side in ((-move[1], move[0]), (move[1], -move[0])):
                if self.forced(current, move, side):
                    tries += [side, (move[0] + side[0], move[1] + side[1])]
                else:
                    tries += [None, None]
        for k, tried in enumerate(tries):
            self.offers(current, tried, 4 - k, offered)
        return offered


def jump_point_search(allowed: Allowed, irregular: set[Cell], start: Cell, goal: Cell) -> JpsResult:
    rules = _Rules(allowed, irregular, goal)
    g, parent, number = {start: ZERO}, {start: None}, {start: 0}
    numbers = itertools.count(1)
    closed: set[Cell] = set()
    h = octile(start, goal)
    heap = [((h, h, 0), start, 0)]
    while heap:
        _, cell, n = heapq.heappop(heap)
        if cell in closed or n != number[cell]:
            continue
        closed.add(cell)
        if cell == goal:
            points = [goal]
            while parent[points[-1]] is not None:
                points.append(parent[points[-1]])
            return JpsResult(len(closed), len(g), points[::-1], rules.overflows)
        for neighbour, cost in rules.successors(cell, parent[cell]):
            candidate = g[cell] + cost
            if neighbour in closed or (neighbour in g and not candidate < g[neighbour]):
                continue
            g[neighbour], parent[neighbour] = candidate, cell
            number[neighbour] = n_new = next(numbers)
            h = octile(neighbour, goal)
            heapq.heappush(heap, ((candidate + h, h, -n_new), neighbour, n_new))
    return JpsResult(len(closed), len(g), None, rules.overflows)


def single_moves(jump_points: list[Cell]) -> list[Cell]:
    """The cells between consecutive jump points, diagonal moves first, then straight:
    after s moves the way has gone min(s, |di|) cells along i and min(s, |dj|) along j."""
    cells = [jump_points[0]]
    for a, b in itertools.pairwise(jump_points):
        di, dj = b[0] - a[0], b[1] - a[1]
        for s in range(1, max(abs(di), abs(dj)) + 1):
            cells.append((a[0] + _sign(di) * min(s, abs(di)), a[1] + _sign(dj) * min(s, abs(dj))))
    return cells
