"""``--workers 2`` against one process: the shared MovingAI maps, a study, and the cost of a task.

Run: python benchmarks/dask_benchmark.py   (needs the dask extra: pip install '.[dask]')

1. The full ``gridplan movingai`` run of each shipped MovingAI scenario file (ModifiedAStar),
   as a user types it, in one process and with ``--workers 2`` (which starts and stops a
   LocalCluster of two worker processes): wall times of the whole command, best of N, the
   two taken in turn; the ratio is ``--workers 2`` / in-process.
2. The same queries from Python on a cluster already running (``solve_queries`` with a
   ``cluster`` against without): what the split costs once the cluster's start is paid.
3. A study whose runs take their whole time limit (OMPL's planners on two lab cases), in
   one process and with ``--workers 2``: the work that does gain from the workers.
4. The overhead of one task: a trivial task's round trip through ``run_tasks`` one at a
   time, and per task when many are submitted at once.

On a 2-core machine shared with other work, two workers have two cores at best.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ompl import util as ou
from timing import best_of_interleaved

from gridplan_ompl.runs.cluster import Cluster, Task, dask_client, run_tasks
from gridplan_ompl.runs.queries import solve_queries
from gridplan_ompl.world import load_movingai_map, load_movingai_queries

MAPS = Path(__file__).resolve().parent.parent / "tests" / "data" / "movingai"
GRIDPLAN = [sys.executable, "-m", "gridplan_ompl.cli"]
REPEATS = 3
STUDY = ["--cases", "case2,case3", "--planners", "RRTConnect,RRTstar,PRMstar,kBITstar",
         "--runs", "3", "--time-limit", "2", "--no-progress", "--name", "timed"]  # fmt: skip
ROUND_TRIPS = 200
CONNECTIONS = 20


def command(args: list[str]) -> None:
    subprocess.run([*GRIDPLAN, *args], check=True, capture_output=True)


def trivial(index: int) -> int:
    return index


def movingai_commands() -> None:
    print("1. gridplan movingai FILE.scen (ModifiedAStar), the whole command:")
    total = {"in-process": 0.0, "--workers 2": 0.0}
    for name in ("arena", "den312d"):
        scen = str(MAPS / f"{name}.map.scen")
        best = best_of_interleaved(
            REPEATS,
            {
                "in-process": lambda scen=scen: command(["movingai", scen]),
                "--workers 2": lambda scen=scen: command(["movingai", scen, "--workers", "2"]),
            },
        )
        for kind, seconds in best.items():
            total[kind] += seconds
        print(
            f"   {name:8s} in-process {best['in-process']:6.2f} s, --workers 2 "
            f"{best['--workers 2']:6.2f} s: ratio {best['--workers 2'] / best['in-process']:.2f}"
        )
    print(
        f"   both     in-process {total['in-process']:6.2f} s, --workers 2 "
        f"{total['--workers 2']:6.2f} s: ratio {total['--workers 2'] / total['in-process']:.2f}"
    )


def movingai_in_python(cluster: Cluster) -> None:
    print("2. the same queries from Python, the cluster already running:")
    for name in ("arena", "den312d"):
        world = load_movingai_map(MAPS / f"{name}.map")
        queries = load_movingai_queries(MAPS / f"{name}.map.scen")
        best = best_of_interleaved(
            REPEATS,
            {
                "local": lambda w=world, q=queries: solve_queries(w, q, "ModifiedAStar", 30.0),
                "cluster": lambda w=world, q=queries: solve_queries(
                    w, q, "ModifiedAStar", 30.0, cluster=cluster
                ),
            },
        )
        local, cluster_time = best["local"], best["cluster"]
        print(
            f"   {name:8s} {len(queries)} queries: one process {local * 1e3:7.1f} ms, "
            f"2 workers {cluster_time * 1e3:7.1f} ms: ratio {cluster_time / local:.2f}"
        )


def study_commands() -> None:
    print("3. gridplan compare of OMPL's four planners on case2 and case3 (3 runs of 2 s):")
    with tempfile.TemporaryDirectory() as out:
        args = ["compare", *STUDY, "--out", out, "--force"]
        best = best_of_interleaved(
            1,
            {
                "in-process": lambda: command(args),
                "--workers 2": lambda: command([*args, "--workers", "2"]),
            },
        )
    print(
        f"   in-process {best['in-process']:6.2f} s, --workers 2 {best['--workers 2']:6.2f} s: "
        f"ratio {best['--workers 2'] / best['in-process']:.2f}"
    )


def task_overhead(cluster: Cluster) -> None:
    print("4. a trivial task:")
    started = time.perf_counter()
    for _ in range(CONNECTIONS):
        with dask_client(cluster):
            pass
    connect = (time.perf_counter() - started) / CONNECTIONS
    with dask_client(cluster) as client:
        run_tasks(client, [Task("warm-up", trivial, (0,))])
        started = time.perf_counter()
        for index in range(ROUND_TRIPS):
            run_tasks(client, [Task(f"trivial {index}", trivial, (index,))])
        one_at_a_time = (time.perf_counter() - started) / ROUND_TRIPS
        started = time.perf_counter()
        tasks = [Task(f"trivial {index}", trivial, (index,)) for index in range(ROUND_TRIPS)]
        assert run_tasks(client, tasks) == list(range(ROUND_TRIPS))
        at_once = (time.perf_counter() - started) / ROUND_TRIPS
    print(f"   connecting to the running scheduler: {connect * 1e3:.1f} ms (once per command)")
    print(f"   round trip, one at a time: {one_at_a_time * 1e3:.2f} ms per task")
    print(f"   {ROUND_TRIPS} submitted at once:     {at_once * 1e3:.2f} ms per task")


def load() -> str:
    return ", ".join(f"{value:.1f}" for value in os.getloadavg())


def main() -> None:
    ou.setLogLevel(ou.LOG_ERROR)
    print(f"Best of {REPEATS} (the study: of 1), each pair taken in turn; load {load()}.")
    movingai_commands()
    with dask_client(Cluster(workers=2)) as client:
        running = Cluster(scheduler=client.scheduler.address)
        movingai_in_python(running)
        task_overhead(running)
    study_commands()
    print(f"Load average (1, 5, 15 min) at the end: {load()}")


if __name__ == "__main__":
    main()
