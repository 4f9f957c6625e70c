"""make_setup: a ready SimpleSetup on the lab, and clear errors for bad queries."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest
from ompl import geometric as og

from gridplan_ompl import GridplanInputError, batch_validity, make_setup
from gridplan_ompl.collision import FclValidityChecker


def test_setup_for_a_scenario_is_bounded_to_the_lab_and_checks_with_fcl():
    ss = make_setup(scenario="case2")
    si = ss.getSpaceInformation()
    bounds = si.getStateSpace().getBounds()
    assert bounds.low == pytest.approx([0.0, 0.0])
    assert bounds.high == pytest.approx([14.5, 9.1], abs=1e-5)
    assert isinstance(si.getStateValidityChecker(), FclValidityChecker)
    pdef = ss.getProblemDefinition()
    goal = pdef.getGoal().getState()
    assert (goal[0], goal[1]) == pytest.approx((12.2, 7.9))


def test_motion_checks_step_at_most_1cm():
    ss = make_setup(start=(1.0, 1.0), goal=(2.0, 2.0))
    si = ss.getSpaceInformation()
    step = si.getStateValidityCheckingResolution() * si.getStateSpace().getMaximumExtent()
    assert 0.009 < step <= 0.01
    ss.setup()
    a, b = si.allocState(), si.allocState()
    a[0], a[1], b[0], b[1] = 2.0, 3.0, 3.0, 3.0
    assert si.getStateSpace().validSegmentCount(a, b) >= 100


def test_explicit_points_override_the_scenario_and_plan_with_an_ompl_planner():
    ss = make_setup(scenario="case2", goal=(6.0, 2.0))
    ss.setPlanner(og.RRTConnect(ss.getSpaceInformation()))
    assert ss.solve(5.0)
    path = ss.getSolutionPath()
    last = path.getState(path.getStateCount() - 1)
    assert (last[0], last[1]) == pytest.approx((6.0, 2.0))
    assert path.check()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"scenario": "case9"}, "unknown scenario 'case9'.*case1, case2, case3"),
        (
            {"start": (20.0, 1.0), "goal": (2.0, 2.0)},
            r"start \(20, 1\) lies outside .* x in \[0, 14.5\]",
        ),
        ({"start": (1.0, 1.0), "goal": (2.0, -3.0)}, "goal .* lies outside"),
        ({"start": (float("nan"), 1.0), "goal": (2.0, 2.0)}, "must be finite"),
        ({"start": (1.0,), "goal": (2.0, 2.0)}, r"\(x, y\) pair"),
        ({"start": (1.0, 1.0)}, "needs a start and a goal .*, or neither"),
        ({"scenario": "case2", "safety_margin": -1.0}, "safety margin"),
    ],
)
def test_bad_queries_are_refused_before_planning(kwargs, message):
    with pytest.raises(GridplanInputError, match=message):
        make_setup(**kwargs)


def test_a_script_using_the_package_exits_without_nanobind_leak_noise():
    script = textwrap.dedent(
        """
        from ompl import geometric as og
        from gridplan_ompl import JumpAStar, ModifiedAStar, make_setup

        def main():
            ss = make_setup(scenario="case3")
            si = ss.getSpaceInformation()
            # The grid planners share one validity grid, kept beside the checker.
            for planner in (og.RRTConnect(si), ModifiedAStar(si), JumpAStar(si)):
                ss.clear()
                ss.setPlanner(planner)
                ss.solve(5.0)
                print("planned", ss.haveExactSolutionPath())

        main()
        """
    )
    run = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.count("planned True") == 3
    assert "leaked" not in run.stderr + run.stdout


def test_motion_checks_are_exact_straight_after_make_setup():
    """make_setup sets its space up: si.checkMotion splits motions as a solve would, and
    the batch motion query counts OMPL's segments exactly as OMPL does."""
    ss = make_setup(scenario="case2")
    si = ss.getSpaceInformation()
    a, b = si.allocState(), si.allocState()
    a[0], a[1], b[0], b[1] = 8.5, 3.0, 9.6, 3.0  # through the interior wall
    assert si.isValid(a) and si.isValid(b) and not si.checkMotion(a, b)
    rng = np.random.default_rng(3)
    starts = rng.uniform(0.2, 9.0, size=(3000, 2))
    ends = starts + rng.normal(0.0, 0.05, size=(3000, 2)) * rng.choice([1, 10], (3000, 1))
    ours = batch_validity._segment_counts(si, starts, ends)
    theirs = []
    for (x0, y0), (x1, y1) in zip(starts.tolist(), ends.tolist(), strict=True):
        a[0], a[1], b[0], b[1] = x0, y0, x1, y1
        theirs.append(si.getStateSpace().validSegmentCount(a, b))
    assert ours.tolist() == theirs
