"""Run a planner-comparison study: ompl.tools.Benchmark experiments per case, then outputs.

Each case is one experiment with every planner on the study's grid and, on the lab when
grid planners take part, a second one with them on the paper's grid (for Table I). The
cases are a scenario file's, or queries drawn at random (``random_queries``). The
experiments run in this process, or on a Dask cluster (distributed.py). Everything is
written into a staging folder beside the destination and moved into place only once
complete, so an interrupted or failed study never leaves files that look finished.

OMPL's random numbers (the sampling planners', the path simplification's) are seeded with
the study's ``seed`` before the experiments in this process, and at the start of each
task on a cluster, so a study run the same way twice makes the same draws. The seed is an
experiment parameter of every log (``study_seed``).
"""

from __future__ import annotations

import contextlib
import functools
import io
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

from ompl import base as ob
from ompl import tools as ot
from tqdm import tqdm

from ..checks import positive_number, seed
from ..cluster import Cluster, Task
from ..errors import GridplanInputError
from ..grid import GridSpec
from ..problem import make_setup, seed_ompl
from ..resources import default_scenarios_file, default_world_file
from ..robot import Robot, load_robot
from ..staging import staged_folder
from ..world import (
    Scenario,
    World,
    default_resolution,
    load_scenarios,
    load_world,
    own_scenarios,
    write_scenarios,
)
from .config import DEFAULT_CASES, MAX_DEFAULT_CASES, StudyConfig
from .distributed import run_experiments
from .figures import write_figures
from .interrupts import DeferredInterrupt
from .paper import PAPER_PLANNERS, paper_resolution
from .planners import PLANNER_FACTORIES, make_planner
from .recorder import ExecutedRun, PlannerEvent, RunRecorder, run_benchmark
from .table import write_table

if TYPE_CHECKING:
    from ..trajectory import Trajectory


@dataclass
class StudyResult:
    folder: Path
    database: Path
    table: Path
    figures: list[Path]
    logs: list[Path]
    scenarios: Path  # the cases that ran, as a scenario file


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
        # Planner Arena names an experiment by the last word of the benchmark's name.
        return f"{self.case.name}-paper-grid" if self.paper_grid else self.case.name


def run_study(
    config: StudyConfig, show_progress: bool = True, cluster: Cluster | None = None
) -> StudyResult:
    """Benchmark every planner on every case; write logs, database, table and figures.

    Without ``cluster`` the experiments run in this process, one after another; with one,
    as tasks on that Dask cluster (see distributed.py), a failed task raising
    GridplanTaskError. A Ctrl-C (KeyboardInterrupt) takes effect at once, or in this
    process at the end of the run during a run of one of OMPL's planners (see
    interrupts.py), and leaves no study folder behind.
    """
    study = _resolve(config)
    cases, paper_cases = _cases(config, study)
    destination = Path(config.out) / study.name
    fix = "choose another --name or pass --force"
    with staged_folder(destination, config.force, fix) as staging:
        experiments = _experiments(config, study, cases, paper_cases)
        if cluster is None:
            seed_ompl(config.seed)
            logs, recorders = _run_experiments(config, study, experiments, staging, show_progress)
        else:
            tasks = _planner_tasks(config, experiments)
            results = run_experiments(cluster, tasks, config.runs, show_progress)
            logs, recorders = _saved(study, experiments, results, staging)
        database = staging / f"{study.name}.db"
        with contextlib.redirect_stdout(io.StringIO()):  # it prints a line per planner
            ot.readBenchmarkLog(str(database), [str(log) for log in logs], False)
            ot.computeViews(str(database), False)
        table = write_table(database, staging / "table1.md")
        figures = write_figures(
            database, recorders, study.world, study.robot, cases, study.resolution, staging,
        )  # fmt: skip
        scenarios = write_scenarios(cases, staging / SCENARIOS_FILE, _scenarios_note(config, study))

    def moved(path: Path) -> Path:
        return destination / path.name

    return StudyResult(
        folder=destination,
        database=moved(database),
        table=moved(table),
        figures=[moved(f) for f in figures],
        logs=[moved(log) for log in logs],
        scenarios=moved(scenarios),
    )


def _resolve(config: StudyConfig) -> _Study:
    """Load the world and check the options that do not depend on its scenarios."""
    world = load_world(config.world, allow_unknown=config.allow_unknown)
    robot = load_robot()
    is_lab = world.source is not None and world.source.resolve() == default_world_file().resolve()
    _check_names("planner", config.planners, list(PLANNER_FACTORIES))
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
    from ..queries import random_scenarios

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
    staging: Path,
    show_progress: bool,
) -> tuple[list[Path], dict[str, RunRecorder]]:
    """Every experiment of the study: their logs, and the recorders of the main ones."""
    executed = _executed_run(study) if config.simulate else None
    total = config.runs * sum(len(e.planners) for e in experiments)
    logs, recorders = [], {}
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

            log, recorder = _run_experiment(
                config, study, experiment, staging, before_run, after_run, executed
            )
            logs.append(log)
            if not experiment.paper_grid:
                recorders[experiment.case.name] = recorder
    return logs, recorders


def _saved(
    study: _Study,
    experiments: list[Experiment],
    results: list[tuple[str, RunRecorder]],
    staging: Path,
) -> tuple[list[Path], dict[str, RunRecorder]]:
    """``_run_experiments``'s logs and recorders, of experiments run elsewhere (each one's
    log text and recorder in ``results``): their logs written to ``staging``."""
    logs, recorders = [], {}
    for experiment, (text, recorder) in zip(experiments, results, strict=True):
        log = staging / _log_name(study, experiment)
        log.write_text(text)
        logs.append(log)
        if not experiment.paper_grid:
            recorders[experiment.case.name] = recorder
    return logs, recorders


def _planner_tasks(config: StudyConfig, experiments: list[Experiment]) -> list[list[Task]]:
    """Per experiment, one task per planner (in the study's order) for a Dask worker, whose
    own folder may differ from this process's: the study's paths made absolute."""
    shipped = replace(config, world=_absolute(config.world), scenarios=_absolute(config.scenarios))
    return [
        [
            Task(
                f"{experiment.name} {planner}",
                run_experiment_task,
                (shipped, replace(experiment, planners=(planner,))),
            )
            for planner in experiment.planners
        ]
        for experiment in experiments
    ]


def _absolute(path: Path | None) -> Path | None:
    return None if path is None else Path(path).resolve()


def run_experiment_task(config: StudyConfig, experiment: Experiment) -> tuple[str, RunRecorder]:
    """``experiment`` run where only the study's description is at hand (a Dask worker):
    its log text and its recorder's plain data (without the robot and the simulator).
    OMPL's random numbers are seeded first, so the task draws the same wherever it runs."""
    study = _resolved(config)
    seed_ompl(config.seed)
    executed = _executed_run(study) if config.simulate else None
    with tempfile.TemporaryDirectory(prefix="gridplan-") as folder:
        log, recorder = _run_experiment(
            config, study, experiment, Path(folder), None, None, executed
        )
        return log.read_text(), replace(recorder, robot=None, executed=None)


def _log_name(study: _Study, experiment: Experiment) -> str:
    return f"{study.name}.{experiment.name}.log"


def _run_experiment(
    config: StudyConfig,
    study: _Study,
    experiment: Experiment,
    staging: Path,
    before_run: PlannerEvent | None,
    after_run: PlannerEvent | None,
    executed: ExecutedRun | None,
) -> tuple[Path, RunRecorder]:
    ss = make_setup(scenario=experiment.case, world=study.world, robot=study.robot)
    benchmark = ot.Benchmark(ss, f"{study.name} {experiment.name}")
    # Experiment parameters become columns of Planner Arena's "experiments" table.
    benchmark.addExperimentParameter("scenario", "VARCHAR(64)", experiment.case.name)
    benchmark.addExperimentParameter("grid_resolution", "REAL", repr(experiment.resolution))
    benchmark.addExperimentParameter("paper_grid", "INTEGER", str(int(experiment.paper_grid)))
    benchmark.addExperimentParameter("paper_case", "INTEGER", str(int(experiment.paper_case)))
    # OMPL's own "seed" column is the first seed of the process, not the one set last.
    benchmark.addExperimentParameter("study_seed", "INTEGER", str(config.seed))
    si = ss.getSpaceInformation()
    for name in experiment.planners:
        benchmark.addPlanner(make_planner(name, si, experiment.resolution))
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
    log = staging / _log_name(study, experiment)
    benchmark.saveResultsToFile(str(log))
    return log, recorder


def _executed_run(study: _Study) -> ExecutedRun:
    """How a trajectory fares in MuJoCo under the tracking controller: (largest deviation
    from the planned path in m, contacts with the world). The scene is built once."""
    from ..simulation import build_model, simulate_trajectory

    scene = build_model(study.world, study.robot)

    def executed(trajectory: Trajectory) -> tuple[float, int]:
        result = simulate_trajectory(trajectory, study.world, study.robot, "tracking", scene=scene)
        return result.deviation.max, len(result.contacts)

    return executed
