"""A study's tasks on a Dask cluster, with a progress bar.

The study (study.py) makes one task per planner of each experiment still to run: the
study's description (a StudyConfig with absolute paths) and the experiment cut down to
that planner, whose worker resolves the study (once for all the tasks of it that it runs),
runs that planner's timing runs in one ompl.tools.Benchmark, and returns the log and the
recorder's plain data as a Part. The study keeps each part as it arrives and, once all
are in, merges each experiment's parts into the one log and recorder that a single
Benchmark of its planners makes in-process (logs.py), so that the database, table and
figures are made from the same files either way.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from tqdm import tqdm

from ..runs.cluster import Cluster, Task, dask_client, run_tasks, worker_slots


def run_on_cluster(
    cluster: Cluster,
    tasks: list[Task],
    runs: int,
    show_progress: bool,
    arrived: Callable[[Any], None],
    kept: int,
) -> None:
    """Run ``tasks`` (each doing ``runs`` runs) on ``cluster``: ``arrived(result)`` as each
    result arrives. The bar counts the runs, and says how many tasks an earlier run of
    the study had done (``kept``)."""
    earlier = f" ({kept} kept)" if kept else ""
    # disable=None: tqdm draws only when stderr is a terminal.
    with (
        dask_client(cluster) as client,
        tqdm(
            total=runs * len(tasks),
            unit="run",
            desc=f"{len(tasks)} tasks on {worker_slots(client)} workers{earlier}",
            disable=None if show_progress else True,
        ) as progress,
    ):

        def done(index: int, result: object) -> None:
            arrived(result)
            progress.set_postfix_str(f"{tasks[index].label} done")
            progress.update(runs)

        run_tasks(client, tasks, done)
