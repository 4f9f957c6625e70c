"""Merging the logs of one experiment's planners, each from a Benchmark of its own, into the
log one Benchmark of them all writes: checked against OMPL's own log of that Benchmark."""

from __future__ import annotations

import re
import sqlite3
from pathlib import Path

import numpy as np
import pytest
from ompl import tools as ot

from gridplan_ompl import load_world, make_setup
from gridplan_ompl.benchmark import run_benchmark
from gridplan_ompl.benchmark.logs import merge_logs, with_status_names
from gridplan_ompl.planners.registry import make_planner
from gridplan_ompl.world import OccupancyWorld, load_movingai_queries
from gridplan_ompl.world.occupancy import OCCUPIED

from ..support.data import MOVINGAI

PLANNERS = ("ModifiedAStar", "JumpAStar", "JumpPointSearch")
NUMBER = re.compile(r"[-+]?(0x[0-9a-f]+|\d+(\.\d*)?(e[-+]?\d+)?)")


def _log(folder: Path, planners: tuple[str, ...], experiment: str = "arena line 100") -> str:
    """OMPL's log of a Benchmark of ``planners``, 2 runs each, on a MovingAI query."""
    world = load_world(MOVINGAI / "arena.map")
    query = load_movingai_queries(MOVINGAI / "arena.map.scen")[98]
    ss = make_setup(start=query.start, goal=query.goal, world=world)
    benchmark = ot.Benchmark(ss, experiment)
    benchmark.addExperimentParameter("scenario", "VARCHAR(64)", "100")
    for name in planners:
        benchmark.addPlanner(make_planner(name, ss.getSpaceInformation(), world.resolution))
    request = ot.Request(10.0, 1024.0, 2)
    request.displayProgress = False
    request.saveConsoleOutput = False
    run_benchmark(benchmark, request)
    path = folder / f"{'-'.join(planners)}.log"
    benchmark.saveResultsToFile(str(path))
    return path.read_text()


def _shape(text: str) -> list[str]:
    return [NUMBER.sub("#", line) for line in text.splitlines()]


def _runs(log: Path) -> list[tuple]:
    database = log.with_suffix(".db")
    ot.readBenchmarkLog(str(database), [str(log)], False)
    with sqlite3.connect(database) as db:
        return db.execute(
            "SELECT experiments.name, experiments.runcount, experiments.scenario, "
            "plannerConfigs.name, plannerConfigs.settings, status, solved, expanded_nodes, "
            "grid_cost, path_steps, solution_length FROM runs "
            "JOIN experiments ON runs.experimentid = experiments.id "
            "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id ORDER BY runs.id"
        ).fetchall()


def test_merged_logs_are_the_log_of_one_benchmark_of_all_planners(tmp_path):
    together = _log(tmp_path, PLANNERS)
    merged = merge_logs([_log(tmp_path, (name,)) for name in PLANNERS])
    # Line for line OMPL's log, all but numbers (times, seed, date, sampled figures).
    assert _shape(merged) == _shape(together)
    assert f"\n{len(PLANNERS)} planners\n" in merged
    for name in PLANNERS:
        assert f"\nPlanner {name} specs:\n" in merged
    (tmp_path / "merged.log").write_text(merged)
    (tmp_path / "together.log").write_text(together)
    merged_runs = _runs(tmp_path / "merged.log")
    assert len(merged_runs) == 2 * len(PLANNERS)
    assert merged_runs == _runs(tmp_path / "together.log")


def test_a_single_log_merges_into_itself(tmp_path):
    log = _log(tmp_path, ("ModifiedAStar",))
    assert merge_logs([log]) == log


def test_logs_of_different_experiments_are_refused(tmp_path):
    first = _log(tmp_path, ("ModifiedAStar",))
    other = _log(tmp_path, ("JumpAStar",), experiment="arena elsewhere")
    with pytest.raises(ValueError, match="not of one experiment"):
        merge_logs([first, other])
    with pytest.raises(ValueError, match="expected 'Running on '"):
        merge_logs([first.replace("Running on", "Runing on")])


def test_every_status_is_named_in_the_log_and_its_database(tmp_path):
    """OMPL writes "Unknown status" for ABORT and INFEASIBLE; a named log says what they
    are, and Planner Arena's database reads the names from it."""
    cells = np.zeros((12, 6), dtype=np.int8)
    cells[6, :] = OCCUPIED  # a wall across: the two halves are not joined
    world = OccupancyWorld(cells, (0.0, 0.0), 1.0, point_robot=True, name="halves")
    ss = make_setup(start=(2.5, 2.5), goal=(9.5, 2.5), world=world)
    benchmark = ot.Benchmark(ss, "halves infeasible")
    benchmark.addPlanner(make_planner("ModifiedAStar", ss.getSpaceInformation(), 1.0))
    request = ot.Request(5.0, 1024.0, 1)
    request.displayProgress = False
    request.saveConsoleOutput = False
    run_benchmark(benchmark, request)
    log = tmp_path / "infeasible.log"
    benchmark.saveResultsToFile(str(log))
    raw = log.read_text()
    assert "|Crash|Unknown status|Unknown status" in raw  # OMPL's own
    log.write_text(with_status_names(raw))
    assert (
        "status|Unknown status|Invalid start|Invalid goal|Unrecognized goal type|Timeout|"
        in log.read_text()
    )
    database = tmp_path / "infeasible.db"
    ot.readBenchmarkLog(str(database), [str(log)], False)
    with sqlite3.connect(database) as db:
        (status,) = db.execute(
            "SELECT enums.description FROM runs JOIN enums ON enums.name = 'status' "
            "AND enums.value = runs.status"
        ).fetchone()
    assert status == "Infeasible"


@pytest.fixture
def spaced_process_name():
    """This process named with a space, as setproctitle (pytest-xdist's workers, for one)
    or a script file's name can make it; its own name back afterwards."""
    comm = Path("/proc/self/comm")
    own = comm.read_text().rstrip("\n")
    comm.write_text("gridplan study")
    yield
    comm.write_text(own)


def test_runs_are_not_stopped_by_a_memory_limit_that_ompl_misreads(spaced_process_name, tmp_path):
    """OMPL splits /proc/self/stat on spaces to read the process's memory use: with a space
    in the name it reads another field, and every run stops at once as if out of memory.
    run_benchmark names the process without spaces while it runs, and the runs plan under
    the limit asked for; the name is back afterwards."""
    text = _log(tmp_path, PLANNERS)
    log = tmp_path / "spaced.log"
    log.write_text(text)
    assert {row[5] for row in _runs(log)} == {6}  # every run an exact solution
    assert "\n1024 MB per run\n" in text
    assert Path("/proc/self/comm").read_text() == "gridplan study\n"
