"""A grid planner's setup runs every compiled kernel its solve needs, so the first solve of
a process spends none of its time limit compiling or loading them; and a process that
compiles the kernels says so once.

Each claim is a fresh process's. The processes start two at a time in one fixture (each is
one core's work, mostly numba compiling or loading kernels), so that their costs overlap."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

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


COMPILES_ONCE = textwrap.dedent(
    """
    from gridplan_ompl import JumpAStar, ModifiedAStar, make_setup

    ss = make_setup(scenario="case3")
    for planner in (ModifiedAStar, JumpAStar, JumpAStar):
        ss.clear()
        ss.setPlanner(planner(ss.getSpaceInformation()))
        # Compiling takes seconds: a short limit would end the first solve midway.
        ss.solve(120.0)
        assert ss.haveExactSolutionPath()
    """
)


def _start(arguments: list[str], cache: Path | None = None) -> subprocess.Popen:
    """A Python process with these arguments; with ``cache``, numba's cache is that folder."""
    environment = {**os.environ} if cache is None else {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    return subprocess.Popen(
        [sys.executable, *arguments],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=environment,
    )  # fmt: skip


def _finish(process: subprocess.Popen) -> subprocess.CompletedProcess:
    stdout, stderr = process.communicate(timeout=600)
    return subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr)


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict:
    """The processes of this module's tests, two at a time; a numba cache folder each claim
    needs empty is the empty one made for it, and ``compiles once, cached`` starts only once
    ``compiles once`` has filled its cache."""
    folder = tmp_path_factory.mktemp("warm-up")
    fresh, once = folder / "fresh-install-cache", folder / "compiles-once-cache"
    plan = [
        "-m", "gridplan_ompl.cli", "plan", "--case", "case3", "--planner", "ModifiedAStar",
        "--time-limit", "1", "--out", str(folder / "plan"),
    ]  # fmt: skip
    done: dict = {"fresh install cache": fresh, "compiles once cache": once}
    first = {
        "fresh install": _start(plan, fresh),
        "compiles once": _start(["-c", COMPILES_ONCE], once),
    }
    done |= {name: _finish(process) for name, process in first.items()}
    done["fresh install cached anything"] = any(fresh.iterdir())
    second = {
        "first solve": _start(["-c", SCRIPT]),
        "compiles once, cached": _start(["-c", COMPILES_ONCE], once),
    }
    done |= {name: _finish(process) for name, process in second.items()}
    return done


def test_the_first_solve_of_a_process_compiles_nothing(runs):
    run = runs["first solve"]
    assert run.returncode == 0, run.stderr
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


def test_a_fresh_install_plans_within_a_one_second_limit(runs):
    """An empty numba cache, as on a fresh install: the kernels compile for seconds in the
    planner's setup, before `gridplan plan` starts its time limit."""
    run = runs["fresh install"]
    assert run.returncode == 0, run.stdout + run.stderr
    assert "Exact solution" in run.stdout
    assert runs["fresh install cached anything"]  # it did compile: nothing was cached before


def test_a_process_that_compiles_the_kernels_says_so_once(runs):
    outputs = [runs["compiles once"], runs["compiles once, cached"]]
    for out in outputs:
        assert out.returncode == 0, out.stderr
    counts = [(out.stdout + out.stderr).count("compiled its numba kernels") for out in outputs]
    assert counts == [1, 0]
    assert any(runs["compiles once cache"].iterdir())  # numba wrote its cache where it was told
