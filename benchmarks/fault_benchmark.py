"""What a fault costs a study on ``--workers 2``: the lab study timed without a fault, with
one worker killed, and with the client killed and then resumed; every study's rows
compared with a serial (in-process) run's.

Run: python benchmarks/fault_benchmark.py [SECONDS]   (needs the dask extra)

The study: the lab's three cases, ModifiedAStar, RRTConnect and RRTstar, 6 runs of 2 s
(12 tasks on a cluster: each planner on each case, and ModifiedAStar on the paper's
grid). Each fault comes SECONDS (default 20) after the start:

1. serial: ``run_study`` in this process.
2. no fault: ``run_study`` on a new LocalCluster of 2 workers, as ``--workers 2`` runs it.
3. a worker killed: the same, one of the two worker processes killed (SIGKILL) while it
   runs a task (one running RRTstar if there is one: the costliest task to lose); the
   tasks it held at that moment are the tasks run again.
4. the client killed, then resumed: ``gridplan compare ... --workers 2`` killed (SIGKILL),
   then the same command with ``--resume``: the time is both commands' together, and the
   tasks kept and run are what the second prints.

The rows compared: every run's experiment, planner and status; for ModifiedAStar, which is
deterministic, also its expanded nodes, grid cost, path steps and solution length, which
must all equal the serial run's. The times are single runs (each takes minutes), on a
2-core machine that may be shared: read them with the load average printed beside them.
"""

from __future__ import annotations

import os
import re
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from ompl import util as ou

from gridplan_ompl.benchmark import StudyConfig, run_study
from gridplan_ompl.runs.cluster import Cluster, dask_client

PLANNERS = ("ModifiedAStar", "RRTConnect", "RRTstar")
RUNS, TIME_LIMIT = 6, 2.0
DETERMINISTIC = "ModifiedAStar"
COLUMNS = "expanded_nodes, grid_cost, path_steps, solution_length"
KEPT = re.compile(r"^Tasks kept from the unfinished study: (\d+); run now: (\d+)$", re.M)


def config(out: Path, name: str) -> StudyConfig:
    return StudyConfig(name=name, planners=PLANNERS, runs=RUNS, time_limit=TIME_LIMIT, out=out)


def rows(database: Path) -> list[tuple]:
    """Every run: experiment, planner, status, and the deterministic planner's numbers."""
    with sqlite3.connect(database) as db:
        table = db.execute(
            f"SELECT experiments.name, plannerConfigs.name, status, {COLUMNS} "
            "FROM runs JOIN experiments ON runs.experimentid = experiments.id "
            "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id ORDER BY runs.id"
        ).fetchall()
    return [row if row[1] == f"geometric_{DETERMINISTIC}" else row[:3] for row in table]


def differences(database: Path, serial: list[tuple]) -> str:
    """How the study's rows differ from the serial run's."""
    mine = rows(database)
    counts = {p: sum(r[1] == f"geometric_{p}" for r in mine) for p in PLANNERS}
    deterministic = [r for r in mine if r[1] == f"geometric_{DETERMINISTIC}"]
    reference = [r for r in serial if r[1] == f"geometric_{DETERMINISTIC}"]
    changed = sum(a != b for a, b in zip(deterministic, reference, strict=True))
    return (
        f"runs per planner {counts}; {DETERMINISTIC} rows differing from the serial "
        f"run's: {changed} of {len(reference)}"
    )


def load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f} {five:.2f} {fifteen:.2f}"


def timed_worker_kill(out: Path, after: float) -> tuple[float, list[str], Path]:
    """The study on a new LocalCluster whose busy worker is killed ``after`` seconds in."""
    started = time.perf_counter()
    with dask_client(Cluster(workers=2)) as client, ThreadPoolExecutor(1) as pool:
        pids = client.run(os.getpid)
        scheduler = Cluster(scheduler=client.scheduler.address)
        study = pool.submit(run_study, config(out, "worker"), False, scheduler)
        time.sleep(max(0.0, after - (time.perf_counter() - started)))
        keys: list[str] = []
        busy = sorted(
            ((w, keys) for w, keys in client.processing().items() if keys),
            key=lambda held: not any(" RRTstar (" in str(key) for key in held[1]),
        )
        if busy:  # else the study had ended: nothing to kill
            worker, held = busy[0]
            keys = [str(key) for key in held]
            os.kill(pids[worker], signal.SIGKILL)
        result = study.result()
    return time.perf_counter() - started, keys, result.database


def timed_client_kill(out: Path, after: float) -> tuple[float, str, Path]:
    """``gridplan compare --workers 2`` killed ``after`` seconds in, then resumed."""
    command = [
        sys.executable, "-m", "gridplan_ompl.cli", "compare", "--planners", ",".join(PLANNERS),
        "--runs", str(RUNS), "--time-limit", str(TIME_LIMIT), "--out", str(out), "--name",
        "client", "--workers", "2", "--no-progress",
    ]  # fmt: skip
    started = time.perf_counter()
    killed = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(after)
    killed.send_signal(signal.SIGKILL)
    killed.wait()
    resumed = subprocess.run([*command, "--resume"], capture_output=True, text=True, check=True)
    elapsed = time.perf_counter() - started
    match = KEPT.search(resumed.stdout)
    assert match, resumed.stdout
    return elapsed, f"{match[1]} tasks kept, {match[2]} run again", out / "client" / "client.db"


def main() -> None:
    after = float(sys.argv[1]) if len(sys.argv) > 1 else 20.0
    ou.setLogLevel(ou.LOG_ERROR)  # as gridplan compare does, on the workers too
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder)
        print(f"the lab study: {', '.join(PLANNERS)}, {RUNS} runs of {TIME_LIMIT:g} s; {load()}")
        started = time.perf_counter()
        serial = run_study(config(out, "serial"), show_progress=False)
        print(f"1. serial (in-process)      {time.perf_counter() - started:6.1f} s  ({load()})")
        reference = rows(serial.database)
        started = time.perf_counter()
        plain = run_study(config(out, "plain"), show_progress=False, cluster=Cluster(workers=2))
        print(f"2. 2 workers, no fault      {time.perf_counter() - started:6.1f} s  ({load()})")
        print(f"   {differences(plain.database, reference)}")
        elapsed, keys, database = timed_worker_kill(out, after)
        print(f"3. a worker killed at {after:g} s  {elapsed:6.1f} s  ({load()})")
        print(f"   run again: the {len(keys)} task(s) the killed worker held: {keys}")
        print(f"   {differences(database, reference)}")
        elapsed, kept, database = timed_client_kill(out, after)
        print(f"4. client killed at {after:g} s, resumed  {elapsed:6.1f} s in all ({load()})")
        print(f"   {kept}; {differences(database, reference)}")


if __name__ == "__main__":
    main()
