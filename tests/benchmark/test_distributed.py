"""`gridplan compare` and `gridplan movingai` on Dask: the same results as in-process (all
but the times), logs OMPL reads, failures in one line, Ctrl-C and no process left behind;
and real faults: a worker killed mid-task, a task that crashes every worker it runs on, a
killed `gridplan compare`, a lost scheduler, each resumed. Real OMPL in real worker
processes: one LocalCluster of two workers, started as ``--workers 2`` starts it, serves
the module through its scheduler's address."""

from __future__ import annotations

import contextlib
import csv
import functools
import json
import os
import re
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np
import psutil
import pytest

from gridplan_ompl.benchmark import StudyConfig, run_study
from gridplan_ompl.benchmark.logs import with_status_names
from gridplan_ompl.benchmark.study import Experiment, run_experiment_task
from gridplan_ompl.cli import main
from gridplan_ompl.errors import GridplanInputError, GridplanTaskError
from gridplan_ompl.planners import ModifiedAStar
from gridplan_ompl.planners.registry import PlannerEntry, register, unregister
from gridplan_ompl.runs import cluster as cluster_module
from gridplan_ompl.runs.cluster import (
    ALLOWED_FAILURES,
    Cluster,
    Task,
    dask_client,
    run_tasks,
)
from gridplan_ompl.runs.queries import CHUNK_QUERIES, solve_queries
from gridplan_ompl.runs.staging import unfinished_results
from gridplan_ompl.world import load_movingai_map, load_movingai_queries, load_scenarios

from ..support.data import MOVINGAI
from ..support.faults import PlannerOnWorkers, crash, grid_a_star_named_crash
from ..support.terminal import gridplan_in_terminal

PLANNERS = ("ModifiedAStar", "JumpAStar")
# Run properties that do not depend on timing or on OMPL's random path simplification.
RESULT_COLUMNS = (
    "status", "solved", "approximate_solution", "correct_solution", "expanded_nodes",
    "generated_nodes", "graph_states", "grid_cost", "path_steps", "solution_length",
    "solution_segments",
)  # fmt: skip
NUMBER = re.compile(r"[-+]?(0x[0-9a-f]+|\d+(\.\d*)?(e[-+]?\d+)?)")
# A map the fault tests plan on: loaded and checked in no time, so their time goes to
# the faults; its scenarios are named by line.
ARENA = {"world": MOVINGAI / "arena.map", "scenarios": MOVINGAI / "arena.map.scen"}
# The study the fault tests break: a deterministic grid planner and RRTstar, which plans
# for its whole second, on two queries (2 experiments in-process, 4 tasks on a cluster).
FAULTS = {
    "name": "faults", "cases": ("2", "3"), "planners": ("ModifiedAStar", "RRTstar"),
    "runs": 1, "time_limit": 1.0, **ARENA,
}  # fmt: skip


@pytest.fixture(scope="module")
def client():
    with dask_client(Cluster(workers=2)) as client:
        yield client


@pytest.fixture(scope="module")
def scheduler(client) -> Cluster:
    return Cluster(scheduler=client.scheduler.address)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """The FAULTS study run in this process, without a fault."""
    return run_study(StudyConfig(out=tmp_path_factory.mktemp("serial"), **FAULTS), False)


def _config(out: Path, **options) -> StudyConfig:
    """Two lab cases, two grid planners, two runs each; a time limit no run comes near (each
    task's first run builds its validity grid)."""
    settings = {"cases": ("case2", "case3"), "planners": PLANNERS, "runs": 2, "time_limit": 60.0}
    return StudyConfig(name="small", out=out, **(settings | options))


def _results(database: Path) -> list[tuple]:
    """Every run's experiment, planner and RESULT_COLUMNS, in the database's order."""
    with sqlite3.connect(database) as db:
        return db.execute(
            "SELECT experiments.name, experiments.scenario, experiments.grid_resolution, "
            "experiments.paper_grid, experiments.runcount, experiments.timelimit, "
            f"plannerConfigs.name, plannerConfigs.settings, {', '.join(RESULT_COLUMNS)} "
            "FROM runs JOIN experiments ON runs.experimentid = experiments.id "
            "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id ORDER BY runs.id"
        ).fetchall()


def _assert_rows_as_serial(study, serial) -> None:
    """``study`` has the serial study's files, ModifiedAStar's rows all equal to its, and
    RRTstar's runs every one (their numbers depend on timing and on the random seed)."""
    assert sorted(p.name for p in study.folder.iterdir()) == sorted(
        p.name for p in serial.folder.iterdir()
    )
    rows, reference = _results(study.database), _results(serial.database)
    planner = 6  # the column of the planner's name

    def of(planner_name: str, table: list[tuple]) -> list[tuple]:
        return [row for row in table if row[planner] == f"geometric_{planner_name}"]

    assert len(of("ModifiedAStar", rows)) == 2  # 2 cases x 1 run
    assert of("ModifiedAStar", rows) == of("ModifiedAStar", reference)
    assert [row[: planner + 1] for row in of("RRTstar", rows)] == [
        row[: planner + 1] for row in of("RRTstar", reference)
    ]
    assert len(of("RRTstar", rows)) == 2


def _rrtstar(keys: list) -> bool:
    """Is one of these task keys an RRTstar task's?"""
    return any(" RRTstar (" in str(key) for key in keys)


def _shape(log: Path) -> list[str]:
    """The log's lines with every number (times, seeds, dates, addresses) as ``#``."""
    return [NUMBER.sub("#", line) for line in log.read_text().splitlines()]


@contextlib.contextmanager
def _port_nothing_listens_on() -> Iterator[int]:
    """A loopback port, bound but not listening (connections to it are refused) while the
    block lasts."""
    with socket.socket() as bound:
        bound.bind(("127.0.0.1", 0))
        yield bound.getsockname()[1]


def _children() -> set[int]:
    return {child.pid for child in psutil.Process().children(recursive=True)}


def _processes_left(session: int, polls: int = 100) -> list[psutil.Process]:
    """The processes of ``session`` (a command started in a session of its own, now ended)
    still alive after ``polls`` looks 0.1 s apart: multiprocessing's resource tracker, for
    one, can only notice that the command ended once it has."""
    for _ in range(polls):
        alive = []
        for process in psutil.process_iter():
            with contextlib.suppress(ProcessLookupError, psutil.NoSuchProcess):
                if os.getsid(process.pid) == session and process.status() != "zombie":
                    alive.append(process)
        if not alive:
            break
        time.sleep(0.1)
    return alive


def test_a_study_on_the_cluster_has_the_in_process_results_logs_and_figures(scheduler, tmp_path):
    local = run_study(_config(tmp_path / "local"), show_progress=False)
    remote = run_study(_config(tmp_path / "dask"), show_progress=False, cluster=scheduler)
    assert sorted(p.name for p in remote.folder.iterdir()) == sorted(
        p.name for p in local.folder.iterdir()
    )
    assert [log.name for log in remote.logs] == [log.name for log in local.logs]
    # 2 cases x (2 planners on the study's grid + 2 on the paper's) x 2 runs.
    results = _results(remote.database)
    assert len(results) == 2 * 4 * 2
    assert results == _results(local.database)
    solved = [row for row in results if row[8 + RESULT_COLUMNS.index("solved")] == 1]
    assert len(solved) == len(results)
    # Each merged log is line for line the one Benchmark of both planners writes, all but
    # its numbers; and OMPL's reader reads it (it made the database).
    for mine, theirs in zip(remote.logs, local.logs, strict=True):
        assert _shape(mine) == _shape(theirs)
        assert mine.read_text().count("\n.\n") == len(PLANNERS)
    # The expanded cells and grid paths came back from the workers unchanged.
    for figure in ("expanded_case2.png", "expanded_case3.png"):
        assert (remote.folder / figure).read_bytes() == (local.folder / figure).read_bytes()


def test_movingai_queries_on_the_cluster_find_what_one_process_finds(scheduler):
    map_file = MOVINGAI / "arena.map"
    queries = load_movingai_queries(MOVINGAI / "arena.map.scen")
    world = load_movingai_map(map_file)
    local = solve_queries(world, queries, "ModifiedAStar", 10.0)
    remote = solve_queries(world, queries, "ModifiedAStar", 10.0, cluster=scheduler)
    assert len(remote) == len(local) == len(queries)
    for mine, theirs in zip(remote, local, strict=True):
        assert (mine.status, mine.solved, mine.expanded) == (
            theirs.status, theirs.solved, theirs.expanded,
        )  # fmt: skip
        assert mine.length == theirs.length
        np.testing.assert_array_equal(mine.path, theirs.path)
    assert all(q.matches(r.length) for q, r in zip(queries, remote, strict=True))


def test_a_task_with_a_planner_the_worker_does_not_know_fails_in_one_line(client, tmp_path):
    experiment = Experiment(load_scenarios()["case3"], ("NoSuchPlanner",), 0.05, False, True)
    task = Task("case3 NoSuchPlanner", run_experiment_task, (_config(tmp_path), experiment))
    with pytest.raises(GridplanTaskError) as raised:
        run_tasks(client, [task])
    message = str(raised.value)
    assert message.startswith(
        "task 'case3 NoSuchPlanner' failed: unknown planner 'NoSuchPlanner'; choose one of"
    )
    assert re.search(r"\(on worker tcp://127\.0\.0\.1:\d+\)$", message)
    assert "\n" not in message


def test_a_study_whose_workers_lack_a_planner_reports_every_task_and_writes_nothing(
    scheduler, tmp_path
):
    # Known to this process only, as a planner of a newer version of the package would be.
    register(PlannerEntry("LocalAStar", ModifiedAStar, grid=True))
    config = _config(tmp_path, cases=("case3",), planners=("ModifiedAStar", "LocalAStar"))
    try:
        with pytest.raises(GridplanTaskError) as raised:
            run_study(config, show_progress=False, cluster=scheduler)
    finally:
        unregister("LocalAStar")
    # Each worker checks the study's planners: every task failed, and each is named.
    assert re.fullmatch(
        r"task 'case3 ModifiedAStar' failed: unknown planner\(s\) LocalAStar; known planners: "
        r".* \(on worker tcp://127\.0\.0\.1:\d+\) \(2 more failed: 'case3 LocalAStar', "
        r"'case3-paper-grid ModifiedAStar'\)",
        str(raised.value),
    )
    assert list(tmp_path.iterdir()) == []  # neither the study folder nor its staging


def test_a_worker_killed_mid_task_costs_only_that_task(client, scheduler, serial, tmp_path):
    workers = client.run(os.getpid)
    config = StudyConfig(out=tmp_path, **FAULTS)
    with ThreadPoolExecutor(1) as pool:
        study = pool.submit(run_study, config, False, scheduler)
        for _ in range(300):  # looks 0.1 s apart, so a task that never starts fails
            planning = [w for w, keys in client.processing().items() if _rrtstar(keys)]
            if planning or study.done():
                break
            time.sleep(0.1)
        assert planning and not study.done()
        time.sleep(0.2)  # into the task: it loads the lab, then plans for a second
        assert _rrtstar(client.processing()[planning[0]])
        os.kill(workers[planning[0]], signal.SIGKILL)
        result = study.result(timeout=120)
    # The killed task ran again on another worker, and nothing else was lost.
    assert (result.kept, result.ran) == (0, 4)
    _assert_rows_as_serial(result, serial)
    client.wait_for_workers(2, timeout=30)  # the nanny starts a new one


def test_a_task_that_crashes_every_worker_is_reported_and_the_rest_kept(
    client, scheduler, tmp_path
):
    crashes = tmp_path / "crashes"
    crashing = functools.partial(crash, crashes)
    # The study's names are checked here; the planner is made on the workers.
    register(PlannerEntry("Crash", crashing, grid=True))
    config = _config(tmp_path, cases=("2",), planners=("JumpAStar", "Crash"), runs=1, **ARENA)
    client.register_plugin(PlannerOnWorkers("Crash", crashing))
    try:
        with pytest.raises(GridplanTaskError) as raised:
            run_study(config, show_progress=False, cluster=scheduler)
        # The same study once Crash plans: only its task is missing.
        client.register_plugin(PlannerOnWorkers("Crash", grid_a_star_named_crash))
        register(PlannerEntry("Crash", grid_a_star_named_crash, grid=True))
        resumed = run_study(replace(config, resume=True), show_progress=False, cluster=scheduler)
    finally:
        client.unregister_worker_plugin(PlannerOnWorkers.name)
        unregister("Crash")
    attempts = ALLOWED_FAILURES + 1
    assert crashes.read_text().count("\n") == attempts  # each attempt's worker died
    staging = re.escape(str(tmp_path / ".small.partial"))
    assert re.fullmatch(
        rf"task '2 Crash' failed: the worker running it died on each of its {attempts} "
        rf"attempts \(Dask's allowed-failures is {ALLOWED_FAILURES}; the last was "
        rf"tcp://127\.0\.0\.1:\d+\); the results of 1 task are kept in {staging}: the same "
        r"command with --resume continues from there",
        str(raised.value),
    )
    assert (resumed.kept, resumed.ran) == (1, 1)
    client.wait_for_workers(2, timeout=30)


def test_a_killed_study_resumes_with_only_its_missing_tasks(serial, tmp_path, capsys):
    command = [
        "compare", "--world", str(ARENA["world"]), "--scenarios", str(ARENA["scenarios"]),
        "--cases", ",".join(FAULTS["cases"]), "--planners", ",".join(FAULTS["planners"]),
        "--runs", "1", "--time-limit", "1", "--out", str(tmp_path), "--name", "faults",
        "--no-progress",
    ]  # fmt: skip
    staging = tmp_path / ".faults.partial"
    killed = subprocess.Popen(
        [sys.executable, "-m", "gridplan_ompl.cli", *command],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    _when_kept(staging, killed)
    killed.kill()  # SIGKILL, mid-study: its first experiment is kept, the other to run
    killed.wait()
    kept = unfinished_results(staging)
    assert len(kept) == 1
    assert main([*command, "--resume", "--runs", "2"]) == 2
    assert capsys.readouterr().err == (
        f"gridplan compare: error: folder {staging} holds an unfinished run of other "
        "settings (--runs: 1 there, 2 here); resume it with the settings it was started "
        "with, or pass --force to start over\n"
    )
    assert main([*command, "--resume"]) == 0
    resumed = capsys.readouterr()
    ran = 2 - len(kept)
    assert f"\nTasks kept from the unfinished study: {len(kept)}; run now: {ran}\n" in resumed.out
    assert resumed.err == ""
    assert not staging.exists()
    # A kept experiment is in the study as its killed run wrote it (times and all; its
    # statuses named, as every study's log has them).
    for part in kept:
        log = (tmp_path / "faults" / f"faults.{part.experiment.name}.log").read_text()
        assert log == with_status_names(part.log)
    result = replace(serial, folder=tmp_path / "faults", database=tmp_path / "faults/faults.db")
    _assert_rows_as_serial(result, serial)


def _when_kept(staging: Path, run: subprocess.Popen, polls: int = 1200) -> None:
    """Wait until the run has kept a result in ``staging``: looks 0.05 s apart, at most
    ``polls`` of them, and none once the run has ended."""
    results = staging / "results"
    for _ in range(polls):
        if (results.exists() and results.stat().st_size) or run.poll() is not None:
            break
        time.sleep(0.05)
    assert results.exists() and results.stat().st_size and run.poll() is None


@contextlib.contextmanager
def _external_cluster(folder: Path) -> Iterator[tuple[subprocess.Popen, str]]:
    """A Dask scheduler and one worker of one thread, each started as `dask scheduler` and
    `dask worker` start them, in sessions of their own; the scheduler's process and
    address. Both are killed at the end of the block."""
    address_file = folder / "scheduler.json"
    options = ["--scheduler-file", str(address_file), "--no-dashboard"]
    processes = [
        subprocess.Popen(
            [sys.executable, "-m", *command, *options],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        for command in (
            ["distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0"],
            ["distributed.cli.dask_worker", "--nthreads", "1"],
        )
    ]
    try:
        address = None
        for _ in range(300):  # looks 0.1 s apart
            with contextlib.suppress(OSError, ValueError):
                address = json.loads(address_file.read_text())["address"]
                break
            time.sleep(0.1)
        assert address is not None
        yield processes[0], address
    finally:
        for process in processes:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(process.pid, signal.SIGKILL)
            process.wait()


def test_a_lost_scheduler_is_one_line_and_resume_continues_in_process(tmp_path, capsys):
    # Three chunks of queries that plan for their whole 0.03 s each.
    lines = (MOVINGAI / "arena.map.scen").read_text().splitlines()[: 1 + 3 * CHUNK_QUERIES]
    scen = tmp_path / "three.scen"
    scen.write_text("\n".join(lines) + "\n")
    out = tmp_path / "queries.csv"
    staging = tmp_path / ".queries.csv.partial"
    command = ["movingai", str(scen), "--map", str(MOVINGAI / "arena.map"), "--planner",
               "PRMstar", "--time-limit", "0.03", "--out", str(out)]  # fmt: skip
    with _external_cluster(tmp_path) as (scheduler, address), ThreadPoolExecutor(1) as pool:
        kill = pool.submit(lambda: (_when_kept(staging, scheduler), scheduler.kill()))
        assert main([*command, "--scheduler", address]) == 2
        kill.result()
    kept = unfinished_results(staging)
    assert len(kept) in (CHUNK_QUERIES, 2 * CHUNK_QUERIES)  # whole chunks
    assert capsys.readouterr().err == (
        f"gridplan movingai: error: lost the connection to the Dask scheduler at {address} "
        f"while the tasks ran; the results of {len(kept)} queries are kept in {staging}: the "
        "same command with --resume continues from there\n"
    )
    assert not out.exists()
    assert main([*command, "--resume", "--seed", "2"]) == 2  # PRMstar would draw otherwise
    assert "of other settings (--seed: 1 there, 2 here)" in capsys.readouterr().err
    status = main([*command, "--resume"])  # in this process, without the cluster
    assert (
        f"resumed     {len(kept)} of {3 * CHUNK_QUERIES} queries kept from {staging}, "
        f"{3 * CHUNK_QUERIES - len(kept)} to solve\n"
    ) in capsys.readouterr().out
    assert not staging.exists()
    rows = list(csv.DictReader(out.open()))
    queries = load_movingai_queries(scen)
    assert [int(row["line"]) for row in rows] == [query.line for query in queries]
    by_line = {int(row["line"]): row for row in rows}
    for line, result in kept:  # as the cluster solved them, not solved again
        assert by_line[line]["planning_time"] == f"{result.planning_time:.6f}"
        assert by_line[line]["length"] == f"{result.length:.8f}"
    assert all(row["status"] for row in rows)
    # PRMstar's lengths are not the grid's: exit 0 only if every one matched all the same.
    assert status == (0 if all(row["matches"] == "1" for row in rows) else 1)


def test_a_cluster_run_leaves_no_process_of_its_own(scheduler):
    before = _children()
    queries = load_movingai_queries(MOVINGAI / "arena.map.scen")[:4]
    world = load_movingai_map(MOVINGAI / "arena.map")
    for cluster in (scheduler, Cluster(workers=1)):
        assert len(solve_queries(world, queries, "ModifiedAStar", 10.0, cluster=cluster)) == 4
    assert _children() == before


def test_movingai_with_workers_prints_the_in_process_report_and_leaves_no_process():
    scen = str(MOVINGAI / "arena.map.scen")
    # In-process, as the command runs it; then the Dask modules it imported (none).
    in_process = (
        "import sys; from gridplan_ompl.cli import main; "
        f"status = main(['movingai', {scen!r}]); "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed'))); "
        "sys.exit(status)"
    )
    # The cluster's run starts first: its workers start up while the in-process one plans.
    remote = subprocess.Popen(
        [sys.executable, "-m", "gridplan_ompl.cli", "movingai", scen, "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    local = subprocess.run(
        [sys.executable, "-c", in_process], capture_output=True, text=True, timeout=120
    )
    out, err = remote.communicate(timeout=120)
    assert (local.returncode, remote.returncode) == (0, 0), err
    assert err == local.stderr == ""
    *local_report, dask_modules = local.stdout.splitlines()
    assert dask_modules == "[]"

    def report(lines: list[str]) -> list[str]:
        return [line for line in lines if not line.startswith("time ")]

    assert report(out.splitlines()) == report(local_report)
    assert "160 of 160 lengths match" in out
    assert _processes_left(remote.pid) == []


def test_compare_with_workers_writes_the_study_and_nothing_on_stderr(tmp_path):
    # kBITstar keeps its SpaceInformation alive: a worker's exit would print nanobind's
    # page of leaked objects.
    run = subprocess.Popen(
        [sys.executable, "-m", "gridplan_ompl.cli", "compare", "--cases", "case3",
         "--planners", "kBITstar,JumpAStar", "--runs", "1", "--time-limit", "1",
         "--out", str(tmp_path), "--name", "small", "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )  # fmt: skip
    out, err = run.communicate(timeout=300)
    assert (run.returncode, err) == (0, "")
    assert f"Study written to {tmp_path / 'small'}" in out
    logs = sorted(p.name for p in (tmp_path / "small").glob("*.log"))
    assert logs == ["small.case3-paper-grid.log", "small.case3.log"]
    assert _processes_left(run.pid) == []


def test_ctrl_c_cancels_the_tasks_and_shuts_the_local_cluster_down(tmp_path):
    out = tmp_path / "results"
    run = gridplan_in_terminal(
        ["compare", "--cases", "case3", "--planners", "RRTstar,PRMstar", "--runs", "3",
         "--time-limit", "5", "--out", str(out), "--workers", "2"],
        interrupt_after="2 tasks on 2 workers",
        delay=3.0,  # the workers load the lab, then each planner plans for 15 s
    )  # fmt: skip
    assert run.returncode == 130, run.output
    shown = [line for line in run.lines() if line.strip()]
    assert shown[-1] == "gridplan compare: interrupted; nothing was written"
    assert "Traceback" not in run.output and "terminate called" not in run.output
    assert list(out.iterdir()) == []
    assert _processes_left(run.session) == []


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (["--workers", "0"], "the number of workers must be a whole number >= 1, got 0"),
        (["--scheduler", "localhost"], "bad scheduler address 'localhost' (missing port"),
        (["--scheduler", "http://localhost:8786"], "bad scheduler address 'http://localhost"),
    ],
)
def test_bad_cluster_options_are_one_line_errors(capsys, options, message):
    status = main(["movingai", str(MOVINGAI / "arena.map.scen"), *options])
    err = capsys.readouterr().err
    assert status == 2
    assert err.startswith(f"gridplan movingai: error: {message}")
    assert err.count("\n") == 1


def test_an_unreachable_scheduler_is_an_error_after_a_short_wait(capsys, monkeypatch):
    # The wait is CONNECT_TIMEOUT, whatever its value: a shorter one makes a shorter test.
    monkeypatch.setattr(cluster_module, "CONNECT_TIMEOUT", 1.0)
    with _port_nothing_listens_on() as port:
        status = main(
            ["movingai", str(MOVINGAI / "arena.map.scen"), "--scheduler", f"tcp://127.0.0.1:{port}"]
        )
    err = capsys.readouterr().err
    assert status == 2
    assert err.startswith(
        f"gridplan movingai: error: no Dask scheduler answered at tcp://127.0.0.1:{port} within 1 s"
    )
    assert err.count("\n") == 1


def test_workers_and_scheduler_are_mutually_exclusive(capsys):
    with pytest.raises(SystemExit) as exited:
        main(["compare", "--workers", "2", "--scheduler", "tcp://127.0.0.1:8786"])
    assert exited.value.code == 2
    assert "argument --scheduler: not allowed with argument --workers" in capsys.readouterr().err
    with pytest.raises(GridplanInputError, match="either a number of local workers or"):
        Cluster(workers=2, scheduler="tcp://127.0.0.1:8786")


def test_the_package_does_not_import_dask():
    code = (
        "import sys, gridplan_ompl, gridplan_ompl.runs.cluster, gridplan_ompl.cli; "
        "gridplan_ompl.cli.build_parser(); "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed')))"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.stdout == "[]\n", run.stderr
