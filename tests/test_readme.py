"""The README and the documentation pages say what the program does: every option, call
signature and planner name they give is the one the code has, the README's layout table
matches the tree, and their commands are ones the command line accepts."""

from __future__ import annotations

import argparse
import inspect
import re
import shlex
from pathlib import Path

from gridplan_ompl.benchmark import DEFAULT_PLANNERS
from gridplan_ompl.cli import arena, build_parser
from gridplan_ompl.trajectory import Trajectory

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()
DOCS = ROOT / "docs"
BENCHMARK_GUIDE = (DOCS / "guides" / "benchmark.md").read_text()
TRAJECTORY_GUIDE = (DOCS / "guides" / "trajectories.md").read_text()


def _section(title: str, text: str) -> str:
    match = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", text, re.M | re.S)
    assert match, title
    return match.group(1)


def _pages() -> dict[str, str]:
    pages = {"README.md": README}
    pages.update({str(p.relative_to(ROOT)): p.read_text() for p in sorted(DOCS.rglob("*.md"))})
    return pages


def _subparser(name: str) -> argparse.ArgumentParser:
    commands = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return commands.choices[name]


def test_every_compare_option_is_in_the_benchmark_guide():
    section = _section("`gridplan compare`: a study", BENCHMARK_GUIDE)
    options = {
        option
        for action in _subparser("compare")._actions
        for option in action.option_strings
        if option.startswith("--") and option != "--help"
    }
    assert {"--no-progress", "--quick", "--force"} <= options
    assert sorted(o for o in options if f"`{o}" not in section) == []


def test_every_planner_is_named_as_it_is_typed():
    for text in (README, _section("`gridplan compare`: a study", BENCHMARK_GUIDE)):
        assert [p for p in DEFAULT_PLANNERS if not re.search(rf"\b{p}\b", text)] == []
    # OMPL's og.BITstar is the planner that every output calls kBITstar.
    for name, text in _pages().items():
        assert re.findall(r"(?<![k.])BITstar", text) == [], name


def test_trajectory_methods_are_listed_with_their_required_arguments():
    listed = dict(
        re.findall(r"`(\w+)\(([^)]*)\)`", _section("The call and the trajectory", TRAJECTORY_GUIDE))
    )
    for name in ("sample", "at", "check", "to_csv", "to_json", "plot"):
        assert name in listed, name
        parameters = list(inspect.signature(getattr(Trajectory, name)).parameters.values())[1:]
        given = [arg.split("=")[0].strip() for arg in listed[name].split(",") if arg.strip()]
        required = [p.name for p in parameters if p.default is inspect.Parameter.empty]
        assert given[: len(required)] == required, name
        assert set(given) <= {p.name for p in parameters}, name


def test_the_planner_arena_command_opens_the_default_study():
    commands = re.findall(r"^gridplan arena .*$", _section("Planner Arena", BENCHMARK_GUIDE), re.M)
    commands += re.findall(r"^gridplan arena .*$", README, re.M)
    assert len(commands) >= 2
    for command in commands:
        words = shlex.split(command, comments=True)
        args = build_parser().parse_args(words[1:])
        assert args.run is arena.run and args.database == arena.DEFAULT_DATABASE
    for name, text in _pages().items():  # Planner Arena ignores such an argument
        assert "plannerarena results" not in text, name


def layout_paths() -> list[str]:
    section = README[README.index("## Package layout") :]
    section = section[: section.index("\n## ", 1)]
    return re.findall(r"^\| `([^`]+)` \|", section, flags=re.MULTILINE)


def test_every_path_in_the_layout_table_exists():
    paths = layout_paths()
    assert len(paths) > 10
    missing = [p for p in paths if not (ROOT / p).exists()]
    assert missing == []


def test_every_part_of_the_package_is_in_the_layout_table():
    listed = {p.rstrip("/") for p in layout_paths()}
    package = ROOT / "gridplan_ompl"
    parts = {
        f"gridplan_ompl/{entry.name}"
        for entry in package.iterdir()
        if entry.name not in {"__init__.py", "__pycache__", "_data"}
        and (entry.suffix == ".py" or (entry / "__init__.py").is_file())
    }
    assert parts - listed == set()


def _shell_commands(text: str) -> list[str]:
    """The ``gridplan`` lines of a page's ```sh blocks."""
    blocks = re.findall(r"^```sh\n(.*?)^```", text, re.M | re.S)
    return [line for block in blocks for line in block.splitlines() if line.startswith("gridplan ")]


def test_the_readmes_and_the_tutorials_commands_are_ones_the_command_line_takes():
    tutorial = (DOCS / "tutorial" / "your-own-map.md").read_text()
    for text, least in ((README, 8), (tutorial, 5)):
        commands = _shell_commands(text)
        assert len(commands) >= least
        for command in commands:
            words = shlex.split(command, comments=True)
            args = build_parser().parse_args(words[1:])
            assert callable(args.run), command
    # The tutorial starts from the map the tests use, so its commands run on a fresh clone.
    copied = re.search(r"^mkdir -p mymap && cp (\S+) (\S+) mymap/$", tutorial, re.M)
    assert copied and all((ROOT / path).is_file() for path in copied.groups())
