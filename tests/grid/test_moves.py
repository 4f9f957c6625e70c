"""The eight moves and the move rules, each against brute-force loops over the cells:
footprints, the allowed moves (whole grid and tile by tile), and the moves left to decide."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from gridplan_ompl.grid.directions import (
    DIRECTIONS,
    FORWARD,
    MOVE_ALONG,
    MOVE_COSTS,
    OPPOSITE,
    node_offsets,
)
from gridplan_ompl.grid.moves import (
    ANY_MOVE,
    NO_CORNER_CUTTING,
    accept_cells,
    allow_moves,
    footprint_offsets,
    moves_to_decide,
)
from gridplan_ompl.grid.validity import (
    INVALID,
    VALID,
)


def test_the_eight_moves_their_opposites_costs_and_node_offsets():
    moves = {tuple(d) for d in DIRECTIONS.tolist()}
    assert moves == set(itertools.product((-1, 0, 1), repeat=2)) - {(0, 0)}
    assert DIRECTIONS[:4].tolist() == [[1, 0], [0, 1], [-1, 0], [0, -1]]  # straight first
    for d in range(8):
        assert (DIRECTIONS[OPPOSITE[d]] == -DIRECTIONS[d]).all()
        assert MOVE_COSTS[d] == math.hypot(*DIRECTIONS[d])
    forward = {tuple(DIRECTIONS[d]) for d in FORWARD}
    assert len(forward) == 4 and all((-a, -b) not in forward for a, b in forward)
    ny = 7
    for d, (di, dj) in enumerate(DIRECTIONS.tolist()):
        assert node_offsets(ny)[d] == (3 + di) * ny + (4 + dj) - (3 * ny + 4)


def random_masks(count: int, shape=(7, 6), density=0.75):
    rng = np.random.default_rng(count)
    return [rng.random(shape) < density for _ in range(count)]


def inside(mask: np.ndarray, i: int, j: int) -> bool:
    return 0 <= i < mask.shape[0] and 0 <= j < mask.shape[1]


def footprint_accepted(valid: np.ndarray, radius: float) -> np.ndarray:
    """``accept_cells`` over a whole grid of cell validity."""
    cells = np.where(valid, VALID, INVALID).astype(np.uint8).reshape(-1)
    accepted = np.zeros(valid.size, dtype=np.bool_)
    nx, ny = valid.shape
    accept_cells(cells, nx, ny, (0, nx, 0, ny), footprint_offsets(radius), accepted)
    return accepted.reshape(valid.shape)


def allowed(accepted: np.ndarray, motion_valid: np.ndarray, rule: int, rectangle=None):
    """``allow_moves`` over ``rectangle`` (default the whole grid): (8, nx, ny) bool."""
    nx, ny = accepted.shape
    bits = motion_valid.reshape(8, -1).astype(np.uint8) << np.arange(8, dtype=np.uint8)[:, None]
    motions = np.bitwise_or.reduce(bits, axis=0).astype(np.uint8)
    moves = np.zeros(nx * ny, dtype=np.uint8)
    allow_moves(accepted.reshape(-1), motions, nx, ny, rectangle or (0, nx, 0, ny), rule, moves)
    return (
        ((moves[None, :] >> np.arange(8, dtype=np.uint8)[:, None]) & 1)
        .astype(bool)
        .reshape(8, nx, ny)
    )


def test_the_move_along_each_sign_pair_is_that_direction():
    for d, (di, dj) in enumerate(DIRECTIONS.tolist()):
        assert MOVE_ALONG[di + 1, dj + 1] == d
    assert MOVE_ALONG[1, 1] == -1


@pytest.mark.parametrize("radius", [0.0, 0.5, 0.99, 1.0, 1.2, math.sqrt(2), 2.0, 2.3, 3.0])
def test_footprint_accepts_cells_whose_every_cell_within_the_radius_is_valid(radius):
    for valid in random_masks(4, shape=(9, 8), density=0.85):
        expected = np.zeros_like(valid)
        reach = math.ceil(radius) + 1
        for i, j in np.ndindex(valid.shape):
            expected[i, j] = all(
                inside(valid, i + a, j + b) and valid[i + a, j + b]
                for a, b in itertools.product(range(-reach, reach + 1), repeat=2)
                if a * a + b * b <= radius * radius
            )
        assert (footprint_accepted(valid, radius) == expected).all()
    offsets = footprint_offsets(radius)
    assert offsets[0].tolist() == [0, 0]  # its own cell first: the quickest to fail


def test_footprint_radius_a_rounding_error_short_of_whole_cells_reaches_them():
    """0.15 m / 0.05 m is 2.9999999999999996 in floats: the cells 3 away are within it."""
    for valid in random_masks(3, shape=(15, 15), density=0.97):
        assert (footprint_accepted(valid, 0.15 / 0.05) == footprint_accepted(valid, 3.0)).all()
        assert (footprint_accepted(valid, 0.03 / 0.01) == footprint_accepted(valid, 3.0)).all()
        assert (footprint_accepted(valid, 0.15 / 0.05) != footprint_accepted(valid, 2.9)).any()


def test_footprint_disc_is_closed_up_to_its_tolerance_of_1e_9_square_cells():
    """A radius whose square falls short of 2 by exactly the tolerance still reaches the
    diagonal cells, as sqrt(2) does; one a float step shorter does not."""
    radius = math.sqrt(2.0 - 1e-9)
    while radius * radius + 1e-9 < 2.0:
        radius = math.nextafter(radius, 2.0)
    while radius * radius + 1e-9 > 2.0:
        radius = math.nextafter(radius, 0.0)
    assert radius * radius + 1e-9 == 2.0
    shorter = math.nextafter(radius, 0.0)
    for valid in random_masks(3, shape=(9, 9), density=0.9):
        reached = footprint_accepted(valid, math.sqrt(2.0))
        assert (footprint_accepted(valid, radius) == reached).all()
        assert (footprint_accepted(valid, shorter) == footprint_accepted(valid, 1.0)).all()
        assert (reached != footprint_accepted(valid, 1.0)).any()


@pytest.mark.parametrize("rule", [ANY_MOVE, NO_CORNER_CUTTING])
def test_allowed_moves_are_valid_motions_between_accepted_cells_by_the_rule(rule):
    accepted, *moves = random_masks(9, density=0.7)
    motion_valid = np.array(moves[:8])
    result = allowed(accepted, motion_valid, rule)
    for d, (di, dj) in enumerate(DIRECTIONS.tolist()):
        for i, j in np.ndindex(accepted.shape):
            a, b = i + di, j + dj
            expected = motion_valid[d, i, j] and accepted[i, j]
            expected = expected and inside(accepted, a, b) and accepted[a, b]
            if rule == NO_CORNER_CUTTING and di and dj:
                expected = expected and accepted[a, j] and accepted[i, b]
            assert result[d, i, j] == expected, (d, i, j)


def test_moves_computed_tile_by_tile_equal_the_whole_grid_s():
    accepted, *moves = random_masks(9, shape=(11, 10), density=0.7)
    motion_valid = np.array(moves[:8])
    whole = allowed(accepted, motion_valid, NO_CORNER_CUTTING)
    for i0, j0 in itertools.product(range(0, 11, 3), range(0, 10, 4)):
        tile = (i0, min(i0 + 3, 11), j0, min(j0 + 4, 10))
        piece = allowed(accepted, motion_valid, NO_CORNER_CUTTING, tile)
        np.testing.assert_array_equal(
            piece[:, i0 : tile[1], j0 : tile[3]], whole[:, i0 : tile[1], j0 : tile[3]]
        )
        outside = np.ones(accepted.shape, dtype=bool)
        outside[i0 : tile[1], j0 : tile[3]] = False
        assert not piece[:, outside].any()  # nothing written beyond the tile


def test_moves_to_decide_lists_each_undecided_allowed_motion_once():
    accepted = random_masks(1, shape=(8, 7), density=0.8)[0]
    nx, ny = accepted.shape
    # Decided both ways, as a validity grid records motions: a random half of them.
    decided = np.zeros(nx * ny, dtype=np.uint8)
    rng = np.random.default_rng(2)
    for i, j in np.ndindex(nx, ny):
        for d in FORWARD:
            a, b = i + DIRECTIONS[d, 0], j + DIRECTIONS[d, 1]
            if inside(accepted, a, b) and rng.random() < 0.5:
                decided[i * ny + j] |= 1 << d
                decided[a * ny + b] |= 1 << OPPOSITE[d]
    rectangle = (1, 6, 2, 7)
    nodes, directions = moves_to_decide(
        accepted.reshape(-1), decided, nx, ny, rectangle, NO_CORNER_CUTTING
    )
    everything = allowed(accepted, np.ones((8, nx, ny), dtype=bool), NO_CORNER_CUTTING)
    motions = {
        frozenset({i * ny + j, (i + di) * ny + j + dj})
        for d, (di, dj) in enumerate(DIRECTIONS.tolist())
        for i in range(1, 6)
        for j in range(2, 7)
        if everything[d, i, j] and not (decided[i * ny + j] >> d) & 1
    }
    listed = [
        frozenset({n, n + DIRECTIONS[d, 0] * ny + DIRECTIONS[d, 1]})
        for n, d in zip(nodes.tolist(), directions.tolist(), strict=True)
    ]
    assert len(listed) == len(set(listed)) and set(listed) == motions and len(motions) > 20
