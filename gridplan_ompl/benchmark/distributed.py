"""A study's experiments on a Dask cluster, merged back into one log and recorder each.

The study (study.py) makes one task per planner of each experiment: the study's
description (a StudyConfig with absolute paths) and the experiment cut down to that
planner, whose worker resolves the study (once for all the tasks of it that it runs),
runs that planner's timing runs in one ompl.tools.Benchmark, and returns the log and the
recorder's plain data. Here each experiment's planners are merged into the one log and
recorder that a single Benchmark of them all makes in-process (logs.py), so that the
database, table and figures are made from the same files either way.
"""

from __future__ import annotations

from tqdm import tqdm

from ..cluster import Cluster, Task, dask_client, run_tasks, worker_slots
from .logs import merge_logs
from .recorder import RunRecorder


def run_experiments(
    cluster: Cluster, experiments: list[list[Task]], runs: int, show_progress: bool
) -> list[tuple[str, RunRecorder]]:
    """Each experiment's log text and recorder, from its planners' tasks (each doing
    ``runs`` runs) on ``cluster``."""
    tasks = [task for planners in experiments for task in planners]
    # disable=None: tqdm draws only when stderr is a terminal.
    with (
        dask_client(cluster) as client,
        tqdm(
            total=runs * len(tasks),
            unit="run",
            desc=f"{len(tasks)} tasks on {worker_slots(client)} workers",
            disable=None if show_progress else True,
        ) as progress,
    ):

        def arrived(index: int, _: object) -> None:
            progress.set_postfix_str(f"{tasks[index].label} done")
            progress.update(runs)

        results = iter(run_tasks(client, tasks, arrived))
    merged = []
    for planners in experiments:
        own = [next(results) for _ in planners]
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
