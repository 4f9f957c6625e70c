"""Planned trajectories driven in MuJoCo: per case, planner and controller, the deviation
from the planned path, the final errors, the contacts with the lab, the plan's clearance
and the real-time factor (simulated seconds per wall-clock second).

Each planner's path is simplified and time-parameterised (smooth) once per case and run,
and the same trajectory is driven open loop and with the tracking controller.

Run: python benchmarks/simulation_benchmark.py [--safety-margin 0.05]
"""

from __future__ import annotations

import argparse

from ompl import geometric as og
from ompl import util as ou

from gridplan_ompl import load_robot, load_world, make_setup, time_parameterize
from gridplan_ompl.planners.registry import grid_planners, make_planner
from gridplan_ompl.simulation import build_model, planned_clearance, simulate_trajectory

CASES = ("case2", "case3")
CONTROLLERS = ("open-loop", "tracking")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--safety-margin", type=float, default=0.05)
    args = parser.parse_args()
    ou.setLogLevel(ou.LOG_WARN)
    world, robot = load_world(), load_robot()
    scene = build_model(world, robot)
    print(f"safety margin {args.safety_margin} m; lengths in cm, headings in mrad\n")
    print(
        "| case | planner | duration (s) | clearance | controller | max dev | RMS dev "
        "| final pos | final heading | contacts | real-time factor |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for case in CASES:
        for name in grid_planners():
            ss = make_setup(
                scenario=case, world=world, robot=robot, safety_margin=args.safety_margin
            )
            si = ss.getSpaceInformation()
            ss.setPlanner(make_planner(name, si, 0.05))
            ss.solve(5.0)
            path = ss.getSolutionPath()
            og.PathSimplifier(si).simplifyMax(path)
            trajectory = time_parameterize(path, robot, mode="smooth", si=si)
            clearance = planned_clearance(trajectory, world, robot)
            for controller in CONTROLLERS:
                result = simulate_trajectory(trajectory, world, robot, controller, scene=scene)
                deviation = result.deviation
                print(
                    f"| {case} | {name} | {trajectory.duration:.2f} | {clearance * 100:.2f} "
                    f"| {controller} | {deviation.max * 100:.2f} | {deviation.rms * 100:.2f} "
                    f"| {deviation.final_position * 100:.2f} "
                    f"| {deviation.final_heading * 1000:+.2f} | {len(result.contacts)} "
                    f"| {result.real_time_factor:.0f} |"
                )


if __name__ == "__main__":
    main()
