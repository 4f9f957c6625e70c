"""The ``gridplan`` command line: one module per command, each adding its own subparser.

A command module offers its ``NAME``, a one-line ``HELP`` and a ``DESCRIPTION``,
``add_arguments(parser)``, which adds its options, and ``run(args)``, which acts on the
parsed arguments and returns the exit status.
The modules import only what describing their options needs, so ``gridplan --help`` and
every command's ``--help`` start no numpy, OMPL or matplotlib: ``run`` imports those.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from typing import Any

from ..errors import GridplanInputError, GridplanTaskError
from . import arena, compare, export_gazebo, movingai, plan, show, simulate
from .options import apply_cache_option, build_bar, joined_points

COMMANDS = (plan, show, movingai, simulate, compare, arena, export_gazebo)


class _Version(argparse.Action):
    """``--version``: the installed version, read only when asked for (reading package
    metadata costs a ``--help`` a tenth of a second)."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        super().__init__(option_strings, dest=argparse.SUPPRESS, nargs=0, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, *_: object) -> None:
        from importlib.metadata import version

        print(f"gridplan {version('gridplan-ompl')}")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    """The ``gridplan`` parser, a subcommand per module of COMMANDS."""
    parser = argparse.ArgumentParser(
        prog="gridplan",
        description="Grid planners for OMPL on a TurtleBot2 in the paper's lab, and beyond.",
    )
    parser.add_argument("--version", action=_Version, help="show the version and exit")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        subparser = commands.add_parser(
            command.NAME, help=command.HELP, description=command.DESCRIPTION
        )
        subparser.set_defaults(run=command.run)
        command.add_arguments(subparser)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``gridplan`` with ``argv`` (default: the process's arguments); its exit status:
    a command's own, 2 for bad input or a failed task (one line on stderr), 130 on Ctrl-C."""
    args = build_parser().parse_args(joined_points(sys.argv[1:] if argv is None else argv))
    from ..grid.progress import showing_builds

    # Each line reaches a pipe (| tee, | head) when it is printed, as on a terminal, and a
    # reader that went away is seen at the next line, not at exit.
    reconfigure = getattr(sys.stdout, "reconfigure", None)
    if reconfigure is not None:
        reconfigure(line_buffering=True)

    apply_cache_option(args)
    try:
        with showing_builds(build_bar):
            return args.run(args)
    except (GridplanInputError, GridplanTaskError) as err:
        print(f"gridplan {args.command}: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as interrupt:
        # A resumable run says what it kept (see staging.resumable).
        kept = str(interrupt) or "nothing was written"
        print(f"\ngridplan {args.command}: interrupted; {kept}", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader of our output went away (| head): nothing more to say, to anyone.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


def console_main() -> None:
    """Entry point of the ``gridplan`` script."""
    status = main()
    sys.stdout.flush()
    sys.stderr.flush()
    # ompl.tools.Benchmark with og.BITstar keeps its SpaceInformation alive (an upstream
    # reference cycle, reproducible with OMPL alone), and nanobind then prints a page of
    # "leaked instance" lines at interpreter shutdown. Everything is written and flushed
    # by now, so skip the shutdown.
    os._exit(status)
