"""Run a planner-comparison study: ompl.tools.Benchmark experiments per case, then outputs.

Each case is one experiment with every planner on the study's grid and, on the lab when
grid planners take part, a second one with them on the paper's grid (for Table I). The
cases are a scenario file's, or queries drawn at random (``random_queries``). The
experiments run in this process, or on a Dask cluster (distributed.py), as tasks that each
bring back a Part: some of an experiment's planners, their log and their recorder. Each
part is kept in the study's staging folder (``OUT/.NAME.partial``, with the study's
configuration) as it arrives, so that an interrupted or failed study can be resumed,
running only the missing parts. The outputs are written into another staging folder
beside the destination and moved into place only once complete, so an interrupted or
failed study never leaves files that look finished.

OMPL's random numbers (the sampling planners', the path simplification's) are seeded with
the study's ``seed`` before the experiments in this process, and at the start of each
task on a cluster, so a study run the same way twice makes the same draws. The seed is an
experiment parameter of every log (``study_seed``).
"""

from __future__ import annotations

import contextlib
import functools
import io
import itertools
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

from ompl import base as ob
from ompl import tools as ot
from tqdm import tqdm

from ..checks import positive_number, seed
from ..errors import GridplanInputError
from ..grid import GridSpec
from ..planners.objectives import CostField, cost_field
from ..planners.registry import make_planner, planner_entry, planner_names
from ..problem import make_setup, seed_ompl
from ..resources import default_scenarios_file, default_world_file
from ..robot import Robot, load_robot
from ..runs.cluster import Cluster, Task
from ..runs.staging import (
    check_destination,
    digest,
    resumable,
    staged_folder,
    unfinished_run_folder,
)
from ..world import (
    Scenario,
    World,
    default_resolution,
    load_scenarios,
    load_world,
    own_scenarios,
    world_digest,
    write_scenarios,
)
from .config import DEFAULT_CASES, MAX_DEFAULT_CASES, StudyConfig
from .distributed import run_on_cluster
from .figures import write_figures
from .interrupts import DeferredInterrupt
from .logs import merge_logs, with_status_names
from .paper import PAPER_PLANNERS, paper_resolution
from .recorder import ExecutedRun, PlannerEvent, RunRecorder, merged_recorder, run_benchmark
from .table import write_table

if TYPE_CHECKING:
    from ..trajectory import Trajectory


@dataclass
class StudyResult:
    """The study's files, and how many of its tasks an earlier run had done (``kept``)
    and how many this one ran."""

    folder: Path
    database: Path
    table: Path
    figures: list[Path]
    logs: list[Path]
    scenarios: Path  # the cases that ran, as a scenario file
    kept: int
    ran: int


@dataclass(frozen=True)
class _Study:
    """A StudyConfig resolved against its world: what the experiments need."""

    name: str
    world: World
    robot: Robot
    resolution: float
    lab: bool  # the shipped lab: Table I on the paper's grid too


@dataclass(frozen=True)
class Experiment:
    """One ompl.tools.Benchmark of a study: some planners on one case at one resolution.
    ``paper_case`` tells the paper's own cases (the lab's, from its shipped scenario
    file), whose Table I numbers the paper gives."""

    case: Scenario
    planners: tuple[str, ...]
    resolution: float
    paper_grid: bool
    paper_case: bool

    @property
    def name(self) -> str:
        """The experiment's name in the log: the case's, with ``-paper-grid`` on the paper's
        grid."""
        # Planner Arena names an experiment by the last word of the benchmark's name.
        return f"{self.case.name}-paper-grid" if self.paper_grid else self.case.name


@dataclass(frozen=True)
class Part:
    """What a task of a study brings back: its experiment, cut down to the planners it ran
    (consecutive ones, in the study's order), their log as text and their recorder's plain
    data (without the robot and the simulator)."""

    experiment: Experiment
    log: str
    recorder: RunRecorder


def run_study(
    config: StudyConfig, show_progress: bool = True, cluster: Cluster | None = None
) -> StudyResult:
    """Benchmark every planner on every case; write logs, database, table and figures.

    Without ``cluster`` the experiments run in this process, one after another; with one,
    as one task per planner and experiment on that Dask cluster (see distributed.py), a
    failed task raising GridplanTaskError once the others have ended. Each finished task
    is kept in the study's staging folder (``out / .NAME.partial``) as it arrives: after
    a failure, a Ctrl-C (KeyboardInterrupt) or a killed process, ``config.resume`` runs
    only what is missing (see staging.resumable). A Ctrl-C takes effect at once, or in
    this process at the end of the run during a run of one of OMPL's planners (see
    interrupts.py); no study folder is written unless the study is complete.
    """
    study = _resolve(config)
    destination = Path(config.out) / study.name
    fix = "choose another --name or pass --force"
    check_destination(destination, config.force, fix)
    cases, paper_cases = _cases(config, study)
    experiments = _experiments(config, study, cases, paper_cases)
    with resumable(
        unfinished_run_folder(destination),
        _configuration(config, study, cases, paper_cases),
        config.resume,
        config.force,
        "task",
        "pass --force",
    ) as unfinished:
        parts = _kept_parts(unfinished.kept, experiments)
        kept = len(parts)

        def arrived(part: Part) -> None:
            unfinished.add(part)
            parts.append(part)

        missing = _missing(experiments, parts, one_planner_each=cluster is not None)
        if missing and cluster is None:
            seed_ompl(config.seed)
            _run_experiments(config, study, missing, arrived, show_progress)
        elif missing and cluster is not None:
            tasks = _planner_tasks(config, missing)
            run_on_cluster(cluster, tasks, config.runs, show_progress, arrived, kept)
        with staged_folder(destination, config.force, fix) as staging:
            logs, recorders = _saved(study, experiments, parts, staging)
            database = staging / f"{study.name}.db"
            with contextlib.redirect_stdout(io.StringIO()):  # it prints a line per planner
                ot.readBenchmarkLog(str(database), [str(log) for log in logs], False)
                ot.computeViews(str(database), False)
            table = write_table(database, staging / "table1.md")
            cost = _cost_field(config, study, cases)
            figures = write_figures(
                database, recorders, study.world, study.robot, cases, study.resolution, staging,
                cost,
            )  # fmt: skip
            note = _scenarios_note(config, study)
            scenarios = write_scenarios(cases, staging / SCENARIOS_FILE, note)

    def moved(path: Path) -> Path:
        return destination / path.name

    return StudyResult(
        folder=destination,
        database=moved(database),
        table=moved(table),
        figures=[moved(f) for f in figures],
        logs=[moved(log) for log in logs],
        scenarios=moved(scenarios),
        kept=kept,
        ran=len(missing),
    )


def _cost_field(config: StudyConfig, study: _Study, cases: dict[str, Scenario]) -> CostField | None:
    """The objective's cost field on the study's grid, to draw under the paths (None for
    path length)."""
    if config.objective.is_length:
        return None
    ss = make_setup(scenario=next(iter(cases.values())), world=study.world, robot=study.robot)
    si = ss.getSpaceInformation()
    return cost_field(si, config.objective.make(si, study.resolution), study.resolution)


def _configuration(
    config: StudyConfig, study: _Study, cases: dict[str, Scenario], paper_cases: set[str]
) -> dict[str, str]:
    """What the study's results depend on, named as it is set: an unfinished study is
    resumed only with all of it the same. Random queries are drawn again, the same ones
    for the same world, grid, number and seed, so their starts and goals are checked too."""
    starts_and_goals = [(name, s.start, s.goal) for name, s in cases.items()]
    random_queries = "no" if config.random_queries is None else str(config.random_queries)
    return {
        "world": f"{study.world.name}, obstacles {world_digest(study.world)}",
        "--allow-unknown": str(config.allow_unknown),
        "--random-queries": random_queries,
        "--cases": ",".join(cases),
        "the cases' starts and goals": digest(starts_and_goals),
        "the paper's cases": ",".join(c for c in cases if c in paper_cases) or "none",
        "--seed": str(config.seed),
        "--planners": ",".join(config.planners),
        "--runs": str(config.runs),
        "--time-limit": repr(config.time_limit),
        "memory limit (MB)": repr(config.memory_limit_mb),
        "--resolution": repr(study.resolution),
        "--simulate": str(config.simulate),
        "--objective": str(config.objective),
        "--weight": repr(config.weight),
    }


def _kept_parts(kept: list[Part], experiments: list[Experiment]) -> list[Part]:
    """The parts of an earlier run of the study, less any that are not of one of its
    experiments or repeat a planner of one already taken."""
    whole = {experiment.name: experiment for experiment in experiments}
    parts: list[Part] = []
    done: set[tuple[str, str]] = set()
    for part in kept:
        experiment = whole.get(part.experiment.name)
        ran = {(part.experiment.name, planner) for planner in part.experiment.planners}
        if (
            experiment is not None
            and replace(part.experiment, planners=experiment.planners) == experiment
            and set(part.experiment.planners) <= set(experiment.planners)
            and not ran & done
        ):
            parts.append(part)
            done |= ran
    return parts


def _missing(
    experiments: list[Experiment], parts: list[Part], one_planner_each: bool
) -> list[Experiment]:
    """The experiments cut down to the planners that no part has run: one planner each (a
    task on a cluster), or each run of consecutive ones (in-process; the whole experiment
    when nothing of it is kept)."""
    missing = []
    for experiment in experiments:
        ran = {p for part in parts if part.experiment.name == experiment.name
               for p in part.experiment.planners}  # fmt: skip
        for is_done, consecutive in itertools.groupby(experiment.planners, ran.__contains__):
            planners = tuple(consecutive)
            if not is_done:
                groups = [(p,) for p in planners] if one_planner_each else [planners]
                missing += [replace(experiment, planners=group) for group in groups]
    return missing


def _resolve(config: StudyConfig) -> _Study:
    """Load the world and check the options that do not depend on its scenarios."""
    world = load_world(config.world, allow_unknown=config.allow_unknown)
    robot = load_robot()
    is_lab = world.source is not None and world.source.resolve() == default_world_file().resolve()
    _check_names("planner", config.planners, list(planner_names()))
    if not (isinstance(config.runs, int) and config.runs >= 1):
        raise GridplanInputError(f"runs must be a whole number >= 1, got {config.runs!r}")
    positive_number(config.time_limit, "time limit (s)")
    seed(config.seed)
    name = config.name if config.name is not None else world.name
    if not name or "/" in name or name.startswith("."):
        raise GridplanInputError(f"study name {name!r} must be a plain folder name")
    resolution = config.resolution if config.resolution is not None else default_resolution(world)
    GridSpec.from_bounds(world.bounds[0], world.bounds[1], resolution)
    return _Study(name=name, world=world, robot=robot, resolution=resolution, lab=is_lab)


def _cases(config: StudyConfig, study: _Study) -> tuple[dict[str, Scenario], set[str]]:
    """The study's cases in its order, and which of them are the paper's own."""
    from ..runs.queries import random_scenarios

    if config.random_queries is not None:
        for option, given in (("--scenarios", config.scenarios), ("--cases", config.cases)):
            if given is not None:
                raise GridplanInputError(
                    f"{option} and --random-queries both choose the cases; give one of them"
                )
        drawn = random_scenarios(
            study.world, study.robot, study.resolution, config.random_queries, config.seed
        )
        return drawn, set()
    scenario_file = config.scenarios or own_scenarios(study.world.source)
    if scenario_file is None and study.lab:
        scenario_file = default_scenarios_file()
    if scenario_file is None:
        raise GridplanInputError(
            f"world {study.world.source} has no scenario file beside it (scenarios.yaml, or "
            "X.map.scen beside X.map); name one with --scenarios FILE, or draw queries with "
            "--random-queries N [--seed S]"
        )
    known = load_scenarios(scenario_file)
    shipped = Path(scenario_file).resolve() == default_scenarios_file().resolve()
    cases = config.cases
    if cases is None:
        cases = DEFAULT_CASES if study.lab and shipped else tuple(known)
        if len(cases) > MAX_DEFAULT_CASES:
            raise GridplanInputError(
                f"scenario file {scenario_file} has {len(cases)} scenarios; choose at most "
                f"{MAX_DEFAULT_CASES} with --cases (e.g. --cases {','.join(list(known)[:3])}), "
                "or draw queries with --random-queries N"
            )
    _check_names("case", cases, list(known))
    paper = {case for case in cases if study.lab and shipped and case in DEFAULT_CASES}
    return {case: known[case] for case in cases}, paper


def _scenarios_note(config: StudyConfig, study: _Study) -> str:
    """Where the cases of ``scenarios.yaml`` came from, for its first comment line."""
    if config.random_queries is not None:
        return (
            f"{config.random_queries} queries drawn at random on {study.world.name} "
            f"(--random-queries {config.random_queries} --seed {config.seed}, on the "
            f"{study.resolution:g} m grid)"
        )
    return f"the cases of the study {study.name}"


# A worker resolves a study once for all the tasks of it that it runs (the lab's mesh
# takes seconds to load).
_resolved = functools.lru_cache(maxsize=1)(_resolve)
# The cases that ran, written into the study folder: the study can be run again from it.
SCENARIOS_FILE = "scenarios.yaml"


def _check_names(kind: str, given: tuple[str, ...], known: list[str]) -> None:
    """Each of ``given`` is one of ``known``, at least one is given, none twice."""
    shown = ", ".join(known[:10]) + (f", ... ({len(known)} in all)" if len(known) > 10 else "")
    hint = f"known {kind}s: {shown}"
    if not given:
        raise GridplanInputError(f"no {kind}s given; {hint}")
    unknown = [name for name in given if name not in known]
    if unknown:
        raise GridplanInputError(f"unknown {kind}(s) {', '.join(unknown)}; {hint}")
    repeated = sorted({name for name in given if given.count(name) > 1})
    if repeated:
        raise GridplanInputError(f"{kind}s listed twice: {', '.join(repeated)}")


def _experiments(
    config: StudyConfig, study: _Study, cases: dict[str, Scenario], paper_cases: set[str]
) -> list[Experiment]:
    """The study's experiments, in the order of its cases."""
    paper_planners = tuple(p for p in config.planners if p in PAPER_PLANNERS)
    paper_grid = paper_resolution(study.robot)
    experiments = []
    for name, case in cases.items():
        paper = name in paper_cases
        experiments.append(Experiment(case, config.planners, study.resolution, False, paper))
        if paper_planners and study.lab:
            experiments.append(Experiment(case, paper_planners, paper_grid, True, paper))
    return experiments


def _run_experiments(
    config: StudyConfig,
    study: _Study,
    experiments: list[Experiment],
    arrived: Callable[[Part], None],
    show_progress: bool,
) -> None:
    """Each of ``experiments`` (some of the study's planners on one of its experiments)
    in one Benchmark in this process; ``arrived(part)`` as each has run."""
    executed = _executed_run(study) if config.simulate else None
    total = config.runs * sum(len(e.planners) for e in experiments)
    # disable=None: tqdm draws only when stderr is a terminal.
    with (
        tqdm(total=total, unit="run", disable=None if show_progress else True) as progress,
        DeferredInterrupt(
            lambda: progress.set_postfix_str("Ctrl-C: stopping after this run")
        ) as interrupts,
    ):
        for experiment in experiments:

            def before_run(planner: ob.Planner, name: str = experiment.name) -> None:
                interrupts.start_run(planner)
                progress.set_description(f"{name} {planner.getName()}")

            def after_run(_: ob.Planner) -> None:
                interrupts.finish_run()
                progress.update()

            arrived(_run_experiment(config, study, experiment, before_run, after_run, executed))


def _saved(
    study: _Study, experiments: list[Experiment], parts: list[Part], staging: Path
) -> tuple[list[Path], dict[str, RunRecorder]]:
    """Each experiment's log, merged from its parts and written to ``staging``, and the
    merged recorders of the experiments on the study's grid, by case."""
    logs, recorders = [], {}
    for experiment in experiments:
        own = sorted(
            (part for part in parts if part.experiment.name == experiment.name),
            key=lambda part: experiment.planners.index(part.experiment.planners[0]),
        )
        log = staging / _log_name(study, experiment)
        # Named statuses: Planner Arena would show OMPL's "Unknown status" for INFEASIBLE.
        log.write_text(with_status_names(merge_logs([part.log for part in own])))
        logs.append(log)
        if not experiment.paper_grid:
            recorders[experiment.case.name] = merged_recorder([part.recorder for part in own])
    return logs, recorders


def _planner_tasks(config: StudyConfig, experiments: list[Experiment]) -> list[Task]:
    """A task for a Dask worker of each of ``experiments`` (one planner each), whose own
    folder may differ from this process's: the study's paths made absolute."""
    shipped = replace(config, world=_absolute(config.world), scenarios=_absolute(config.scenarios))
    return [
        Task(f"{e.name} {e.planners[0]}", run_experiment_task, (shipped, e)) for e in experiments
    ]


def _absolute(path: Path | None) -> Path | None:
    return None if path is None else Path(path).resolve()


def run_experiment_task(config: StudyConfig, experiment: Experiment) -> Part:
    """``experiment`` run where only the study's description is at hand (a Dask worker).
    OMPL's random numbers are seeded first, so the task draws the same wherever it runs."""
    study = _resolved(config)
    seed_ompl(config.seed)
    executed = _executed_run(study) if config.simulate else None
    return _run_experiment(config, study, experiment, None, None, executed)


def _log_name(study: _Study, experiment: Experiment) -> str:
    return f"{study.name}.{experiment.name}.log"


def _run_experiment(
    config: StudyConfig,
    study: _Study,
    experiment: Experiment,
    before_run: PlannerEvent | None,
    after_run: PlannerEvent | None,
    executed: ExecutedRun | None,
) -> Part:
    ss = make_setup(scenario=experiment.case, world=study.world, robot=study.robot)
    benchmark = ot.Benchmark(ss, f"{study.name} {experiment.name}")
    # Experiment parameters become columns of Planner Arena's "experiments" table.
    benchmark.addExperimentParameter("scenario", "VARCHAR(64)", experiment.case.name)
    benchmark.addExperimentParameter("grid_resolution", "REAL", repr(experiment.resolution))
    benchmark.addExperimentParameter("paper_grid", "INTEGER", str(int(experiment.paper_grid)))
    benchmark.addExperimentParameter("paper_case", "INTEGER", str(int(experiment.paper_case)))
    # OMPL's own "seed" column is the first seed of the process, not the one set last.
    benchmark.addExperimentParameter("study_seed", "INTEGER", str(config.seed))
    benchmark.addExperimentParameter("objective", "VARCHAR(64)", str(config.objective))
    benchmark.addExperimentParameter("heuristic_weight", "REAL", repr(config.weight))
    si = ss.getSpaceInformation()
    ss.setOptimizationObjective(config.objective.make(si, experiment.resolution))
    for name in experiment.planners:
        weight = config.weight if planner_entry(name).weighted else 1.0
        benchmark.addPlanner(make_planner(name, si, experiment.resolution, weight))
    request = ot.Request(config.time_limit, config.memory_limit_mb, config.runs)
    request.displayProgress = False
    request.saveConsoleOutput = False
    # Trajectories only on the study's grid: the paper's grid serves Table I alone.
    main = not experiment.paper_grid
    recorder = run_benchmark(
        benchmark,
        request,
        study.robot if main else None,
        before_run=before_run,
        after_run=after_run,
        executed=executed if main else None,
    )
    with tempfile.TemporaryDirectory(prefix="gridplan-") as folder:
        log = Path(folder) / _log_name(study, experiment)
        benchmark.saveResultsToFile(str(log))
        text = log.read_text()
    return Part(experiment, text, replace(recorder, robot=None, executed=None))


def _executed_run(study: _Study) -> ExecutedRun:
    """How a trajectory fares in MuJoCo under the tracking controller: (largest deviation
    from the planned path in m, contacts with the world). The scene is built once."""
    from ..simulation import build_model, simulate_trajectory

    scene = build_model(study.world, study.robot)

    def executed(trajectory: Trajectory) -> tuple[float, int]:
        result = simulate_trajectory(trajectory, study.world, study.robot, "tracking", scene=scene)
        return result.deviation.max, len(result.contacts)

    return executed
