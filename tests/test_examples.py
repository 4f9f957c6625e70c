"""The examples the documentation includes run and do what their pages say: a plain OMPL
script with its own checker, a ROS map to a trajectory, objectives and goals."""

from __future__ import annotations

import csv
import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _example(name: str):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_own_checker_plans_with_a_plain_function_and_the_second_planner_reuses_its_answers():
    """Run as its page says, in a process of its own: the grids kept for OMPL's wrapper of
    the function are let go at exit, so nanobind reports no leak."""
    run = subprocess.run(
        [sys.executable, str(EXAMPLES / "own_checker.py")],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert "leak" not in run.stderr + run.stdout
    lines = run.stdout.splitlines()
    found = [
        re.fullmatch(
            r"(\w+): Exact solution, ([\d.]+) m in (\d+) states; (\d+) nodes expanded, "
            r"(\d+) checker calls",
            line,
        )
        for line in lines
        if not line.startswith("Info:")
    ]
    assert len(found) == 2 and all(found)
    (first, length_a, _, _, calls_a), (second, length_b, states_b, _, calls_b) = (
        match.groups() for match in found
    )
    assert (first, second) == ("JumpAStar", "ThetaStar")
    # The straight line from (0.5, 0.5) to (9.5, 5.5) is the shortest possible.
    assert float(length_b) <= float(length_a) and float(length_b) >= (9**2 + 5**2) ** 0.5
    assert int(calls_a) > 0 and int(calls_b) < int(calls_a) / 10  # the shared grid
    assert int(states_b) < 10  # any-angle: a few segments


def test_own_map_plans_on_the_depot_map_and_writes_a_trajectory_within_the_limits(tmp_path):
    out = tmp_path / "trajectory.csv"
    duration = _example("own_map").main(out=out)
    rows = list(csv.DictReader(line for line in out.read_text().splitlines() if line[0] != "#"))
    first, last = rows[0], rows[-1]
    assert (float(first["x"]), float(first["y"])) == (2.0, 8.0)
    assert (float(last["x"]), float(last["y"])) == pytest.approx((22.2, 4.4), abs=1e-4)
    assert float(last["t"]) == pytest.approx(duration, abs=1e-6) and duration > 20.0
    assert float(first["v"]) == 0.0 and float(last["v"]) == pytest.approx(0.0, abs=1e-3)


def test_objectives_and_goals_as_their_guide_tells_them(capsys):
    _example("objectives_and_goals").main()
    found = dict(
        (label.strip(), (float(length), float(cost), int(expanded)))
        for label, length, cost, expanded in re.findall(
            r"^(.+?): +Exact solution, length ([\d.]+) m, cost ([\d.]+), (\d+) nodes expanded$",
            capsys.readouterr().out,
            re.M,
        )
    )
    plain, clearance, both = found["path length"], found["clearance"], found["length + clearance"]
    weighted = found["weight 2"]
    assert plain[1] == pytest.approx(plain[0])  # no objective: the cost is the length
    assert clearance[0] > plain[0] and clearance[1] > clearance[0]  # a detour, weighed
    assert both[1] > both[0]
    assert weighted[1] <= 2.0 * plain[1] and weighted[2] < plain[2]
    assert found["threshold 0.5 m"][0] < plain[0]
    assert found["two goal states"][0] < plain[0] and found["goal region"][0] < plain[0]
