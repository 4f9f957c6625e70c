"""Read a study's Planner Arena database back into plain per-run records."""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..problem import status_text

# Database columns (OMPL replaces spaces in property names by underscores).
COLUMNS = {
    "solved": "solved",
    "time": "time",
    "length": "solution_length",
    "simplified_length": "simplified_solution_length",
    "objective_cost": "objective_cost",
    "trajectory_duration": "trajectory_duration",
    "expanded": "expanded_nodes",
    "generated": "generated_nodes",
    "grid_cost": "grid_cost",
    "path_steps": "path_steps",
    "search_time": "search_time",
    "validity_time": "validity_time",
    "executed_deviation": "executed_deviation",
    "executed_contacts": "executed_contacts",
}


@dataclass(frozen=True)
class PlannerRuns:
    """Every run of one planner in one experiment, one array per column (NaN where missing).

    ``paper_grid`` tells the study's experiments on the paper's grid (Table I only) from
    the main ones, and ``paper_case`` the paper's own cases (whose Table I numbers it
    gives) from any other; ``statuses`` are the runs' planner statuses in words
    (``problem.status_text``: the log's own labels say "Unknown status" for INFEASIBLE).
    """

    case: str
    planner: str
    resolution: float
    paper_grid: bool
    paper_case: bool
    values: dict[str, np.ndarray]
    statuses: tuple[str, ...]

    def solved(self) -> np.ndarray:
        """Which runs solved the query (exact or approximate, as the log records it)."""
        return self.values["solved"] == 1

    def median_of_solved(self, key: str) -> float:
        """Median of ``key`` over solved runs; NaN when no run solved."""
        values = self.values[key][self.solved()]
        values = values[np.isfinite(values)]
        return float(np.median(values)) if len(values) else float("nan")


@dataclass(frozen=True)
class StudySettings:
    """What every experiment of a study shares, as its database records it."""

    name: str
    runs: int
    time_limit: float
    seed: int  # of OMPL's random numbers (and of the random queries, if any)
    objective: str = "length"  # as --objective names it
    weight: float = 1.0  # the heuristic weight of the planners that take one


def read_runs(database: Path) -> list[PlannerRuns]:
    """All (experiment, planner) groups of the database, in experiment and planner order."""
    with sqlite3.connect(database) as connection:
        present = {row[1] for row in connection.execute("PRAGMA table_info(runs)")}
        selected = [f"runs.{c}" if c in present else "NULL" for c in COLUMNS.values()]
        rows = connection.execute(
            "SELECT experiments.id, experiments.scenario, experiments.grid_resolution, "
            "experiments.paper_grid, experiments.paper_case, plannerConfigs.name, runs.status, "
            f"{', '.join(selected)} FROM runs "
            "JOIN experiments ON runs.experimentid = experiments.id "
            "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id "
            "ORDER BY experiments.id, plannerConfigs.id, runs.id"
        ).fetchall()
    groups: dict[tuple, list[tuple]] = {}
    for experiment, case, resolution, paper_grid, paper_case, planner, status, *values in rows:
        key = (
            experiment, case, resolution, bool(paper_grid), bool(paper_case),
            planner_name(planner),
        )  # fmt: skip
        groups.setdefault(key, []).append((status, *values))
    return [
        PlannerRuns(
            case=case,
            planner=planner,
            resolution=float(resolution),
            paper_grid=paper_grid,
            paper_case=paper_case,
            values={
                key: np.array([np.nan if v is None else v for v in column], dtype=float)
                for key, column in zip(COLUMNS, list(zip(*runs, strict=True))[1:], strict=True)
            },
            statuses=tuple(status_text(int(status)) for status, *_ in runs),
        )
        for (_, case, resolution, paper_grid, paper_case, planner), runs in groups.items()
    ]


def read_settings(database: Path) -> StudySettings:
    """The study's name (the database's file name), runs per planner, time limit, seed,
    objective and heuristic weight (a database from before these were recorded: path
    length, weight 1)."""
    with sqlite3.connect(database) as connection:
        present = {row[1] for row in connection.execute("PRAGMA table_info(experiments)")}
        objective = "MAX(objective)" if "objective" in present else "'length'"
        weight = "MAX(heuristic_weight)" if "heuristic_weight" in present else "1.0"
        runs, time_limit, seed, objective, weight = connection.execute(
            "SELECT MAX(runcount), MAX(timelimit), MAX(study_seed), "
            f"{objective}, {weight} FROM experiments"
        ).fetchone()
    return StudySettings(
        name=Path(database).stem,
        runs=int(runs),
        time_limit=float(time_limit),
        seed=int(seed),
        objective=str(objective),
        weight=float(weight),
    )


def planner_name(logged: str) -> str:
    """The planner's own name: OMPL's Benchmark logs it as ``geometric_<name>``."""
    return logged.removeprefix("geometric_")
