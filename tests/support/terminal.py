"""Test helper: run a command in a pseudo-terminal, as a user's shell would, and read it."""

from __future__ import annotations

import contextlib
import fcntl
import os
import pty
import re
import select
import signal
import struct
import subprocess
import sys
import termios
import time
from dataclasses import dataclass

# A shell without job control starts background jobs with SIGINT ignored, and Python then
# never raises KeyboardInterrupt: give the command Python's own handler, as in a terminal.
GRIDPLAN = (
    "import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
    "sys.argv[0] = 'gridplan'; from gridplan_ompl.cli import console_main; console_main()"
)
ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")


@dataclass
class TerminalRun:
    returncode: int
    output: str  # everything written to the terminal, stdout and stderr, ANSI codes removed
    session: int  # the command's session id: every process it started is in that session

    def lines(self) -> list[str]:
        """The lines as the terminal shows them: a carriage return redraws its line."""
        return [line.split("\r")[-1] for line in self.output.replace("\r\n", "\n").split("\n")]


def gridplan_in_terminal(
    args: list[str],
    interrupt_after: str | None = None,
    delay: float = 0.0,
    timeout: float = 240.0,
) -> TerminalRun:
    """Run ``gridplan ARGS`` with a terminal as stdout and stderr; once ``interrupt_after``
    has been shown, wait ``delay`` seconds and press Ctrl-C (send SIGINT to the command's
    process group, as a terminal does: its worker processes get it too)."""
    leader, follower = pty.openpty()
    # A new pseudo-terminal is 0 x 0; give it the size of an ordinary terminal window.
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    process = subprocess.Popen(
        [sys.executable, "-c", GRIDPLAN, *args],
        stdin=subprocess.DEVNULL,
        stdout=follower,
        stderr=follower,
        start_new_session=True,
    )
    os.close(follower)
    output = b""
    interrupt_at = None
    deadline = time.monotonic() + timeout
    try:
        while time.monotonic() < deadline:
            if interrupt_at is not None and time.monotonic() >= interrupt_at:
                with contextlib.suppress(ProcessLookupError):  # it has already ended
                    os.killpg(process.pid, signal.SIGINT)
                interrupt_at, interrupt_after = None, None
            ready, _, _ = select.select([leader], [], [], 0.05)
            if ready:
                try:
                    chunk = os.read(leader, 65536)
                except OSError:  # the terminal closes when the process has exited
                    chunk = b""
                if not chunk:
                    break
                output += chunk
                if interrupt_after and interrupt_at is None and interrupt_after.encode() in output:
                    interrupt_at = time.monotonic() + delay
        returncode = process.wait(timeout=max(deadline - time.monotonic(), 1.0))
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        os.close(leader)
    return TerminalRun(returncode, ANSI.sub("", output.decode(errors="replace")), process.pid)
