"""Planned lab trajectories driven in MuJoCo (real OMPL, FCL, TOPP-RA and MuJoCo), and
``gridplan simulate`` end to end."""

from __future__ import annotations

import dataclasses
import json
import re

import matplotlib.image
import numpy as np
import pytest
import trimesh
from ompl import geometric as og

from gridplan_ompl import (
    CollisionModel,
    JumpAStar,
    load_scenarios,
    make_setup,
    time_parameterize,
)
from gridplan_ompl.cli import main
from gridplan_ompl.simulation import planned_clearance, simulate_trajectory

from ..support.maps import write_room_stl

# What the planner keeps between the robot and the lab, so that a real run has room.
SAFETY_MARGIN = 0.05
GOAL_TOLERANCE = 0.05


def _plan(case: str, robot, world, planning_robot=None):
    ss = make_setup(scenario=case, world=world, robot=robot, safety_margin=SAFETY_MARGIN)
    si = ss.getSpaceInformation()
    ss.setPlanner(JumpAStar(si, resolution=0.05))
    ss.solve(10.0)
    assert ss.haveExactSolutionPath()
    path = ss.getSolutionPath()
    og.PathSimplifier(si).simplifyMax(path)
    return time_parameterize(path, planning_robot or robot, mode="smooth", si=si)


@pytest.fixture(scope="module", params=["case2", "case3"])
def planned(request, turtlebot, lab_world):
    trajectory = _plan(request.param, turtlebot, lab_world)
    return request.param, trajectory, planned_clearance(trajectory, lab_world, turtlebot)


@pytest.fixture(scope="module")
def runs(planned, turtlebot, lab_world):
    """The planned trajectory driven by each controller."""
    _, trajectory, _ = planned
    return {
        controller: simulate_trajectory(trajectory, lab_world, turtlebot, controller)
        for controller in ("tracking", "open-loop")
    }


def _problems(result, clearance: float) -> list[str]:
    """Why a run did not execute its plan: contacts, a final position off the goal, or a
    deviation beyond the room the plan left."""
    problems = []
    if result.contacts:
        problems.append(f"{len(result.contacts)} contacts, first {result.contacts[0]}")
    if result.deviation.final_position > GOAL_TOLERANCE:
        problems.append(f"final position {result.deviation.final_position:.3f} m off")
    if result.deviation.max >= clearance:
        problems.append(f"deviation {result.deviation.max:.3f} m >= clearance {clearance:.3f} m")
    return problems


def test_the_plan_leaves_the_safety_margin_as_clearance(planned, lab_world, turtlebot):
    case, trajectory, clearance = planned
    # Between samples 7 mm apart the clearance can dip 3.5 mm below the sampled minimum.
    assert SAFETY_MARGIN - 0.004 < clearance < SAFETY_MARGIN + 0.01, case
    inflated = CollisionModel(lab_world.mesh, turtlebot, SAFETY_MARGIN - 0.001)
    samples = trajectory.sample(0.001)
    assert inflated.are_valid(np.column_stack([samples.x, samples.y])).all(), case


def test_tracking_executes_the_plan(planned, runs):
    case, _, clearance = planned
    result = runs["tracking"]
    assert _problems(result, clearance) == [], case
    assert abs(result.deviation.final_heading) < 0.02, case


def _distances_to_polyline(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    lengths = np.maximum(np.einsum("kd,kd->k", ab, ab), 1e-18)
    out = np.empty(len(points))
    for i, p in enumerate(points):
        t = np.clip(np.einsum("kd,kd->k", p - a, ab) / lengths, 0, 1)
        out[i] = np.linalg.norm(a + t[:, None] * ab - p, axis=1).min()
    return out


def test_open_loop_is_reported_as_it_ran(planned, runs):
    """Whatever the open-loop drift is, the reported figures are the run's."""
    case, trajectory, _ = planned
    result = runs["open-loop"]
    executed = result.executed
    planned_path = trajectory.sample(0.01)
    polyline = np.column_stack([planned_path.x, planned_path.y])
    distances = _distances_to_polyline(np.column_stack([executed.x, executed.y]), polyline)
    assert result.deviation.max == pytest.approx(distances.max(), abs=5e-4), case
    assert result.deviation.rms == pytest.approx(np.sqrt(np.mean(distances**2)), abs=5e-4)
    end = trajectory.at(trajectory.duration)
    final = np.hypot(executed.x[-1] - end.x, executed.y[-1] - end.y)
    assert result.deviation.final_position == pytest.approx(final, abs=1e-9)
    assert executed.t[-1] == pytest.approx(trajectory.duration + 1.0, abs=0.011)
    # Open loop has no feedback: what the tyres and servos lose is never made up.
    tracked = runs["tracking"].deviation.final_position
    assert result.deviation.final_position > 5 * tracked, case


@pytest.fixture(scope="module")
def too_fast(turtlebot, lab_world):
    """Case 3 timed for a robot with ten times the TurtleBot2's limits."""
    fast = dataclasses.replace(
        turtlebot,
        max_linear_speed=10 * turtlebot.max_linear_speed,
        max_angular_speed=10 * turtlebot.max_angular_speed,
        max_wheel_speed=10 * turtlebot.max_wheel_speed,
        max_wheel_acceleration=10 * turtlebot.max_wheel_acceleration,
    )
    trajectory = _plan("case3", turtlebot, lab_world, planning_robot=fast)
    return trajectory, planned_clearance(trajectory, lab_world, turtlebot)


@pytest.mark.parametrize("controller", ["open-loop", "tracking"])
def test_ten_times_the_limits_cannot_be_executed(controller, too_fast, turtlebot, lab_world):
    """The trajectory commands about ten times what the wheels can do, and fails the same
    checks the feasible runs pass: the check can fail."""
    trajectory, clearance = too_fast
    samples = trajectory.sample(0.01)
    wheel_speed = np.maximum(np.abs(samples.wheel_left), np.abs(samples.wheel_right))
    # (the simplified path is random: its peak lies between about 7x and 10x)
    assert wheel_speed.max() > 5 * turtlebot.max_wheel_speed
    result = simulate_trajectory(trajectory, lab_world, turtlebot, controller)
    problems = _problems(result, clearance)
    assert problems, result.deviation
    assert result.deviation.final_position > 1.0 or result.contacts


def test_cli_simulates_a_case_and_writes_consistent_files(tmp_path, capsys):
    out = tmp_path / "sim"
    options = ["--objective", "clearance:0.6,3", "--weight", "1.5"]
    assert main(["simulate", "--case", "case3", *options, "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "JumpAStar, tracking" in printed and "0 contacts" in printed
    assert sorted(p.name for p in out.iterdir()) == [
        "executed.csv",
        "simulate.json",
        "simulate.png",
    ]
    report = json.loads((out / "simulate.json").read_text())
    table = np.loadtxt(out / "executed.csv", delimiter=",", skiprows=1)
    assert (out / "executed.csv").read_text().splitlines()[0] == "t,x,y,theta,v,omega"
    t, x, y, theta = table[:, 0], table[:, 1], table[:, 2], table[:, 3]
    assert report["final_pose"] == {"x": x[-1], "y": y[-1], "theta": theta[-1]}
    assert report["simulated_time"] == pytest.approx(t[-1])
    assert report["real_time_factor"] == pytest.approx(t[-1] / report["wall_time"])
    assert report["contact_count"] == len(report["contacts"]) == 0
    start, goal = load_scenarios()["case3"]
    assert report["start"] == list(start) and report["goal"] == list(goal)
    assert (report["objective"], report["weight"]) == ("clearance:0.6,3", 1.5)
    final_error = np.hypot(x[-1] - goal[0], y[-1] - goal[1])
    # From positions written to 0.1 mm.
    assert final_error == pytest.approx(report["final_error"]["position"], abs=1e-4)
    assert report["deviation"]["max"] < report["planned_clearance"]
    assert report["controller"]["citation"].startswith("Y. Kanayama")
    image = matplotlib.image.imread(out / "simulate.png")
    assert image.shape[0] > 400 and image.shape[1] > 600


def _one_line_error(capsys, argv: list[str]) -> str:
    status = main(argv)
    error = capsys.readouterr().err
    assert status == 2, error
    assert error.count("\n") == 1 and "Traceback" not in error, error
    return error


def test_cli_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys, turtlebot):
    out = tmp_path / "sim"
    ring = tmp_path / "ring.stl"
    trimesh.creation.annulus(r_min=0.5, r_max=1.0, height=0.5).apply_translation(
        [2, 2, 0.25]
    ).export(ring)
    no_wheels = tmp_path / "no_wheels.urdf"
    no_wheels.write_text(turtlebot.source.read_text().replace('type="continuous"', 'type="fixed"'))
    cases = {
        "not convex": ["--world", str(ring), "--start", "0.2,0.2", "--goal", "3.8,0.2"],
        "exactly two continuous wheel joints": ["--robot", str(no_wheels), "--case", "case2"],
        "start .* is in collision": ["--case", "case1"],
        "unknown planner 'Dijkstra'": ["--case", "case2", "--planner", "Dijkstra"],
        "unknown controller 'pid'": ["--case", "case2", "--controller", "pid"],
        "give --start X,Y and --goal X,Y, or --case NAME": ["--start", "1,1"],
        "--goal .* must be an \\(x, y\\) pair": ["--start", "1.6,7.3", "--goal", "1.6"],
        "goal \\(20, 1\\) lies outside the world": ["--start", "1.6,7.3", "--goal", "20,1"],
        "--safety-margin": ["--case", "case2", "--safety-margin", "-1"],
    }
    for message, argv in cases.items():
        error = _one_line_error(capsys, ["simulate", *argv, "--out", str(out)])
        assert re.search(message, error), (message, error)
        assert not out.exists()
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    error = _one_line_error(capsys, ["simulate", "--case", "case3", "--out", str(out)])
    assert "already exists" in error and (out / "keep.txt").read_text() == "mine"


def test_cli_simulates_in_a_world_file_of_its_own(tmp_path, capsys):
    """A 4 m x 3 m room with a box in the middle, from an STL file."""
    world_file = write_room_stl(tmp_path / "room.stl")
    out = tmp_path / "sim"
    argv = ["simulate", "--world", str(world_file), "--start", "0.6,0.6", "--goal", "3.4,2.4"]
    assert main([*argv, "--out", str(out)]) == 0, capsys.readouterr().err
    report = json.loads((out / "simulate.json").read_text())
    assert report["world"] == str(world_file)
    assert report["contact_count"] == 0
    assert report["final_error"]["position"] < GOAL_TOLERANCE
    assert report["deviation"]["max"] < report["planned_clearance"]
