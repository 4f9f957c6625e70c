"""``gridplan arena``: open a study's database in Planner Arena, on this machine only.

Planner Arena (``pip install plannerarena``) ignores its command-line arguments and reads
the database named by its ``DATABASE`` environment variable when its app is imported, so
this command sets that variable first and then serves the app itself, on loopback.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import socket
import sqlite3
import warnings
from pathlib import Path
from types import FrameType

from ..errors import GridplanInputError

HOST = "127.0.0.1"
DEFAULT_PORT = 8888  # Planner Arena's own
DEFAULT_DATABASE = Path("results/ace_lab/ace_lab.db")  # gridplan compare's default study
# On Ctrl-C uvicorn waits for open connections and running requests to finish, without
# end by default: a browser's session or a request still being answered would hold the
# server up. It waits this long at most (s).
SHUTDOWN_GRACE = 2


NAME = "arena"
HELP = "open a study's database in Planner Arena (in your browser, on this machine)"
DESCRIPTION = (
    "Serve Planner Arena with the database of a gridplan compare study on "
    f"http://{HOST}:PORT until Ctrl-C. Needs Planner Arena: pip install plannerarena."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``gridplan arena``."""
    parser.add_argument(
        "database",
        nargs="?",
        type=Path,
        default=DEFAULT_DATABASE,
        help="the study's .db file (default: %(default)s)",
    )
    parser.add_argument(
        "--port", type=int, default=DEFAULT_PORT, help=f"port on {HOST} (default: %(default)s)"
    )


def run(args: argparse.Namespace) -> int:
    """Serve Planner Arena with the study's database until Ctrl-C; the exit status."""
    database = _benchmark_database(args.database)
    _check_port_free(args.port)
    os.environ["DATABASE"] = str(database.resolve())
    # Ctrl-C is how it ends, at any moment. Once serving, uvicorn shuts the server down
    # and raises it again; while it starts, it turns the KeyboardInterrupt into a startup
    # failure, sys.exit(3), and the coroutine it had not started yet warns as it goes.
    interrupts = _Interrupts()
    previous = signal.signal(signal.SIGINT, interrupts.raise_it)
    try:
        with contextlib.suppress(KeyboardInterrupt):
            _serve(database, args.port)
    except SystemExit as failure:
        if not interrupts.seen:
            raise GridplanInputError(
                f"Planner Arena did not start on port {args.port} (its server exited with "
                f"status {failure.code})"
            ) from None
    finally:
        signal.signal(signal.SIGINT, previous)
    return 0


def _serve(database: Path, port: int) -> None:
    """Planner Arena on ``port`` until Ctrl-C."""
    try:
        from plannerarena.app import app
        from shiny import run_app
    except ImportError:
        raise GridplanInputError(
            "Planner Arena is not installed: pip install plannerarena "
            "(or install this project with its plannerarena extra)"
        ) from None
    # Planner Arena 1.0 uses Shiny calls that Shiny now deprecates, and says so on every
    # visit: not the user's concern. (After the import: Shiny's own filter says "always".)
    warnings.filterwarnings("ignore", message=r".* is deprecated", module=r"plannerarena\.")
    warnings.filterwarnings("ignore", message=r"coroutine 'Server\.serve' was never awaited")
    print(f"Planner Arena on http://{HOST}:{port} with {database}; Ctrl-C stops it", flush=True)
    # shiny declares run_app None where it cannot serve (Pyodide); here it can.
    run_app(  # type: ignore[misc]
        app, host=HOST, port=port, log_level="warning", timeout_graceful_shutdown=SHUTDOWN_GRACE
    )


class _Interrupts:
    """A SIGINT handler that raises KeyboardInterrupt, as Python's own does, and notes it."""

    def __init__(self) -> None:
        self.seen = False

    def raise_it(self, signum: int, frame: FrameType | None) -> None:
        self.seen = True
        raise KeyboardInterrupt


def _benchmark_database(path: Path) -> Path:
    """``path``, if it is an OMPL benchmark database with at least one experiment."""
    if not path.is_file():
        raise GridplanInputError(f"no database at {path}; run gridplan compare first")
    try:
        with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as connection:
            (experiments,) = connection.execute("SELECT COUNT(*) FROM experiments").fetchone()
    except sqlite3.DatabaseError:
        raise GridplanInputError(
            f"{path} is not an OMPL benchmark database (gridplan compare writes one)"
        ) from None
    if not experiments:
        raise GridplanInputError(f"{path} holds no experiments")
    return path


def _check_port_free(port: int) -> None:
    if not 0 < port < 65536:
        raise GridplanInputError(f"port must be between 1 and 65535, got {port}")
    with socket.socket() as probe:
        try:
            probe.bind((HOST, port))
        except OSError:
            raise GridplanInputError(
                f"port {port} on {HOST} is in use; choose another --port"
            ) from None
