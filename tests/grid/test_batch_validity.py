"""batch_validity's claims against OMPL's own answers: the batch and the one-by-one paths
give ``si.isValid`` / ``si.checkMotion`` as bool arrays (free radii as floats), a
batch motion checker is asked with OMPL's own whole segment counts, and a stop request
is polled every ``STATES_PER_POLL`` states of the one-by-one path."""

from __future__ import annotations

import numpy as np
import pytest
from ompl import base as ob

from gridplan_ompl import GridplanInputError
from gridplan_ompl.batch_validity import (
    STATES_PER_POLL,
    free_radii,
    motions_valid,
    states_valid,
)

from ..support.spaces import free_si

DISCS = np.array([(1.0, 2.0, 1.5), (-3.0, -1.0, 2.0), (4.0, -4.0, 1.0)])


def in_no_disc(x: float, y: float) -> bool:
    return bool(np.all(np.hypot(x - DISCS[:, 0], y - DISCS[:, 1]) > DISCS[:, 2]))


class CountingChecker(ob.StateValidityChecker):
    """Valid outside DISCS, state by state only; counts the states it is asked about."""

    def __init__(self, si: ob.SpaceInformation) -> None:
        super().__init__(si)
        self.calls = 0

    def isValid(self, state: ob.State) -> bool:
        self.calls += 1
        return in_no_disc(state[0], state[1])


class SegmentChecker(CountingChecker):
    """Also a batch motion checker that checks each motion's interior states one by one,
    at the fractions k / segments, k = 1 .. segments - 1, as OMPL's validator does; counts
    the motions it is asked about too."""

    def interior_motions_valid(
        self, starts: np.ndarray, ends: np.ndarray, segments: int
    ) -> np.ndarray:
        self.calls += len(starts)
        return np.array(
            [
                all(in_no_disc(*(a + (b - a) * k / segments)) for k in range(1, segments))
                for a, b in zip(starts, ends, strict=True)
            ]
        )


def disc_space(checker_class: type[CountingChecker]):
    si = free_si()
    checker = checker_class(si)
    si.setStateValidityChecker(checker)
    si.setup()
    return si, checker


def one_by_one(si: ob.SpaceInformation, points: np.ndarray) -> list[bool]:
    state = si.allocState()
    answers = []
    for x, y in points.tolist():
        state[0], state[1] = x, y
        answers.append(si.isValid(state))
    return answers


def check_motions(si: ob.SpaceInformation, starts: np.ndarray, ends: np.ndarray) -> list[bool]:
    a, b = si.allocState(), si.allocState()
    answers = []
    for start, end in zip(starts.tolist(), ends.tolist(), strict=True):
        a[0], a[1] = start
        b[0], b[1] = end
        answers.append(si.checkMotion(a, b))
    return answers


def test_states_one_by_one_are_is_valid_as_a_bool_array():
    si, _ = disc_space(CountingChecker)
    points = np.random.default_rng(1).uniform(-8, 8, (300, 2))
    valid = states_valid(si, points)
    assert valid.dtype == np.bool_
    np.testing.assert_array_equal(valid, one_by_one(si, points))
    radii = free_radii(si, points)  # no radii offered: 0 where valid, -inf elsewhere
    np.testing.assert_array_equal(radii, np.where(one_by_one(si, points), 0.0, -np.inf))


def test_the_one_by_one_path_polls_a_stop_request_every_states_per_poll_states():
    points = np.random.default_rng(2).uniform(-8, 8, (3 * STATES_PER_POLL, 2))
    for polls in (1, 2, 3):
        si, checker = disc_space(CountingChecker)
        asked = []

        def stop_at_poll(asked=asked, polls=polls, checker=checker):
            asked.append(checker.calls)
            return len(asked) == polls

        assert states_valid(si, points, stop_at_poll) is None
        # Polled before the first state, then after each STATES_PER_POLL states.
        assert asked == [k * STATES_PER_POLL for k in range(polls)]
        assert checker.calls == (polls - 1) * STATES_PER_POLL
    # A checker without radii has its free radii from these states: stopped alike.
    si, checker = disc_space(CountingChecker)
    assert free_radii(si, points, lambda: True) is None and checker.calls == 0


def test_batch_motions_are_asked_in_ompls_whole_segments_and_equal_check_motion():
    si, _ = disc_space(SegmentChecker)
    rng = np.random.default_rng(3)
    points = rng.uniform(-8, 8, (400, 2))
    valid = points[one_by_one(si, points)]
    starts, ends = valid[:-1], valid[1:]
    got = motions_valid(si, starts, ends)
    assert got.dtype == np.bool_ and (~got).any() and got.any()
    np.testing.assert_array_equal(got, check_motions(si, starts, ends))


def test_motions_one_by_one_are_check_motion_as_a_bool_array():
    si, _ = disc_space(CountingChecker)
    points = np.random.default_rng(4).uniform(-8, 8, (300, 2))
    valid = points[one_by_one(si, points)]
    got = motions_valid(si, valid[:-1], valid[1:])
    assert got.dtype == np.bool_ and got.any() and (~got).any()
    np.testing.assert_array_equal(got, check_motions(si, valid[:-1], valid[1:]))


def test_motions_one_by_one_ask_only_about_interior_states_each_once():
    """checkMotion asks about the end state too; the states of a motion of one segment
    are its ends, so it asks about none."""
    si, checker = disc_space(CountingChecker)
    step = si.getStateSpace().getLongestValidSegmentLength()
    starts = np.array([(-7.0, 7.0), (-7.0, 6.0), (-7.0, 5.0)])
    ends = starts + np.array([(5.5 * step, 0.0), (0.5 * step, 0.0), (2.0 * step, 0.0)])
    assert motions_valid(si, starts, ends).all()
    assert checker.calls == 5 + 0 + 1
    checker.calls = 0
    check_motions(si, starts, ends)
    assert checker.calls == 6 + 1 + 2


def test_motions_are_stopped_between_polls_one_by_one_and_before_each_batch():
    starts = np.tile([(-7.0, 7.0)], (3 * STATES_PER_POLL, 1))
    ends = np.tile([(7.0, 7.0)], (3 * STATES_PER_POLL, 1))
    si, checker = disc_space(CountingChecker)
    for polls in (1, 2, 3):
        asked = []

        def stop_at_poll(asked=asked, polls=polls, checker=checker):
            asked.append(checker.calls)
            return len(asked) == polls

        checker.calls = 0
        assert motions_valid(si, starts, ends, stop_at_poll) is None
        assert asked == [k * STATES_PER_POLL for k in range(polls)]
    si, checker = disc_space(SegmentChecker)
    assert motions_valid(si, starts, ends, lambda: True) is None and checker.calls == 0
    assert motions_valid(si, starts, ends).all()


class ShortAnswersChecker(SegmentChecker):
    """A batch checker whose every answer is one short."""

    def are_valid(self, points: np.ndarray) -> np.ndarray:
        return np.ones(len(points) - 1, dtype=bool)

    def interior_motions_valid(self, starts, ends, segments: int) -> np.ndarray:
        return np.ones(len(starts) - 1, dtype=bool)


def test_a_batch_answer_of_the_wrong_length_is_an_error_naming_the_method():
    si, _ = disc_space(ShortAnswersChecker)
    points = np.zeros((3, 2))
    expected = (
        "the validity checker's {} returned shape (2,) for 3 queries; "
        "it must return one bool per query"
    )
    with pytest.raises(GridplanInputError) as refused:
        states_valid(si, points)
    assert str(refused.value) == expected.format("are_valid")
    with pytest.raises(GridplanInputError) as refused:
        motions_valid(si, points, points + 1.0)
    assert str(refused.value) == expected.format("interior_motions_valid")


def test_a_checker_class_first_seen_is_asked_by_the_query_it_offers():
    # A class made here is one that no earlier call has seen: which queries it offers is
    # decided on this first call, and the batch query is used from the start.
    class BatchChecker(CountingChecker):
        def are_valid(self, points: np.ndarray) -> np.ndarray:
            self.batches = getattr(self, "batches", 0) + 1
            return np.array([in_no_disc(x, y) for x, y in points])

    si, checker = disc_space(BatchChecker)
    points = np.random.default_rng(5).uniform(-6, 6, (50, 2))
    expected = [in_no_disc(x, y) for x, y in points]
    for _ in range(2):
        assert states_valid(si, points).tolist() == expected
    assert checker.batches == 2 and checker.calls == 0
