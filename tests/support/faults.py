"""Test helper: faults for Dask workers, kept in a module of its own so that a worker the
nanny starts again imports little more than the package (the tests' plugin is unpickled on
every new worker)."""

from __future__ import annotations

import ctypes
import os
from pathlib import Path

from distributed import WorkerPlugin


def crash(record: Path, si, resolution: float):
    """A planner factory that crashes the process, as a segfault inside OMPL would: it
    notes the attempt in ``record`` first."""
    with record.open("a") as file:
        file.write(f"{os.getpid()}\n")
    ctypes.string_at(0)  # reads address 0: SIGSEGV


def grid_a_star_named_crash(si, resolution: float):
    """GridAStar under the name Crash."""
    from gridplan_ompl.planners import GridAStar

    planner = GridAStar(si, resolution=resolution)
    planner.setName("Crash")
    return planner


class PlannerOnWorkers(WorkerPlugin):
    """A grid planner registered on every worker, those that nannies start later included,
    as a newer version of the package would have it."""

    name = "planner-on-workers"

    def __init__(self, planner: str, factory) -> None:
        self.planner, self.factory = planner, factory

    def setup(self, worker) -> None:
        from gridplan_ompl.planners.registry import PlannerEntry, register

        register(PlannerEntry(self.planner, self.factory, grid=True))

    def teardown(self, worker) -> None:
        from gridplan_ompl.planners.registry import unregister

        unregister(self.planner)
