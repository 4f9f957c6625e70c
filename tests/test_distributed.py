"""`gridplan compare` and `gridplan movingai` on Dask: the same results as in-process (all
but the times), logs OMPL reads, failures in one line with nothing written, Ctrl-C and no
process left behind. Real OMPL in real worker processes: one LocalCluster of two workers,
started as ``--workers 2`` starts it, serves the module through its scheduler's address."""

from __future__ import annotations

import contextlib
import functools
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
from pathlib import Path

import numpy as np
import psutil
import pytest

from gridplan_ompl.benchmark import PLANNER_FACTORIES, StudyConfig, run_study
from gridplan_ompl.benchmark.study import Experiment, run_experiment_task
from gridplan_ompl.cli import main
from gridplan_ompl.cluster import CONNECT_TIMEOUT, Cluster, Task, dask_client, run_tasks
from gridplan_ompl.errors import GridplanInputError, GridplanTaskError
from gridplan_ompl.planners import ModifiedAStar
from gridplan_ompl.queries import solve_queries, solve_queries_on
from gridplan_ompl.world import load_movingai_map, load_movingai_queries, load_scenarios

from .terminal import gridplan_in_terminal

MOVINGAI = Path(__file__).parent / "data" / "movingai"
PLANNERS = ("ModifiedAStar", "JumpAStar")
# Run properties that do not depend on timing or on OMPL's random path simplification.
RESULT_COLUMNS = (
    "status", "solved", "approximate_solution", "correct_solution", "expanded_nodes",
    "generated_nodes", "graph_states", "grid_cost", "path_steps", "solution_length",
    "solution_segments",
)  # fmt: skip
NUMBER = re.compile(r"[-+]?(0x[0-9a-f]+|\d+(\.\d*)?(e[-+]?\d+)?)")


@pytest.fixture(scope="module")
def client():
    with dask_client(Cluster(workers=2)) as client:
        yield client


@pytest.fixture(scope="module")
def scheduler(client) -> Cluster:
    return Cluster(scheduler=client.scheduler.address)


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
    local = solve_queries(load_movingai_map(map_file), queries, "ModifiedAStar", 10.0)
    load = functools.partial(load_movingai_map, map_file)
    remote = solve_queries_on(scheduler, load, queries, "ModifiedAStar", 10.0)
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


def test_a_study_whose_workers_lack_a_planner_writes_nothing(scheduler, tmp_path, monkeypatch):
    # Known to this process only, as a planner of a newer version of the package would be.
    monkeypatch.setitem(
        PLANNER_FACTORIES, "LocalAStar", lambda si, res: ModifiedAStar(si, resolution=res)
    )
    config = _config(tmp_path, cases=("case3",), planners=("ModifiedAStar", "LocalAStar"))
    with pytest.raises(GridplanTaskError, match=r"^task 'case3 LocalAStar' failed: unknown "):
        run_study(config, show_progress=False, cluster=scheduler)
    assert list(tmp_path.iterdir()) == []  # neither the study folder nor its staging


def test_a_worker_that_dies_mid_task_fails_the_study_and_writes_nothing(
    client, scheduler, tmp_path
):
    workers = client.run(os.getpid)
    # RRTstar plans for its whole time limit: the task runs for a minute unless killed.
    config = _config(tmp_path, cases=("case3",), planners=("RRTstar",), runs=1)
    with ThreadPoolExecutor(1) as pool:
        study = pool.submit(run_study, config, False, scheduler)
        for _ in range(300):  # looks 0.1 s apart, so a worker that never starts fails
            busy = [w for w, tasks in client.processing().items() if tasks]
            if busy or study.done():
                break
            time.sleep(0.1)
        assert busy and not study.done()
        time.sleep(1.0)
        os.kill(workers[busy[0]], signal.SIGKILL)
        with pytest.raises(GridplanTaskError) as raised:
            study.result(timeout=30)
    assert str(raised.value) == (
        f"task 'case3 RRTstar' failed: its worker {busy[0]} died while running it"
    )
    assert list(tmp_path.iterdir()) == []
    client.wait_for_workers(2, timeout=30)  # the nanny starts a new one


def test_a_cluster_run_leaves_no_process_of_its_own(scheduler):
    before = _children()
    queries = load_movingai_queries(MOVINGAI / "arena.map.scen")[:4]
    load = functools.partial(load_movingai_map, MOVINGAI / "arena.map")
    assert len(solve_queries_on(scheduler, load, queries, "ModifiedAStar", 10.0)) == 4
    assert len(solve_queries_on(Cluster(workers=1), load, queries, "ModifiedAStar", 10.0)) == 4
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
    local = subprocess.run(
        [sys.executable, "-c", in_process], capture_output=True, text=True, timeout=120
    )
    remote = subprocess.Popen(
        [sys.executable, "-m", "gridplan_ompl.cli", "movingai", scen, "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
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
        ["compare", "--cases", "case3", "--planners", "RRTstar,RRTConnect", "--runs", "3",
         "--time-limit", "5", "--out", str(out), "--workers", "2"],
        interrupt_after="2 tasks on 2 workers",
        delay=3.0,  # the workers load the lab, then RRTstar plans for 15 s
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


def test_an_unreachable_scheduler_is_an_error_after_a_short_wait(capsys):
    with _port_nothing_listens_on() as port:
        status = main(
            ["movingai", str(MOVINGAI / "arena.map.scen"), "--scheduler", f"tcp://127.0.0.1:{port}"]
        )
    err = capsys.readouterr().err
    assert status == 2
    assert err.startswith(
        f"gridplan movingai: error: no Dask scheduler answered at tcp://127.0.0.1:{port} "
        f"within {CONNECT_TIMEOUT:g} s"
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
        "import sys, gridplan_ompl, gridplan_ompl.cluster, gridplan_ompl.cli; "
        "gridplan_ompl.cli.build_parser(); "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed')))"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.stdout == "[]\n", run.stderr
