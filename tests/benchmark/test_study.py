"""Planner-comparison studies: logs OMPL can read, the database, table1.md (every sentence
true to its own data), the figures, the command line, and the examples; and beyond the
paper: any world and scenario file, the planners beyond the paper, and the executed
trajectories in MuJoCo."""

from __future__ import annotations

import json
import math
import re
import sqlite3
import subprocess
import sys
import xml.etree.ElementTree as ElementTree
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from ompl import tools as ot

from gridplan_ompl import GridplanInputError, load_robot, load_scenarios, load_world, make_setup
from gridplan_ompl.benchmark import (
    DEFAULT_PLANNERS,
    StudyConfig,
    figures,
    run_study,
)
from gridplan_ompl.benchmark import study as study_module
from gridplan_ompl.benchmark.results import read_runs
from gridplan_ompl.cli import main
from gridplan_ompl.planners.registry import make_planner, planner_names
from gridplan_ompl.runs.queries import QuerySolver, random_scenarios

from ..support.maps import POCKET, pixel_centre, write_corridor_map

ROOT = Path(__file__).resolve().parents[2]


EXAMPLES = ROOT / "examples"


OURS = ("GridAStar", "ModifiedAStar", "JumpAStar")


PAPER_ROWS = {
    "GridAStar": "A* (GridAStar)",
    "ModifiedAStar": "Modified A* (ModifiedAStar)",
    "JumpAStar": "Proposed (JumpAStar)",
}


PAPER_CASE3_COST = {"GridAStar": 420, "ModifiedAStar": 426, "JumpAStar": 411}  # Table I


RUNS_SQL = (
    "FROM runs JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id "
    "JOIN experiments ON runs.experimentid = experiments.id"
)


@pytest.fixture(scope="module")
def small_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    config = StudyConfig(
        name="small",
        cases=("case1", "case3"),
        planners=(*OURS, "RRTConnect"),
        runs=2,
        time_limit=2.0,
        out=out,
    )
    return config, run_study(config, show_progress=False)


def _tiny_study(tmp_path: Path, **options) -> str:
    """table1.md of a one-run study of ``options``."""
    config = StudyConfig(name="tiny", runs=1, time_limit=1.0, out=tmp_path, **options)
    return run_study(config, show_progress=False).table.read_text()


def _section(table: str, title: str) -> str:
    """The text of the section whose heading starts with ``title``, up to the next one."""
    match = re.search(rf"^## {re.escape(title)}.*?\n(.*?)(?=^## |\Z)", table, re.M | re.S)
    assert match, f"no section {title!r} in table1.md"
    return match.group(1)


def _row(text: str, first: str) -> list[str]:
    row = re.search(rf"^\| {re.escape(first)} \| (.*) \|$", text, re.M)
    assert row, first
    return [cell.strip() for cell in row.group(1).split("|")]


def _run(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=300, check=False)


def _compare_command(out: Path, name: str, cases: str, planners: str, seconds: str) -> list[str]:
    """``gridplan compare`` of one run per planner and case, into ``out / name``."""
    return [
        sys.executable, "-m", "gridplan_ompl.cli", "compare", "--cases", cases,
        "--planners", planners, "--runs", "1", "--time-limit", seconds,
        "--out", str(out), "--name", name,
    ]  # fmt: skip


@pytest.fixture(scope="module")
def commands(tmp_path_factory) -> dict[str, tuple[Path, subprocess.CompletedProcess]]:
    """The processes of this module's tests that need no other first, started together so
    that their start-up and planning overlap: each with the folder it ran in."""
    folder = tmp_path_factory.mktemp("commands")
    commands = {
        "case1": lambda out: _compare_command(
            out, "case1", "case1", "RRTstar,PRMstar,kBITstar", "0.5"
        ),
        "compare": lambda out: _compare_command(out, "cli", "case3", "JumpAStar,RRTConnect", "1"),
        "unknown planner": lambda out: [
            sys.executable, "-m", "gridplan_ompl.cli", "compare", "--cases", "case3",
            "--planners", "Foo", "--out", str(out),
        ],
        "simple_setup example": lambda out: [sys.executable, str(EXAMPLES / "simple_setup.py")],
        "benchmark example": lambda out: [sys.executable, str(EXAMPLES / "benchmark.py")],
    }  # fmt: skip
    started = {}
    for name, command in commands.items():
        cwd = folder / name.replace(" ", "_")
        cwd.mkdir()
        started[name] = (
            cwd,
            subprocess.Popen(
                command(cwd), cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
            ),
        )
    done = {}
    for name, (cwd, process) in started.items():
        stdout, stderr = process.communicate(timeout=300)
        done[name] = (
            cwd,
            subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr),
        )
    return done


def _urdf_radius() -> float:
    """The collision cylinder's radius, read from the URDF directly."""
    root = ElementTree.parse(ROOT / "robot" / "turtlebot2.urdf").getroot()
    return float(root.find("./link[@name='base_link']/collision/geometry/cylinder").get("radius"))


def test_study_writes_logs_database_table_and_figures(small_study):
    config, result = small_study
    assert result.folder == config.out / "small"
    names = sorted(p.name for p in result.folder.iterdir())
    assert names == sorted(
        ["small.case1.log", "small.case1-paper-grid.log", "small.case3.log",
         "small.case3-paper-grid.log", "small.db", "table1.md", "scenarios.yaml",
         "boxplots.png", "paths_case1.png", "paths_case3.png", "expanded_case3.png"]
    )  # fmt: skip
    assert sorted(result.logs) == sorted(result.folder.glob("*.log"))
    assert not [p for p in config.out.iterdir() if p.name.startswith(".")]  # no staging left
    for figure in result.figures:
        assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_logs_convert_with_ompls_reader_and_hold_the_extra_properties(small_study, tmp_path):
    _, result = small_study
    database = tmp_path / "again.db"
    ot.readBenchmarkLog(str(database), [str(log) for log in result.logs], False)
    with sqlite3.connect(database) as db:
        planners = {name for (name,) in db.execute("SELECT name FROM plannerConfigs")}
        rows = db.execute(
            "SELECT plannerConfigs.name, expanded_nodes, graph_states, grid_cost, path_steps, "
            "generated_nodes, trajectory_duration, solved, experiments.scenario, "
            f"experiments.paper_grid, experiments.grid_resolution {RUNS_SQL}"
        ).fetchall()
    assert planners == {f"geometric_{name}" for name in (*OURS, "RRTConnect")}
    # 2 cases x 2 runs: 4 planners on the study's grid, the 3 grid planners on the paper's.
    assert len(rows) == 2 * 2 * (4 + 3)
    for (
        name,
        expanded,
        graph_states,
        cost,
        steps,
        generated,
        duration,
        solved,
        case,
        paper,
        res,
    ) in rows:
        name = name.removeprefix("geometric_")
        assert res == pytest.approx(2 * _urdf_radius() if paper else 0.05)
        if name in OURS:
            assert expanded == graph_states
            if case == "case3":
                assert solved == 1 and expanded > 0 and cost > 0 and steps > 0
                assert generated >= expanded
                # Trajectories only on the study's grid.
                assert (duration is None) if paper else (duration > 0)
            else:
                assert solved == 0 and expanded == 0
        else:
            assert not paper
            if solved:
                assert duration > 0 and expanded is None


def test_table_gives_medians_recomputed_from_the_database(small_study):
    _, result = small_study
    table = result.table.read_text()
    assert "2 runs per planner and case, 2 s per run" in table
    with sqlite3.connect(result.database) as db:
        rows = db.execute(
            "SELECT experiments.scenario, experiments.paper_grid, plannerConfigs.name, solved, "
            "time, solution_length, simplified_solution_length, trajectory_duration, "
            f"expanded_nodes, path_steps, grid_cost {RUNS_SQL}"
        ).fetchall()
    every = _section(table, "Every planner")
    assert every.strip().startswith("Medians over solved runs.")
    for case in ("case1", "case3"):
        for planner in (*OURS, "RRTConnect"):
            runs = [r for r in rows if r[0] == case and not r[1] and r[2] == f"geometric_{planner}"]
            solved = [r for r in runs if r[3] == 1]
            cells = _row(every, f"{case} | {planner}")
            assert cells[0] == f"{len(solved)}/{len(runs)}"
            if not solved:
                assert cells[1:] == ["n/a"] * 4
                continue
            for cell, column, digits in zip(cells[1:], (4, 5, 6, 7), (4, 3, 3, 2), strict=True):
                assert cell == f"{np.median([r[column] for r in solved]):.{digits}f}"
    for title, paper in (("Table I on the study's grid", 0), ("Table I on the paper's grid", 1)):
        section = _section(table, title)
        for planner in OURS:
            cells = _row(section, PAPER_ROWS[planner])
            case3 = [
                r
                for r in rows
                if r[0] == "case3" and r[1] == paper and r[2] == f"geometric_{planner}"
            ]
            nodes, steps, cost = np.median([r[8:] for r in case3], axis=0)
            # case1 columns first, then case3: "ours / paper's"
            assert [c.split(" / ")[0] for c in cells[3:]] == [
                f"{v:.0f}" for v in (nodes, steps, cost)
            ]
            assert cells[0].split(" / ")[0] == "0" and cells[1].startswith("n/a")


def test_time_note_tells_the_slowest_grid_run_as_the_database_has_it(small_study):
    _, result = small_study
    note = _section(result.table.read_text(), "Every planner")
    with sqlite3.connect(result.database) as db:
        runs = db.execute(
            "SELECT experiments.scenario, plannerConfigs.name, runs.id, time, search_time, "
            f"validity_time {RUNS_SQL} WHERE experiments.paper_grid = 0 "
            "AND expanded_nodes IS NOT NULL ORDER BY runs.id"
        ).fetchall()
    case, planner, run_id, time, search, validity = max(runs, key=lambda r: r[3])
    index = [r[2] for r in runs if r[0] == case and r[1] == planner].index(run_id)
    said = re.search(
        r"the slowest grid run, run (\d+) of (\w+) on (\w+), took ([\d.]+) s, of which "
        r"([\d.]+) s searching and ([\d.]+) s on the validity grid; the median grid run took "
        r"([\d.]+) s",
        " ".join(note.split()),
    )
    assert said, note
    assert said.groups()[:3] == (str(index + 1), planner.removeprefix("geometric_"), case)
    assert [float(v) for v in said.groups()[3:6]] == pytest.approx(
        [time, search, validity], abs=5e-4
    )
    assert float(said.group(7)) == pytest.approx(np.median([r[3] for r in runs]), abs=5e-5)
    assert search + validity <= time  # the planner's own parts fit inside OMPL's time


def test_table_one_on_the_paper_grid_derives_its_cell_from_the_robot(small_study):
    _, result = small_study
    table = result.table.read_text()
    section = _section(table, "Table I on the paper's grid")
    diameter = 2 * _urdf_radius()
    assert math.isclose(diameter, 0.354)
    assert re.search(r"^## Table I on the paper's grid \(0\.354 m\)", table, re.M)
    assert '"as the grid size is equal to that of the robot"' in section
    assert f"That is {diameter:.3g} m." in section
    # The check of that cell: our 5 cm path lengths over the paper's costs (case 3: 42 cells).
    with sqlite3.connect(result.database) as db:
        lengths = [
            length / (PAPER_CASE3_COST[name.removeprefix("geometric_")] / 10)
            for name, length in db.execute(
                f"SELECT plannerConfigs.name, solution_length {RUNS_SQL} "
                "WHERE experiments.scenario = 'case3' AND experiments.paper_grid = 0 "
                "AND expanded_nodes IS NOT NULL"
            )
        ]
    low, high = f"{min(lengths):.2f}", f"{max(lengths):.2f}"
    assert (f"case3 {low} m" if low == high else f"case3 {low} to {high} m") in section


def test_differences_speak_of_what_this_study_ran(small_study):
    _, result = small_study
    differences = _section(result.table.read_text(), "Differences from the paper")
    with sqlite3.connect(result.database) as db:
        expanded = dict(
            db.execute(
                f"SELECT plannerConfigs.name || experiments.paper_grid, expanded_nodes {RUNS_SQL} "
                "WHERE experiments.scenario = 'case3'"
            ).fetchall()
        )
        case1 = set(
            db.execute(
                f"SELECT plannerConfigs.name, enums.description {RUNS_SQL} JOIN enums ON "
                "enums.name = 'status' AND enums.value = runs.status "
                "WHERE experiments.scenario = 'case1'"
            ).fetchall()
        )
    assert {status for _, status in case1} == {"Invalid start"}
    assert (
        "case1: no planner found a path (GridAStar, ModifiedAStar, JumpAStar, RRTConnect: "
        "invalid start)" in differences
    )
    ratios = [
        expanded[f"geometric_JumpAStar{paper}"] / expanded[f"geometric_ModifiedAStar{paper}"]
        for paper in (0, 1)
    ]
    assert (
        f"case3: JumpAStar expands {ratios[0]:.2f}x ModifiedAStar's nodes on the study's grid "
        f"and {ratios[1]:.2f}x on the paper's grid; the paper's proposed planner "
        f"{79 / 121:.2f}x" in differences
    )


def test_case1_as_the_benchmark_guide_tells_it_for_ompls_planners(commands):
    """RRTstar and PRMstar refuse the invalid start; kBITstar searches until its limit."""
    tmp_path, run = commands["case1"]  # in a process of its own: kBITstar leaks at exit
    assert run.returncode == 0, run.stderr
    table = (tmp_path / "case1" / "table1.md").read_text()
    assert (
        "- case1: no planner found a path (RRTstar, PRMstar: invalid start; kBITstar: timeout)."
        in _section(table, "Differences from the paper")
    )
    assert "expanding" not in table  # the paper's node counts are for its grid planners
    guide = " ".join((ROOT / "docs" / "guides" / "benchmark.md").read_text().split())
    assert "RRTstar and PRMstar report an invalid start at once, and kBITstar" in guide


def test_a_study_of_other_cases_and_planners_says_nothing_of_case1_or_our_planners(tmp_path):
    table = _tiny_study(tmp_path, cases=("case3",), planners=("RRTConnect",))
    assert "1 run per planner and case" in table and "1 runs" not in table
    assert "case1" not in table and "case2" not in table
    assert not re.search(r"A\*|AStar|Table I", table)
    differences = _section(table, "Differences from the paper")
    assert len(differences.strip().splitlines()) == 1  # only the note on the paper's data


def test_a_study_of_one_grid_planner_compares_only_what_it_ran(tmp_path):
    table = _tiny_study(tmp_path, cases=("case3",), planners=("JumpAStar",))
    assert "ModifiedAStar" not in table and "GridAStar" not in table and "case1" not in table
    assert "Proposed (JumpAStar)" in _section(table, "Table I on the study's grid")
    assert "Proposed (JumpAStar)" in _section(table, "Table I on the paper's grid")


def test_existing_study_folder_is_kept_without_force(small_study):
    config, result = small_study
    before = result.table.read_text()
    with pytest.raises(GridplanInputError, match=r"already exists.*--force"):
        run_study(config, show_progress=False)
    assert result.table.read_text() == before


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"planners": ("RRTConnect", "Dijkstra")}, "unknown planner.*Dijkstra.*known planners"),
        ({"planners": ()}, r"^no planners given; known planners: GridAStar"),
        ({"planners": ("JumpAStar", "JumpAStar")}, "^planners listed twice: JumpAStar$"),
        ({"cases": ("case9",)}, "unknown case.*case9"),
        ({"cases": ()}, r"^no cases given; known cases: case1, case2, case3$"),
        ({"cases": ("case3", "case2", "case3")}, "^cases listed twice: case3$"),
        ({"runs": 0}, "runs must be"),
        ({"time_limit": -1.0}, "time limit"),
        ({"time_limit": math.inf}, r"time limit \(s\) must be a finite number > 0, got inf"),
        ({"resolution": 0.0}, "resolution"),
        ({"name": "../escape"}, "plain folder name"),
    ],
)
def test_bad_study_options_are_refused_before_anything_runs(tmp_path, change, message):
    # A short study around the bad option: if it were accepted, it would not run for long.
    small = {"cases": ("case3",), "planners": ("JumpAStar",), "runs": 1, "time_limit": 0.5}
    config = StudyConfig(out=tmp_path / "out", **(small | change))
    with pytest.raises(GridplanInputError, match=message):
        run_study(config, show_progress=False)
    assert not (tmp_path / "out").exists()


def test_a_study_compares_every_registered_planner_by_default():
    assert planner_names() == DEFAULT_PLANNERS


def test_every_planner_is_named_as_it_is_typed():
    ss = make_setup(scenario="case3")
    si = ss.getSpaceInformation()
    for name in planner_names():
        planner = make_planner(name, si, 0.05)
        ss.setPlanner(planner)
        ss.setup()  # OMPL may rename a planner as it sets it up
        assert planner.getName() == name


def test_an_output_folder_that_cannot_be_created_is_reported(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    config = StudyConfig(out=blocker / "results", cases=("case1",), planners=("JumpAStar",), runs=1)
    with pytest.raises(GridplanInputError, match=r"cannot write into .*results"):
        run_study(config, show_progress=False)


def test_a_study_that_fails_midway_leaves_no_folder_that_looks_complete(tmp_path, monkeypatch):
    def broken_table(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(study_module, "write_table", broken_table)
    config = StudyConfig(
        name="broken", cases=("case1",), planners=("JumpAStar",), runs=1, out=tmp_path
    )
    with pytest.raises(RuntimeError, match="disk full"):
        run_study(config, show_progress=False)
    # Only the staging folder, which keeps the experiments that had run.
    assert [p.name for p in tmp_path.iterdir()] == [".broken.partial"]
    monkeypatch.undo()
    result = run_study(replace(config, resume=True), show_progress=False)
    assert (result.kept, result.ran) == (2, 0)  # case1, on the study's and the paper's grid
    assert [p.name for p in tmp_path.iterdir()] == ["broken"]


def test_command_line_compare_runs_a_study_and_prints_the_summary(commands):
    tmp_path, run = commands["compare"]
    command = run.args
    assert run.returncode == 0, run.stderr
    assert "| case3 | JumpAStar | 1/1 |" in run.stdout
    database = tmp_path / "cli" / "cli.db"
    assert database.is_file()
    assert run.stdout.rstrip().endswith(
        f"Open the database in Planner Arena: gridplan arena {database}"
    )
    assert run.stderr == ""  # no progress bar drawn when stderr is not a terminal
    again = _run(command, tmp_path)
    assert again.returncode == 2
    assert "already exists" in again.stderr and "Traceback" not in again.stderr
    _, unknown = commands["unknown planner"]
    assert unknown.returncode == 2 and "unknown planner(s) Foo" in unknown.stderr


def test_the_simple_setup_example_runs_to_completion(commands):
    _, run = commands["simple_setup example"]
    assert run.returncode == 0, run.stderr
    assert "leaked" not in run.stderr
    assert "Exact solution" in run.stdout and "trajectory:" in run.stdout


def test_a_plain_ompl_benchmark_gets_the_grid_statistics_with_one_call(commands):
    """examples/benchmark.py runs an ordinary ompl.tools.Benchmark through run_benchmark."""
    tmp_path, run = commands["benchmark example"]
    assert run.returncode == 0, run.stderr
    assert "leaked" not in run.stderr
    assert run.stdout.count("mean time") == 4
    database = tmp_path / "case3.db"
    ot.readBenchmarkLog(str(database), [str(tmp_path / "case3.log")], False)
    with sqlite3.connect(database) as db:
        rows = db.execute(
            "SELECT plannerConfigs.name, expanded_nodes, generated_nodes, graph_states, "
            "grid_cost, path_steps, search_time, validity_time, trajectory_duration "
            f"{RUNS_SQL}"
        ).fetchall()
    assert len(rows) == 4 * 5
    for name, expanded, generated, graph_states, cost, steps, search, validity, duration in rows:
        assert duration > 0
        if name.removeprefix("geometric_") in OURS:
            assert 0 < expanded <= generated and graph_states == expanded
            assert cost > 0 and steps > 0 and search > 0 and validity > 0
            assert f"{name.removeprefix('geometric_')}: mean time" in run.stdout
        else:
            assert expanded is None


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
    data = Path(__file__).parents[1] / "data" / "movingai"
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
