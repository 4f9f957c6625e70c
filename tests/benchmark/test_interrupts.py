"""Ctrl-C during a real `gridplan compare`: a clean exit 130 with one line, and no study
folder, whether it lands in one of OMPL's planners (C++, with a progress thread) or in one
of ours (Python)."""

from __future__ import annotations

import pytest

from ..support.terminal import gridplan_in_terminal

INTERRUPTED = "gridplan compare: interrupted; nothing was written"


@pytest.mark.parametrize(
    ("planner", "options", "delay"),
    [
        # RRTstar runs for its whole time limit, so the signal lands inside its solve.
        ("RRTstar", ["--runs", "3", "--time-limit", "3"], 0.5),
        # On a 1 cm grid the first run loads the search kernels and builds the validity
        # grid, a few tenths of a second at the least.
        ("JumpAStar", ["--runs", "3", "--resolution", "0.01"], 0.02),
    ],
)
def test_ctrl_c_during_a_run_exits_cleanly_and_writes_nothing(tmp_path, planner, options, delay):
    out = tmp_path / "results"
    run = gridplan_in_terminal(
        ["compare", "--cases", "case3", "--planners", planner, "--out", str(out), *options],
        interrupt_after=f"case3 {planner}",  # the progress bar names the run as it starts
        delay=delay,
    )
    assert run.returncode == 130, run.output
    shown = [line for line in run.lines() if line.strip()]
    assert shown[-1] == INTERRUPTED
    assert INTERRUPTED not in shown[:-1]
    # The bar still showed the run the signal landed in: none had finished.
    assert f"case3 {planner}:   0%" in shown[-2]
    assert "Traceback" not in run.output and "terminate called" not in run.output
    if planner == "RRTstar":
        assert "Ctrl-C: stopping after this run" in shown[-2]
    assert list(out.iterdir()) == []  # neither the study folder nor its staging folder
