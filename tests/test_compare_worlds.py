"""`gridplan compare` beyond the paper: any world and scenario file, the planners beyond
the paper, and the executed trajectories in MuJoCo."""

from __future__ import annotations

import json
import re
import sqlite3
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from gridplan_ompl import GridplanInputError, load_robot, load_scenarios, load_world
from gridplan_ompl.benchmark import DEFAULT_PLANNERS, StudyConfig, figures, run_study
from gridplan_ompl.benchmark import study as study_module
from gridplan_ompl.benchmark.results import read_runs
from gridplan_ompl.cli import main
from gridplan_ompl.runs.queries import QuerySolver, random_scenarios

from .maps import POCKET, pixel_centre, write_corridor_map


@pytest.fixture(scope="module")
def corridor(tmp_path_factory):
    folder = tmp_path_factory.mktemp("corridor")
    world = write_corridor_map(folder)
    (folder / "scenarios.yaml").write_text(
        yaml.safe_dump(
            {
                "through": {"start": [-0.5, 2.5], "goal": [2.6, 2.5]},
                "back": {"start": [2.6, 1.0], "goal": [-0.5, 1.2]},
            }
        )
    )
    return world


@pytest.fixture(scope="module")
def corridor_study(corridor, tmp_path_factory):
    config = StudyConfig(
        world=corridor, planners=("ModifiedAStar", "ThetaStar"), runs=1, time_limit=2.0,
        out=tmp_path_factory.mktemp("studies"),
    )  # fmt: skip
    return config, run_study(config, show_progress=False)


def test_a_study_on_a_ros_map_takes_its_scenarios_and_its_cell_size(corridor_study):
    config, result = corridor_study
    assert result.folder == config.out / "corridor"
    groups = read_runs(result.database)
    # Every scenario of the file beside the map, on the map's own 5 cm cells; the paper's
    # grid belongs to the paper's lab only.
    assert {(g.case, g.planner) for g in groups} == {
        (case, planner) for case in ("through", "back") for planner in config.planners
    }
    assert all(g.resolution == 0.05 and not g.paper_grid for g in groups)
    assert all(g.solved().all() for g in groups)
    table = result.table.read_text()
    # Not the paper's cases: Table I's measures without the paper's numbers or names.
    assert "## Table I's measures on the study's grid (0.05 m)" in table
    assert "paper's grid" not in table and "Differences from the paper" not in table
    assert re.search(r"^\| back \| ThetaStar \| \d+ \| \d+ \| \d+ \|$", table, re.M)
    assert "not in the paper" not in table
    assert " / " not in table and "n/a" not in table
    assert load_scenarios(result.scenarios) == load_scenarios(
        config.world.parent / "scenarios.yaml"
    )
    names = sorted(p.name for p in result.figures)
    assert names == ["boxplots.png", "expanded_back.png", "expanded_through.png",
                     "paths_back.png", "paths_through.png"]  # fmt: skip


def test_a_world_without_few_enough_scenarios_needs_cases(tmp_path):
    movingai = tmp_path / "movingai"
    movingai.mkdir()
    data = Path(__file__).parent / "data" / "movingai"
    for name in ("arena.map", "arena.map.scen"):
        (movingai / name).write_bytes((data / name).read_bytes())
    config = StudyConfig(world=movingai / "arena.map", planners=("JumpPointSearch",), out=tmp_path)
    with pytest.raises(GridplanInputError, match=r"has \d+ scenarios; choose at most 20"):
        run_study(config, show_progress=False)
    small = StudyConfig(
        world=movingai / "arena.map", cases=("2", "3"), planners=("JumpPointSearch",),
        runs=1, time_limit=2.0, out=tmp_path,
    )  # fmt: skip
    groups = read_runs(run_study(small, show_progress=False).database)
    assert [(g.case, g.resolution) for g in groups] == [("2", 1.0), ("3", 1.0)]


def test_the_planners_beyond_the_paper_are_in_the_default_study():
    assert {"JumpPointSearch", "ThetaStar"} <= set(DEFAULT_PLANNERS)


def test_simulate_adds_the_executed_deviation_and_contacts(tmp_path):
    config = StudyConfig(
        cases=("case3",), planners=("JumpAStar", "RRTConnect"), runs=2, time_limit=2.0,
        out=tmp_path, simulate=True,
    )  # fmt: skip
    result = run_study(config, show_progress=False)
    with sqlite3.connect(result.database) as db:
        rows = db.execute(
            "SELECT executed_deviation, executed_contacts FROM runs "
            "JOIN experiments ON runs.experimentid = experiments.id "
            "WHERE experiments.paper_grid = 0 AND runs.solved = 1"
        ).fetchall()
    deviations = np.array([r[0] for r in rows], dtype=float)
    assert len(rows) == 4 and np.all(np.isfinite(deviations))
    # The tracking controller keeps the robot within a few centimetres of the plan.
    assert np.all((deviations > 0) & (deviations < 0.05))
    table = result.table.read_text()
    header = next(line for line in table.splitlines() if line.startswith("| case | planner"))
    assert header.endswith("| executed deviation (cm) | contacts |")
    row = next(line for line in table.splitlines() if line.startswith("| case3 | JumpAStar"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    expected = np.median(deviations[:2]) * 100  # JumpAStar's runs come first
    assert float(cells[-2]) == pytest.approx(expected, abs=0.006)
    assert re.fullmatch(r"\d+", cells[-1])


def test_a_world_without_scenarios_needs_a_scenario_file_or_random_queries(tmp_path, capsys):
    folder = tmp_path / "bare"
    folder.mkdir()
    world = write_corridor_map(folder)
    out = tmp_path / "out"
    common = ["compare", "--world", str(world), "--planners", "JumpAStar", "--runs", "1"]
    for extra, message in (
        ([], r"has no scenario file beside it .*--scenarios FILE, or draw queries with "
             r"--random-queries N \[--seed S\]$"),
        (["--random-queries", "2", "--cases", "a"], "--cases and --random-queries both choose"),
        (["--random-queries", "0"], "number of random queries must be a whole number >= 1"),
        (["--random-queries", "2", "--seed", "0"], "seed must be a whole number from 1 to"),
    ):  # fmt: skip
        assert main([*common, *extra, "--out", str(out)]) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and re.search(message, lines[0]), lines
        assert not out.exists()


def test_random_queries_are_valid_connected_and_reproducible(corridor):
    world, robot = load_world(corridor), load_robot()
    drawn = random_scenarios(world, robot, 0.05, 12, seed=7)
    assert list(drawn) == [f"random{k}" for k in range(1, 13)]
    assert random_scenarios(world, robot, 0.05, 12, seed=7) == drawn
    assert random_scenarios(world, robot, 0.05, 12, seed=8) != drawn
    solver = QuerySolver(world, robot, "ModifiedAStar", 0.05, 5.0)
    c0, c1, r0, r1 = POCKET
    (left, top), (right, bottom) = pixel_centre(c0, r0), pixel_centre(c1, r1)
    for scenario in drawn.values():
        assert scenario.start != scenario.goal
        assert solver.solve(scenario.start, scenario.goal).solved  # valid, and connected
        # Never inside the walled-in room, which nothing joins to the rest.
        for x, y in scenario:
            assert not (left < x < right and bottom < y < top)


def test_a_world_with_a_generic_file_name_is_named_after_its_folder(tmp_path):
    folder = tmp_path / "warehouse"
    folder.mkdir()
    write_corridor_map(folder).rename(folder / "map.yaml")
    assert load_world(folder / "map.yaml").name == "warehouse"
    (folder / "map.yaml").rename(folder / "World.yaml")
    assert load_world(folder / "World.yaml").name == "warehouse"
    assert load_world(write_corridor_map(tmp_path)).name == "corridor"


RANDOM_COLUMNS = (
    "solution_length", "simplified_solution_length", "trajectory_duration", "solution_segments"
)  # fmt: skip


def _drawn_results(database: Path) -> list[tuple]:
    """What the random draws decide, run by run: the planners' paths and trajectories."""
    with sqlite3.connect(database) as db:
        return db.execute(
            f"SELECT experiments.scenario, plannerConfigs.name, {', '.join(RANDOM_COLUMNS)} "
            "FROM runs JOIN experiments ON runs.experimentid = experiments.id "
            "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id ORDER BY runs.id"
        ).fetchall()


def test_the_same_study_twice_draws_the_same_queries_paths_and_pictures(corridor, tmp_path):
    """A sampling planner, the path simplification and the random queries, all seeded,
    and the queries and the seed recorded in what the study writes."""
    studies = [
        run_study(
            StudyConfig(
                world=corridor, name=name, random_queries=2, seed=11,
                planners=("JumpAStar", "RRTConnect"), runs=2, time_limit=2.0, out=tmp_path,
            ),
            show_progress=False,
        )
        for name in ("first", "second")
    ]  # fmt: skip
    recorded = load_scenarios(studies[0].scenarios)
    assert recorded == random_scenarios(load_world(corridor), load_robot(), 0.05, 2, seed=11)
    assert (
        studies[0]
        .scenarios.read_text()
        .startswith("# 2 queries drawn at random on corridor (--random-queries 2 --seed 11")
    )
    assert "seed 11:" in studies[0].table.read_text()
    with sqlite3.connect(studies[0].database) as db:
        assert db.execute("SELECT DISTINCT study_seed FROM experiments").fetchall() == [(11,)]
        assert [case for (case,) in db.execute("SELECT scenario FROM experiments")] == list(
            recorded
        )
    first, second = (_drawn_results(study.database) for study in studies)
    assert len(first) == 2 * 2 * 2 and all(row[2] is not None for row in first)
    assert first == second
    # RRTConnect's two runs draw differently from each other, but alike in both studies.
    rrt = [row for row in first if row[1].endswith("RRTConnect")]
    assert len({row[2:] for row in rrt}) > 1
    for name in ("scenarios.yaml", "paths_random1.png", "paths_random2.png"):
        assert (studies[0].folder / name).read_bytes() == (studies[1].folder / name).read_bytes()


def test_a_study_of_random_queries_resumes_only_with_the_seed_it_drew_them_with(
    corridor, tmp_path, monkeypatch
):
    """Resuming draws the queries again: the same seed keeps the finished experiment and
    runs the other on the same query; another seed is refused by name."""
    run_experiment = study_module._run_experiment

    def interrupted_at_random2(config, study, experiment, *args):
        if experiment.case.name == "random2":
            raise KeyboardInterrupt
        return run_experiment(config, study, experiment, *args)

    config = StudyConfig(
        world=corridor, name="drawn", random_queries=2, seed=5, planners=("JumpAStar",),
        runs=1, time_limit=2.0, out=tmp_path,
    )  # fmt: skip
    monkeypatch.setattr(study_module, "_run_experiment", interrupted_at_random2)
    with pytest.raises(KeyboardInterrupt, match="the results of 1 task are kept"):
        run_study(config, show_progress=False)
    monkeypatch.undo()
    started = json.loads((tmp_path / ".drawn.partial" / "run.json").read_text())
    assert (started["--random-queries"], started["--seed"]) == ("2", "5")
    with pytest.raises(
        GridplanInputError, match=r"the cases' starts and goals: \w+ there, \w+ here; --seed: 5 "
    ):
        run_study(replace(config, seed=6, resume=True), show_progress=False)
    result = run_study(replace(config, resume=True), show_progress=False)
    assert (result.kept, result.ran) == (1, 1)
    drawn = random_scenarios(load_world(corridor), load_robot(), 0.05, 2, seed=5)
    assert load_scenarios(result.scenarios) == drawn
    groups = read_runs(result.database)
    assert sorted(g.case for g in groups) == ["random1", "random2"]
    assert all(g.solved().all() for g in groups)


def test_box_plots_of_more_cases_than_fit_side_by_side_wrap_to_new_bands(
    corridor_study, monkeypatch
):
    monkeypatch.setattr(figures, "BOXPLOT_CASES", 1)
    figure = figures.boxplot_figure(corridor_study[1].database)
    titles = [ax.get_title().split(":")[0] for ax in figure.axes]
    cases = list(dict.fromkeys(g.case for g in read_runs(corridor_study[1].database)))
    assert titles == [cases[0]] * 3 + [cases[1]] * 3  # one case a band, three metrics each
    assert len({round(ax.get_position().x0, 3) for ax in figure.axes}) == 1
