"""A study's experiments on a Dask cluster: one task per planner of each experiment.

A task carries the study's description (a StudyConfig with absolute paths) and the
experiment cut down to one planner; its worker resolves the study (once for all the tasks
of it that it runs), runs that planner's timing runs in one ompl.tools.Benchmark, and
returns the log and the recorder's plain data. Back here, each experiment's planners are
merged into the one log and recorder that a single Benchmark of them all makes in-process
(logs.py), so the database, table and figures are made from the same files either way.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from tqdm import tqdm

from ..cluster import Cluster, Task, dask_client, run_tasks, worker_slots
from .logs import merge_logs
from .recorder import RunRecorder
from .study import Experiment, StudyConfig, run_experiment_task


def _planner_tasks(config: StudyConfig, experiments: list[Experiment]) -> list[Task]:
    """One task per planner of each experiment, in the experiments' and planners' order."""
    shipped = replace(config, world=_absolute(config.world), scenarios=_absolute(config.scenarios))
    return [
        Task(
            f"{experiment.name} {planner}",
            run_experiment_task,
            (shipped, replace(experiment, planners=(planner,))),
        )
        for experiment in experiments
        for planner in experiment.planners
    ]


def run_experiments(
    cluster: Cluster, config: StudyConfig, experiments: list[Experiment], show_progress: bool
) -> list[tuple[str, RunRecorder]]:
    """Each experiment's log text and recorder, from its planners' tasks on ``cluster``."""
    tasks = _planner_tasks(config, experiments)
    # disable=None: tqdm draws only when stderr is a terminal.
    with (
        dask_client(cluster) as client,
        tqdm(
            total=config.runs * len(tasks),
            unit="run",
            desc=f"{len(tasks)} tasks on {worker_slots(client)} workers",
            disable=None if show_progress else True,
        ) as progress,
    ):

        def arrived(index: int, _: object) -> None:
            progress.set_postfix_str(f"{tasks[index].label} done")
            progress.update(config.runs)

        results = iter(run_tasks(client, tasks, arrived))
    merged = []
    for experiment in experiments:
        own = [next(results) for _ in experiment.planners]
        merged.append((merge_logs([log for log, _ in own]), _merged_recorder([r for _, r in own])))
    return merged


def _merged_recorder(parts: list[RunRecorder]) -> RunRecorder:
    """One recorder of the planners recorded by ``parts`` (in their order)."""
    merged = RunRecorder()
    for part in parts:
        merged.runs |= part.runs
        merged.paths |= part.paths
        merged.grid_paths |= part.grid_paths
        merged.expanded_cells |= part.expanded_cells
    return merged


def _absolute(path: Path | None) -> Path | None:
    """``path`` as a worker in another folder (or on another machine) must read it."""
    return None if path is None else Path(path).resolve()
