"""The value checks every module uses: what counts as a number or a point, and the one-line
message each rejection gives."""

from __future__ import annotations

import math
import re
from fractions import Fraction

import numpy as np
import pytest

from gridplan_ompl.checks import (
    finite_number,
    is_finite_number,
    non_negative_number,
    point,
    positive_number,
)
from gridplan_ompl.errors import GridplanInputError

NOT_NUMBERS = [True, False, math.nan, math.inf, -math.inf, "1", None, 1j, [1.0]]


@pytest.mark.parametrize(
    "value", [0, 1, -3, 2.5, -1e-300, np.float64(2.0), np.int32(4), Fraction(1, 3)]
)
def test_finite_reals_are_numbers(value):
    assert is_finite_number(value)


@pytest.mark.parametrize("value", NOT_NUMBERS)
def test_bools_non_finite_values_and_non_reals_are_not_numbers(value):
    assert not is_finite_number(value)


@pytest.mark.parametrize(
    ("check", "accepted", "rejected", "rule"),
    [
        (finite_number, [-2.0, 0.0, 3.5], NOT_NUMBERS, "a finite number"),
        (
            positive_number,
            [1e-300, 2, 7.5],
            [0, -0.0, -1e-300, *NOT_NUMBERS],
            "a finite number > 0",
        ),
        (
            non_negative_number,
            [0, 0.0, 1e-300, 4],
            [-1e-300, -2, *NOT_NUMBERS],
            "a finite number >= 0",
        ),
    ],
)
def test_number_checks_return_floats_and_name_the_value_they_reject(
    check, accepted, rejected, rule
):
    for value in accepted:
        result = check(value, "the thing")
        assert type(result) is float and result == float(value)
    for value in rejected:
        expected = f"the thing must be {rule}, got {value!r}"
        with pytest.raises(GridplanInputError) as error:
            check(value, "the thing")
        assert str(error.value) == expected
        with pytest.raises(GridplanInputError) as error:
            check(value, "the thing", "use 2")
        assert str(error.value) == f"{expected}; use 2"


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        ((1, 2), (1.0, 2.0)),
        ([0.5, -3], (0.5, -3.0)),
        (("1.5", "2"), (1.5, 2.0)),
        (np.array([3, 4]), (3.0, 4.0)),
    ],
)
def test_points_are_pairs_of_floats(value, expected):
    result = point(value, "start")
    assert result == expected and all(type(v) is float for v in result)


@pytest.mark.parametrize("value", [(1.0,), (1.0, 2.0, 3.0), "xy", None, 5.0, ("a", "b"), []])
def test_anything_but_a_pair_of_numbers_is_not_a_point(value):
    message = f"start must be an (x, y) pair in metres, got {value!r}"
    with pytest.raises(GridplanInputError, match=f"^{re.escape(message)}$"):
        point(value, "start")


@pytest.mark.parametrize(
    ("value", "shown"),
    [((math.nan, 1.0), "(nan, 1)"), ((0.5, math.inf), "(0.5, inf)"), (("-inf", 2), "(-inf, 2)")],
)
def test_a_point_with_a_non_finite_coordinate_is_refused(value, shown):
    with pytest.raises(GridplanInputError, match=f"^goal must be finite, got {re.escape(shown)}$"):
        point(value, "goal")
