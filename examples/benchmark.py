"""A custom comparison with ompl.tools.Benchmark: the three grid planners and RRTConnect
on case 3, five runs each; writes case3.log and prints each planner's mean time.

``run_benchmark(benchmark, request, robot)`` stands for ``benchmark.benchmark(request)``
and adds our per-run properties to the log: the grid planners' expanded and generated
nodes, grid cost, path steps, validity and search time, and every solved run's trajectory
duration.
"""

from ompl import geometric as og
from ompl import tools as ot

from gridplan_ompl import GridAStar, JumpAStar, ModifiedAStar, load_robot, make_setup
from gridplan_ompl.benchmark import run_benchmark


# --8<-- [start:main]
def main() -> None:
    ss = make_setup(scenario="case3")
    si = ss.getSpaceInformation()
    benchmark = ot.Benchmark(ss, "case3")
    for planner in (GridAStar(si), ModifiedAStar(si), JumpAStar(si), og.RRTConnect(si)):
        benchmark.addPlanner(planner)
    request = ot.Request(2.0, 1024.0, 5)  # seconds per run, MB, runs
    request.displayProgress = False
    request.saveConsoleOutput = False
    run_benchmark(benchmark, request, robot=load_robot())
    benchmark.saveResultsToFile("case3.log")  # then: ompl.tools.readBenchmarkLog(db, [log], False)

    for planner in benchmark.getRecordedExperimentData().planners:
        times = [float(run["time REAL"]) for run in planner.runs]
        line = f"{planner.name}: mean time {sum(times) / len(times):.4f} s over {len(times)} runs"
        if "expanded nodes INTEGER" in planner.runs[0]:
            line += f", {planner.runs[0]['expanded nodes INTEGER']} expanded nodes"
        print(line)


# --8<-- [end:main]

if __name__ == "__main__":
    main()
