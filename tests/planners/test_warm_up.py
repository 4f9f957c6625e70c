"""A grid planner's setup runs every compiled kernel its solve needs, so the first solve of
a process spends none of its time limit compiling or loading them."""

from __future__ import annotations

import json
import os
import subprocess
import sys

SCRIPT = """
import json, sys
import numba
from ompl import base as ob, util as ou
from gridplan_ompl import make_setup
from gridplan_ompl.planners.registry import grid_planners, make_planner

ou.setLogLevel(ou.LOG_ERROR)

def compiled():
    dispatchers = {
        id(value): value
        for name, module in list(sys.modules.items()) if name.startswith("gridplan_ompl")
        for value in vars(module).values()
        if isinstance(value, numba.core.registry.CPUDispatcher)
    }
    return {d.py_func.__qualname__: len(d.signatures) for d in dispatchers.values()}

report = {}
for name in grid_planners():
    ss = make_setup(scenario="case3")
    ss.setPlanner(make_planner(name, ss.getSpaceInformation(), 0.05))
    ss.setup()
    before = compiled()
    status = ss.solve(ob.timedPlannerTerminationCondition(60.0))
    after = compiled()
    report[name] = {
        "solved": ss.haveExactSolutionPath(),
        "used": sum(after.values()),
        "new": {k: v - before.get(k, 0) for k, v in after.items() if v != before.get(k, 0)},
    }
print(json.dumps(report))
"""


def test_the_first_solve_of_a_process_compiles_nothing():
    run = subprocess.run(
        [sys.executable, "-c", SCRIPT], capture_output=True, text=True, check=True, timeout=600
    )
    report = json.loads(run.stdout.strip().splitlines()[-1])
    assert set(report) == {
        "GridAStar",
        "ModifiedAStar",
        "JumpAStar",
        "JumpPointSearch",
        "ThetaStar",
    }
    for name, seen in report.items():
        assert seen["solved"], name
        assert seen["used"] >= 5, name  # the search, the path, the validity kernels
        assert seen["new"] == {}, (name, seen["new"])


def test_a_fresh_install_plans_within_a_one_second_limit(tmp_path):
    """An empty numba cache, as on a fresh install: the kernels compile for seconds in the
    planner's setup, before `gridplan plan` starts its time limit."""
    environment = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    run = subprocess.run(
        [
            sys.executable, "-m", "gridplan_ompl.cli", "plan", "--case", "case3",
            "--planner", "ModifiedAStar", "--time-limit", "1", "--out", str(tmp_path / "plan"),
        ],
        capture_output=True, text=True, timeout=600, env=environment,
    )  # fmt: skip
    assert run.returncode == 0, run.stdout + run.stderr
    assert "Exact solution" in run.stdout
    assert any((tmp_path / "cache").iterdir())  # it did compile: nothing was cached before
