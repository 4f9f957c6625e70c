"""Issue 23's figure: one ``ompl.tools.Benchmark`` of the five grid planners on a user's
checker that is a plain Python callable (here one wrapping our FCL checker of the lab, so
that its answers are the lab's), case 2 at 5 cm, one run each: the checker's calls and
the wall time.

Run: python benchmarks/callable_checker_benchmark.py [--baseline DIR]
``--baseline DIR`` runs the same Benchmark with a second checkout of the package (e.g.
``git worktree add DIR <commit>``) in the same run: each figure is then "before -> after".
Each version runs in a fresh process with the disk cache of grids off.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from speed_benchmark import Versions, joined

PLANNERS = ("GridAStar", "ModifiedAStar", "JumpAStar", "JumpPointSearch", "ThetaStar")

BENCHMARK = """
import json, sys, time
from ompl import tools as ot, util as ou
ou.setLogLevel(ou.LOG_WARN)
import gridplan_ompl
from gridplan_ompl import make_setup

names, resolution = sys.argv[1].split(","), float(sys.argv[2])
ss = make_setup(scenario="case2")
ours = ss.getSpaceInformation().getStateValidityChecker()
calls = 0

def is_valid(state):
    global calls
    calls += 1
    return ours.isValid(state)

ss.setStateValidityChecker(is_valid)
si = ss.getSpaceInformation()
benchmark = ot.Benchmark(ss, "callable checker")
for name in names:
    benchmark.addPlanner(getattr(gridplan_ompl, name)(si, resolution=resolution))
asked = {}

def after_run(planner, run):
    asked[planner.getName()] = calls - sum(asked.values())

benchmark.setPostRunEvent(after_run)
request = ot.Request(120.0, 8192.0, 1)
request.displayProgress = False
request.saveConsoleOutput = False
started = time.perf_counter()
benchmark.benchmark(request)
wall = time.perf_counter() - started
# The log names a planner geometric_<name>.
runs = {p.name.split("_", 1)[1]: p.runs[0] for p in benchmark.getRecordedExperimentData().planners}
print(json.dumps({
    "calls": calls,
    "asked": asked,
    "wall": wall,
    "times": {name: float(run["time REAL"]) for name, run in runs.items()},
    "solved": all(run["solved BOOLEAN"] == "1" for run in runs.values()),
}))
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", type=Path, help="a second checkout, measured beside this")
    parser.add_argument("--resolution", type=float, default=0.05)
    args = parser.parse_args()
    versions = Versions(args.baseline)
    results = [
        json.loads(line)
        for line, _wall in versions.run(BENCHMARK, ",".join(PLANNERS), str(args.resolution))
    ]
    print(f"{' -> '.join(versions.labels)}: case 2, {args.resolution} m, {len(PLANNERS)} planners")
    print(f"checker calls: {joined([r['calls'] for r in results], ',')}")
    print(f"Benchmark wall time (s): {joined([r['wall'] for r in results], '.1f')}")
    print(f"every run solved: {' -> '.join(str(r['solved']) for r in results)}")
    for name in PLANNERS:
        times = [r["times"][name] for r in results]
        asked = [r["asked"][name] for r in results]
        print(f"  {name}: {joined(asked, ',')} calls, {joined(times, '.2f')} s")


if __name__ == "__main__":
    main()
