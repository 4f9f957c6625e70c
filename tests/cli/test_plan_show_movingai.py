"""``gridplan plan``, ``show`` and ``movingai`` end to end.

The runs through a fresh process (the ``gridplan`` entry point) start together in one
fixture, so that their start-up costs overlap; the remaining error paths run through
``main`` in this process, which is the same code after the entry point.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from gridplan_ompl import load_robot
from gridplan_ompl.cli import build_parser, main
from gridplan_ompl.cli.options import FIGURE_DPI, save_figure
from gridplan_ompl.cli.show import show_figure
from gridplan_ompl.runs.queries import QuerySolver
from gridplan_ompl.world import Scenario, load_world, occupancy_mesh

from ..support.data import DEPOT, MOVINGAI
from ..support.maps import (
    CORRIDOR_ORIGIN,
    CORRIDOR_SIZE,
    POCKET,
    blocked_squares,
    corridor_pixels,
    path_clearance,
    pixel_centre,
    write_corridor_map,
    write_map_yaml,
    write_pgm,
)

CORRIDOR_START, CORRIDOR_GOAL = pixel_centre(10, 40), pixel_centre(70, 40)
DEPOT_START, DEPOT_GOAL = (2.0, 2.0), (28.0, 13.0)


def _at(option: str, p: tuple[float, float]) -> str:
    """``--start=X,Y``: with ``=``, a negative X is not read as an option."""
    return f"--{option}={p[0]!r},{p[1]!r}"


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("cli")
    write_corridor_map(folder)
    # The depot with ROS 1's default free_thresh: map_saver's grey 205 reads as unknown.
    write_map_yaml(
        folder / "depot_unknown.yaml", str(DEPOT.with_suffix(".pgm").resolve()),
        resolution=0.05, origin="[0.0, 0.0, 0]", free_thresh=0.196,
    )  # fmt: skip
    (folder / "broken.scen").write_text("version 1\n0\tarena.map\t49\t49\t1\t11\n")
    return folder


def _compile_once(folder: Path) -> None:
    """Plan once here first: numba compiles the search and the disk test and caches them,
    and the processes started together load them instead of each compiling its own."""
    corridor = load_world(folder / "corridor.yaml")
    arena = load_world(MOVINGAI / "arena.map")
    for world, start, goal in (
        (corridor, CORRIDOR_START, CORRIDOR_GOAL),
        (arena, (1, 11), (1, 12)),
    ):
        for planner in ("ModifiedAStar", "JumpAStar"):
            solver = QuerySolver(world, load_robot(), planner, world.resolution, 10.0)
            assert solver.solve(start, goal).solved


@pytest.fixture(scope="module")
def runs(folder) -> dict[str, subprocess.CompletedProcess]:
    _compile_once(folder)
    commands = {
        "plan corridor": ["plan", "--world", folder / "corridor.yaml",
                          _at("start", CORRIDOR_START), _at("goal", CORRIDOR_GOAL),
                          "--out", folder / "corridor_plan"],
        "plan depot": ["plan", "--world", folder / "depot_unknown.yaml",
                       _at("start", DEPOT_START), _at("goal", DEPOT_GOAL), "--out",
                       folder / "depot_plan"],
        "show depot": ["show", "--world", DEPOT, "--out", folder / "depot.png"],
        "movingai arena": ["movingai", MOVINGAI / "arena.map.scen"],
        "movingai den312d": ["movingai", MOVINGAI / "den312d.map.scen"],
        "plan missing world": ["plan", "--world", folder / "absent.yaml", "--start=0,0",
                               "--goal=1,1", "--out", folder / "absent_plan"],
        "show missing map": ["show", "--world", folder / "absent.map", "--out",
                            folder / "absent.png"],
        "movingai broken scen": ["movingai", folder / "broken.scen", "--map",
                                 MOVINGAI / "arena.map"],
    }  # fmt: skip
    processes = {
        name: subprocess.Popen(
            [sys.executable, "-m", "gridplan_ompl.cli", *map(str, arguments)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            cwd=folder,
        )
        for name, arguments in commands.items()
    }
    done = {}
    for name, process in processes.items():
        stdout, stderr = process.communicate(timeout=300)
        done[name] = subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr)
    return done


def _succeeded(run: subprocess.CompletedProcess) -> str:
    assert run.returncode == 0, run.stderr
    return run.stdout


def _read_path(folder: Path) -> np.ndarray:
    text = (folder / "path.csv").read_text()
    assert text.splitlines()[0] == "x,y"
    return np.loadtxt(folder / "path.csv", delimiter=",", skiprows=1)


def test_plan_writes_path_trajectory_and_picture(runs, folder):
    out = _succeeded(runs["plan corridor"])
    for label in ("status", "length", "expanded", "planning", "trajectory"):
        assert f"\n{label} " in f"\n{out}", label
    assert "Exact solution" in out
    path = _read_path(folder / "corridor_plan")
    np.testing.assert_allclose(path[0], CORRIDOR_START)
    np.testing.assert_allclose(path[-1], CORRIDOR_GOAL)
    trajectory = (folder / "corridor_plan" / "trajectory.csv").read_text().splitlines()
    assert trajectory[0].startswith("# duration,")
    assert "t,x,y,theta" in trajectory[trajectory.index(next(t for t in trajectory if t[0] != "#"))]
    with Image.open(folder / "corridor_plan" / "plan.png") as picture:
        assert picture.format == "PNG" and picture.size[0] > 600


def test_plan_across_the_depot_keeps_the_robot_off_occupied_and_unknown_cells(runs, folder):
    out = _succeeded(runs["plan depot"])
    world = load_world(folder / "depot_unknown.yaml")
    assert "occupied" in out and world.describe() in out
    assert (world.cells == 2).sum() > 8000  # the unknown grey is blocked here
    path = _read_path(folder / "depot_plan")
    radius = load_robot().radius
    low, high = blocked_squares(world.grid.blocked, world.grid.origin, world.resolution)
    assert path_clearance(path, low, high, radius) >= radius
    assert np.linalg.norm(np.diff(path, axis=0), axis=1).sum() > 28.0


def test_show_writes_the_same_picture_as_drawn_in_process(runs, folder, tmp_path):
    out = _succeeded(runs["show depot"])
    assert "scenarios  none (no scenario file)" in out
    save_figure(show_figure(load_world(DEPOT), load_robot(), []), tmp_path / "here.png", FIGURE_DPI)
    with Image.open(folder / "depot.png") as shown, Image.open(tmp_path / "here.png") as here:
        np.testing.assert_array_equal(np.asarray(shown), np.asarray(here))


@pytest.mark.parametrize(("name", "count"), [("arena", 160), ("den312d", 320)])
def test_movingai_matches_every_optimal_length_with_modified_astar(runs, name, count):
    out = _succeeded(runs[f"movingai {name}"])
    assert f"{count} of {count} lengths match the published optimal length" in out
    assert "ms per query" in out


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("plan missing world", "map file .*absent.yaml not found"),
        ("show missing map", "MovingAI map .*absent.map not found"),
        ("movingai broken scen", "line 2 has 6 fields, a query needs 9"),
    ],
)
def test_errors_are_one_line_with_status_2_and_nothing_written(runs, folder, name, message):
    run = runs[name]
    assert run.returncode == 2
    assert len(run.stderr.strip().splitlines()) == 1 and "Traceback" not in run.stderr
    assert re.search(message, run.stderr), run.stderr
    assert not (folder / "absent_plan").exists() and not (folder / "absent.png").exists()


def _main(capsys, *arguments: object) -> tuple[int, str, str]:
    status = main([str(a) for a in arguments])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--start=a,b", "--goal=1,1"], "--start .* must be an \\(x, y\\) pair"),
        (["--start=1,2,3", "--goal=1,1"], "must be an \\(x, y\\) pair"),
        (["--start=-5,1", "--goal=1,1"], "start \\(-5, 1\\) lies outside the world"),
        ([_at("start", pixel_centre(1, 20)), "--goal=1,1"], "start .* is in collision"),
        (["--start=0,1", "--goal=1,1", "--resolution", "0.0001"], "more than"),
        (["--start=0,1", "--goal=1,1", "--planner", "Dijkstra"], "unknown planner"),
        (["--start=0,1", "--goal=1,1", "--time-limit", "0"], "time limit"),
        (["--goal=1,1"], "give --start X,Y and --goal X,Y, or --case NAME"),
        (["--case", "case2"], "no scenario file beside"),
    ],
)
def test_plan_errors_in_process(capsys, folder, arguments, message):
    out = folder / "error_plan"
    status, _, err = _main(
        capsys, "plan", "--world", folder / "corridor.yaml", *arguments, "--out", out
    )
    assert status == 2 and err.startswith("gridplan plan: error: ")
    assert len(err.strip().splitlines()) == 1 and re.search(message, err), err
    assert not out.exists()


def test_plan_that_finds_no_path_writes_nothing(capsys, folder):
    c0, c1, r0, r1 = POCKET
    inside = pixel_centre((c0 + c1) / 2 - 0.5, (r0 + r1) / 2 - 0.5)
    out = folder / "pocket_plan"
    status, stdout, _ = _main(
        capsys, "plan", "--world", folder / "corridor.yaml", _at("start", CORRIDOR_START),
        _at("goal", inside), "--planner", "ModifiedAStar", "--out", out,
    )  # fmt: skip
    assert status == 1 and "no path found: nothing written" in stdout
    assert not out.exists() and not list(folder.glob(".gridplan-partial-*"))
    # Said in words: the robot does not fit in the walled-in room, so the goal is invalid.
    assert "status      Invalid goal" in stdout


def test_an_unreachable_goal_is_said_so_with_the_end_that_is_shut_in(capsys, tmp_path):
    # The corridor with a closed room of 16 x 18 free pixels in its right half.
    pixels = corridor_pixels()
    pixels[20:42, 50:70] = 0
    pixels[22:40, 52:68] = 254
    write_pgm(tmp_path / "room.pgm", pixels)
    world = write_map_yaml(tmp_path / "room.yaml", "room.pgm")
    inside = pixel_centre(59.5, 30.5)
    out = tmp_path / "plan"
    for planner, start, goal, shut in (
        ("ModifiedAStar", CORRIDOR_START, inside, "goal"),
        ("JumpAStar", inside, CORRIDOR_START, "start"),
    ):
        status, stdout, _ = _main(
            capsys, "plan", "--world", world, _at("start", start), _at("goal", goal),
            "--planner", planner, "--out", out,
        )  # fmt: skip
        assert status == 1 and not out.exists()
        assert "status      Infeasible: no path exists" in stdout
        why = re.search(
            rf"^why         the {shut} \((\S+), (\S+)\) lies in a closed region of (\d+) free "
            r"cells \(\S+ m\^2\) that no move joins to the \w+'s region of ([\d,]+) cells",
            stdout, re.M,
        )  # fmt: skip
        assert why, stdout
        assert (float(why[1]), float(why[2])) == pytest.approx(inside)
        # At most the room's free pixels; the other end's region is the larger.
        assert 1 <= int(why[3]) <= 16 * 18 < int(why[4].replace(",", ""))


def test_negative_coordinates_read_with_or_without_an_equals_sign(capsys, folder):
    assert CORRIDOR_START[0] < 0
    start = f"{CORRIDOR_START[0]!r},{CORRIDOR_START[1]!r}"
    goal = f"{CORRIDOR_GOAL[0]!r},{CORRIDOR_GOAL[1]!r}"
    paths = []
    for name, words in (("spaced", ["--start", start]), ("joined", [f"--start={start}"])):
        out = folder / f"negative_{name}"
        status, _, err = _main(
            capsys, "plan", "--world", folder / "corridor.yaml", *words, "--goal", goal,
            "--planner", "ModifiedAStar", "--out", out,
        )  # fmt: skip
        assert status == 0, err
        paths.append(_read_path(out))
    np.testing.assert_array_equal(paths[0], paths[1])
    np.testing.assert_allclose(paths[0][0], CORRIDOR_START)


def test_show_writes_the_format_out_names_into_a_folder_or_refuses_it(capsys, folder, tmp_path):
    world = ["show", "--world", folder / "corridor.yaml"]
    for name, magic in (("map.png", b"\x89PNG"), ("map.svg", b"<?xml"), ("map.pdf", b"%PDF")):
        assert _main(capsys, *world, "--out", tmp_path / name)[0] == 0
        assert (tmp_path / name).read_bytes().startswith(magic), name
    (tmp_path / "pictures").mkdir()
    for out in (tmp_path / "pictures", tmp_path / "new_folder"):
        status, stdout, _ = _main(capsys, *world, "--out", out)
        assert status == 0 and f"wrote      {out / 'corridor.png'}" in stdout
        assert (out / "corridor.png").read_bytes().startswith(b"\x89PNG")
    status, _, err = _main(capsys, *world, "--out", tmp_path / "map.jpg")
    assert status == 2 and len(err.strip().splitlines()) == 1
    assert "--out" in err and "map.jpg" in err and ".png, .svg, .pdf, not .jpg" in err
    assert not (tmp_path / "map.jpg").exists()
    status, _, err = _main(capsys, "plan", "--case", "case3", "--out", tmp_path / "plan.svg")
    assert status == 2 and "names a .svg file, but this command writes a folder" in err
    assert not (tmp_path / "plan.svg").exists()


BROKEN = {
    "faces.obj": (b"v 0 0 0\nf 1 2 3\n", "a face refers to a vertex the file does not have"),
    "header.ply": (
        b"ply\nformat ascii 1.0\nelement vertex 1\nend_header\n1\n",
        "lacks the element or property",
    ),
    "open.stl": (
        b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
        b"vertex 0 1 0\nendloop\nendfacet\nendsolid a\n",
        "components are not watertight",
    ),
    "empty.map": (b"type octile\nheight 0\nwidth 0\nmap\n", "says 0 x 0 cells"),
    "bytes.yaml": (b"\xff\xfe\x00", "is not valid YAML"),
}


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_a_malformed_world_file_is_one_line_naming_it_and_its_fault(capsys, tmp_path, name):
    content, fault = BROKEN[name]
    (tmp_path / name).write_bytes(content)
    status, _, err = _main(capsys, "show", "--world", tmp_path / name, "--out", tmp_path / "o.png")
    assert status == 2 and len(err.strip().splitlines()) == 1, err
    assert str(tmp_path / name) in err and fault in err
    assert "Traceback" not in err and not (tmp_path / "o.png").exists()


@pytest.mark.parametrize(
    ("content", "fault"),
    [
        (b"\xff\xfe\x00", "is not a text file"),
        (b"a: {start: [1, 2]\nb: [", "is not valid YAML: "),
        (b"a: {start: [1, 2], goal: [1, 2, 3]}\n", "a.goal must be an (x, y) pair"),
        (b"- 1\n", "must map scenario names to {start, goal} entries"),
    ],
)
def test_a_malformed_scenario_file_is_one_line_naming_it_and_its_fault(
    capsys, tmp_path, content, fault
):
    scenarios = tmp_path / "scenarios.yaml"
    scenarios.write_bytes(content)
    status, _, err = _main(capsys, "show", "--scenarios", scenarios, "--out", tmp_path / "o.png")
    assert status == 2 and len(err.strip().splitlines()) == 1, err
    assert str(scenarios) in err and fault in err


def test_plan_replaces_an_existing_folder_only_with_force(capsys, folder):
    out = folder / "existing_plan"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    query = [_at("start", CORRIDOR_START), _at("goal", CORRIDOR_GOAL), "--out", out]
    status, _, err = _main(capsys, "plan", "--world", folder / "corridor.yaml", *query)
    assert status == 2 and "already exists; choose another --out or pass --force" in err
    assert [p.name for p in out.iterdir()] == ["notes.txt"]
    status, _, _ = _main(capsys, "plan", "--world", folder / "corridor.yaml", *query, "--force")
    assert status == 0
    assert sorted(p.name for p in out.iterdir()) == ["path.csv", "plan.png", "trajectory.csv"]


def test_plan_on_the_lab_by_case_and_on_a_mesh_file(capsys, folder):
    status, out, _ = _main(capsys, "plan", "--case", "case2", "--out", folder / "lab_plan")
    assert status == 0 and "mesh 'ace_lab'" in out and "Exact solution" in out
    mesh = folder / "corridor.stl"
    occupancy_mesh(load_world(folder / "corridor.yaml")).export(mesh)
    status, out, _ = _main(
        capsys, "plan", "--world", mesh, _at("start", CORRIDOR_START),
        _at("goal", CORRIDOR_GOAL), "--planner", "ModifiedAStar", "--out", folder / "mesh_plan",
    )  # fmt: skip
    assert status == 0, out
    on_mesh = _read_path(folder / "mesh_plan")
    status, _, _ = _main(
        capsys, "plan", "--world", folder / "corridor.yaml", _at("start", CORRIDOR_START),
        _at("goal", CORRIDOR_GOAL), "--planner", "ModifiedAStar", "--out",
        folder / "grid_plan",
    )  # fmt: skip
    np.testing.assert_allclose(on_mesh, _read_path(folder / "grid_plan"))


def test_plan_by_movingai_case_uses_the_map_cells(capsys, folder):
    status, out, _ = _main(
        capsys, "plan", "--world", MOVINGAI / "arena.map", "--case", "4", "--planner",
        "ModifiedAStar", "--out", folder / "arena_plan",
    )  # fmt: skip
    assert status == 0 and "on a 1 m grid" in out
    assert "length      3.414 m" in out  # line 4 of arena.map.scen: optimal 3.41421


def test_movingai_reports_mismatches_of_a_planner_that_cuts_corners(capsys):
    status, out, _ = _main(
        capsys, "movingai", MOVINGAI / "arena.map.scen", "--planner", "GridAStar"
    )
    # GridAStar cuts corners, so its paths are shorter than the benchmark's: not a match.
    assert status == 1 and "GridAStar is not optimal under the benchmark's rules" in out
    matching = int(out.split("matching    ")[1].split(" of ")[0])
    assert matching < 160 and "ours - published -0.586" in out


def test_movingai_refuses_a_map_of_another_size(capsys):
    status, _, err = _main(
        capsys, "movingai", MOVINGAI / "arena.map.scen", "--map", MOVINGAI / "den312d.map"
    )
    assert status == 2 and "is for a 49 x 49 map" in err


def test_show_draws_a_readable_selection_of_a_scenario_file_and_says_which(capsys, folder):
    out = folder / "arena.png"
    status, stdout, _ = _main(capsys, "show", "--world", MOVINGAI / "arena.map", "--out", out)
    scen = MOVINGAI / "arena.map.scen"
    assert status == 0 and out.is_file()
    assert f"scenarios  20 of 160 from {scen} drawn: --queries 0:20 (scenarios 2 to 21)" in stdout
    status, stdout, _ = _main(
        capsys, "show", "--world", MOVINGAI / "arena.map", "--queries", "150:", "--out", out
    )
    assert status == 0 and "10 of 160 from" in stdout and "(scenarios 152 to 161)" in stdout
    for bad, message in (("x:3", "must be positions A:B"), ("170:", "chooses no scenario")):
        status, _, err = _main(
            capsys, "show", "--world", MOVINGAI / "arena.map", "--queries", bad, "--out", out
        )
        assert status == 2 and message in err and len(err.strip().splitlines()) == 1


def test_show_figure_draws_the_chosen_scenarios_on_the_known_area_with_a_legend(tmp_path):
    # The corridor inside a wide border of unknown pixels, as map_saver pads a map.
    pad = 60
    write_pgm(tmp_path / "padded.pgm", np.pad(corridor_pixels(), pad, constant_values=205))
    world = load_world(write_map_yaml(tmp_path / "padded.yaml", "padded.pgm"))
    # The same points as on the corridor map: the padding moves its cells by pad pixels.
    (cx, cy), shift = CORRIDOR_ORIGIN, (pad * 0.05, pad * 0.05)
    assert world.grid.origin == pytest.approx((cx, cy))

    def at(column: int, row: int) -> tuple[float, float]:
        x, y = pixel_centre(column, row)
        return (x + shift[0], y + shift[1])

    scenarios = [Scenario("a", at(10, 40), at(70, 40)), Scenario("b", at(5, 5), at(60, 10))]
    figure = show_figure(world, load_robot(), scenarios)
    (ax,) = figure.axes
    labels = ax.get_legend_handles_labels()[1]
    assert labels[:3] == ["free", "occupied", "unknown (blocked)"]
    assert {"start", "goal", "start to goal (not a path)"} <= set(labels)
    assert [text.get_text() for text in ax.texts] == ["a", "b"]
    # Framed on the known cells with a margin of 2 %, not on the padded image.
    (x0, y0), (x1, y1) = world.known_bounds()
    width, height = CORRIDOR_SIZE
    assert (x1 - x0, y1 - y0) == pytest.approx((width * 0.05, height * 0.05))
    margin = 0.02 * max(x1 - x0, y1 - y0)
    (left, right), (bottom, top) = ax.get_xlim(), ax.get_ylim()
    assert (left, right, bottom, top) == pytest.approx(
        (x0 - margin, x1 + margin, y0 - margin, y1 + margin)
    )


@pytest.mark.parametrize("command", ["plan", "show", "movingai"])
def test_help_explains_every_option(command, capsys):
    parser = build_parser()
    with pytest.raises(SystemExit) as exit_status:
        parser.parse_args([command, "--help"])
    assert exit_status.value.code == 0
    subparser = parser._subparsers._group_actions[0].choices[command]
    for action in subparser._actions:
        assert action.help and len(action.help) > 10, action.dest
    assert "usage: gridplan " + command in capsys.readouterr().out


def test_force_never_replaces_the_working_folder_or_its_parents(capsys, folder, monkeypatch):
    work = folder / "work_here"
    (work / "inside").mkdir(parents=True)
    (work / "inside" / "mine.txt").write_text("keep")
    monkeypatch.chdir(work / "inside")
    query = [_at("start", CORRIDOR_START), _at("goal", CORRIDOR_GOAL)]
    for out in (".", ".."):
        status, _, err = _main(
            capsys, "plan", "--world", folder / "corridor.yaml", *query, "--out", out, "--force"
        )
        assert status == 2 and "holds the current folder" in err
    assert (work / "inside" / "mine.txt").read_text() == "keep"


def test_the_same_plan_twice_writes_the_same_files(capsys, folder):
    """RRTConnect's samples and the path simplification are drawn from --seed."""
    query = [_at("start", CORRIDOR_START), _at("goal", CORRIDOR_GOAL), "--planner", "RRTConnect"]
    outs = [folder / f"seeded_{k}" for k in range(2)]
    for out in outs:
        status, _, err = _main(
            capsys, "plan", "--world", folder / "corridor.yaml", *query, "--seed", "3",
            "--out", out,
        )  # fmt: skip
        assert status == 0, err
    for name in ("path.csv", "trajectory.csv", "plan.png"):
        assert (outs[0] / name).read_bytes() == (outs[1] / name).read_bytes(), name
    assert "# seed,3" in (outs[0] / "trajectory.csv").read_text().splitlines()
