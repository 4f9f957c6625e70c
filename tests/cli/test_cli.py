"""The `gridplan` command line as a user meets it: --version, --help, one-line errors for
bad options, and the progress bar (with an ETA in a terminal, silent in a pipe)."""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from importlib.metadata import version
from pathlib import Path

import pytest

from gridplan_ompl import GridplanInputError, make_setup
from gridplan_ompl.cli import COMMANDS, build_parser, main

from ..support.terminal import gridplan_in_terminal


def _gridplan(*args: str, cwd) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "gridplan_ompl.cli", *args],
        cwd=cwd, capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip


def test_version_is_the_installed_one(tmp_path):
    run = _gridplan("--version", cwd=tmp_path)
    assert run.returncode == 0
    assert run.stdout.strip() == f"gridplan {version('gridplan-ompl')}"


def test_help_texts_are_plain_text(capsys):
    parser = build_parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    names = list(commands.choices)
    assert len(names) == len(COMMANDS) and {"plan", "compare", "arena"} <= set(names)
    for args in ([], *([name] for name in names)):
        with pytest.raises(SystemExit) as exit_:
            build_parser().parse_args([*args, "--help"])
        assert exit_.value.code == 0
        shown = capsys.readouterr().out
        assert "``" not in shown and shown.startswith("usage: gridplan")
        if not args:
            assert all(re.search(rf"^\s+{name}\s+\w", shown, re.M) for name in names)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (["--time-limit", "inf"], r"time limit \(s\) must be a finite number > 0, got inf$"),
        (["--time-limit", "nan"], r"time limit \(s\) must be a finite number > 0, got nan$"),
        (["--cases", ""], r"no cases given; known cases: case1, case2, case3$"),
        (["--cases", "case3,case3"], r"cases listed twice: case3$"),
        (["--planners", " , "], r"no planners given; known planners: GridAStar, .*kBITstar$"),
        (["--planners", "BITstar"], r"unknown planner\(s\) BITstar; known planners: .*kBITstar"),
    ],
)
def test_bad_compare_options_get_one_line(tmp_path, capsys, options, message):
    # A short study around the bad option: if it were accepted, it would not run for long.
    small = ["--cases", "case3", "--planners", "JumpAStar", "--runs", "1", "--time-limit", "1"]
    assert main(["compare", "--out", str(tmp_path / "out"), *small, *options]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and re.search(rf"^gridplan compare: error: {message}", lines[0])
    assert not (tmp_path / "out").exists()


def test_out_of_bounds_messages_print_the_bounds_as_written():
    # The space's bounds are float32 inside OMPL: 9.1 comes back as 9.100000381469727.
    with pytest.raises(GridplanInputError, match=r"x in \[0, 14\.5\], y in \[0, 9\.1\] m$"):
        make_setup(start=(1.0, 20.0), goal=(2.0, 2.0))


def test_progress_bar_in_a_terminal_shows_runs_and_time_left(tmp_path):
    run = gridplan_in_terminal(
        ["compare", "--cases", "case3", "--planners", "JumpAStar", "--runs", "2",
         "--time-limit", "1", "--out", str(tmp_path)]
    )  # fmt: skip
    assert run.returncode == 0, run.output
    # tqdm's bar: "case3 JumpAStar:  50%|...| 1/4 [00:01<00:01, 1.2run/s]": elapsed<left.
    bars = re.findall(r"(\S+) JumpAStar: +\d+%\|[^|]*\| (\d)/4 \[\d\d:\d\d<(\d\d:\d\d)", run.output)
    assert {name for name, _, _ in bars} == {"case3", "case3-paper-grid"}
    assert [done for _, done, _ in bars][-1] == "4"
    assert bars[-1][2] == "00:00"  # nothing left at the end


HELP_IMPORTS = """
import json, sys
before = set(sys.modules)
from gridplan_ompl.cli import main
try:
    main(sys.argv[1:] + ["--help"])
except SystemExit:
    pass
print(json.dumps(sorted(set(sys.modules) - before)))
"""


@pytest.mark.parametrize(
    "command", [[], *([name] for name in build_parser()._subparsers._group_actions[0].choices)]
)
def test_help_imports_nothing_but_the_standard_library_and_the_cli(command, tmp_path):
    """--help answers at once: beyond the standard library it loads only the command
    line, the study's names and the constants its help states (constants.py), none of
    numpy, OMPL, matplotlib or numba."""
    run = subprocess.run(
        [sys.executable, "-c", HELP_IMPORTS, *command], cwd=tmp_path, capture_output=True,
        text=True, timeout=60, check=True,
    )  # fmt: skip
    assert run.stdout.startswith(f"usage: gridplan {' '.join(command)}".rstrip())
    modules = json.loads(run.stdout.strip().splitlines()[-1])
    outside = {
        name.split(".")[0] for name in modules if name.split(".")[0] not in sys.stdlib_module_names
    }
    assert outside == {"gridplan_ompl"}, outside
    ours = {name for name in modules if name.startswith("gridplan_ompl.")}
    light = {"gridplan_ompl.errors", "gridplan_ompl.checks", "gridplan_ompl.constants"}
    light |= {"gridplan_ompl.lazy", "gridplan_ompl.planners", "gridplan_ompl.planners.registry"}
    assert ours <= light | {
        name for name in ours if name.startswith(("gridplan_ompl.cli", "gridplan_ompl.benchmark"))
    }
    assert "gridplan_ompl.benchmark.study" not in ours


def test_a_reader_that_goes_away_ends_the_command_quietly(tmp_path):
    movingai = Path(__file__).parents[1] / "data" / "movingai" / "arena.map.scen"
    process = subprocess.Popen(
        [sys.executable, "-m", "gridplan_ompl.cli", "movingai", str(movingai), "--planner",
         "GridAStar"],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    assert process.stdout is not None and process.stdout.readline().startswith("map ")
    process.stdout.close()  # as `| head -1` does once it has its line
    _, err = process.communicate(timeout=120)
    assert process.returncode == 141 and err == ""
