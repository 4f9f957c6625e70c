"""`gridplan arena`: Planner Arena opens our study's database, as a user sees it in a real
browser (headless Chromium over loopback), and bad input gets a one-line error."""

from __future__ import annotations

import asyncio
import contextlib
import os
import re
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from importlib.util import find_spec
from pathlib import Path

import pytest
import websockets

from gridplan_ompl.benchmark import StudyConfig, run_study
from gridplan_ompl.cli import main

CHROMIUM = shutil.which("chromium")
# Everything that would reach outside this machine is off: only the loopback page loads.
CHROMIUM_FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
)  # fmt: skip


@pytest.fixture(scope="module")
def small_database(tmp_path_factory) -> Path:
    config = StudyConfig(
        name="arena", cases=("case1", "case3"), planners=("JumpAStar", "RRTConnect"),
        runs=1, time_limit=1.0, out=tmp_path_factory.mktemp("arena"),
    )  # fmt: skip
    return run_study(config, show_progress=False).database


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _wait_until_listening(port: int, server: subprocess.Popen, polls: int = 450) -> None:
    for _ in range(polls):
        assert server.poll() is None, server.communicate()[1]
        with socket.socket() as client:
            if client.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.2)
    raise AssertionError(f"Planner Arena did not listen on port {port} in {polls} tries")


def _group_is_gone(group: int) -> bool:
    try:
        os.killpg(group, 0)
    except ProcessLookupError:
        return True
    return False


def _end_group(process: subprocess.Popen) -> None:
    """End whatever is left of the process group that ``process`` leads, and reap it."""
    if not _group_is_gone(process.pid):
        os.killpg(process.pid, signal.SIGKILL)
    process.wait()


def _page_seen_by_chromium(url: str) -> str:
    """The page's DOM once its JavaScript has run, from a fresh headless Chromium.

    The app fills its page from the server over a websocket: a server slow to answer the
    first visit (it loads the database then) can leave the dump without the lists, so the
    page is loaded again, as a user would reload it, a few times at most."""
    for _ in range(5):
        dom = _dump_dom(url)
        if 'name="performance-planners"' in dom:
            break
    return dom


def _dump_dom(url: str) -> str:
    with tempfile.TemporaryDirectory() as profile:
        browser = subprocess.Popen(
            [CHROMIUM, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
             "--virtual-time-budget=15000", "--dump-dom", url],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
            start_new_session=True,
        )  # fmt: skip
        try:
            dom, _ = browser.communicate(timeout=120)
        finally:
            _end_group(browser)  # Chromium's helper processes share its process group
    return dom


@pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium (installed by .ci/run)")
@pytest.mark.skipif(
    find_spec("plannerarena") is None,
    reason="needs plannerarena (pip install '.[test]' installs it)",
)
def test_planner_arena_shows_our_planners_and_cases_in_a_browser(small_database, tmp_path):
    database = small_database
    with sqlite3.connect(database) as db:
        experiments = [name for (name,) in db.execute("SELECT name FROM experiments")]
        planners = [name for (name,) in db.execute("SELECT name FROM plannerConfigs")]
    port = _free_port()
    server = subprocess.Popen(
        [sys.executable, "-m", "gridplan_ompl.cli", "arena", str(database), "--port", str(port)],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True,
    )  # fmt: skip
    try:
        _wait_until_listening(port, server)
        dom = _page_seen_by_chromium(f"http://127.0.0.1:{port}/")
    finally:
        server.send_signal(signal.SIGINT)  # Ctrl-C, as a user stops it
        try:
            out, err = server.communicate(timeout=30)
            left_behind = not _group_is_gone(server.pid)
        finally:
            _end_group(server)
    assert server.returncode == 0, err
    assert "Warning" not in err and "Traceback" not in err, err
    assert f"Planner Arena on http://127.0.0.1:{port} with {database}" in out
    assert not left_behind  # Ctrl-C ended the server and all it had started
    # The "Overall performance" tab lists the database's problems and planners.
    problems = re.search(r'<select[^>]*id="performance-problem"[^>]*>(.*?)</select>', dom, re.S)
    assert problems, "no problem selector: Planner Arena did not load the database"
    assert re.findall(r'<option value="([^"]+)"', problems.group(1)) == experiments
    assert experiments == ["case1", "case1-paper-grid", "case3", "case3-paper-grid"]
    checked = re.findall(r'name="performance-planners" value="([^"]+)"', dom)
    assert sorted(set(checked)) == sorted(p.removeprefix("geometric_") for p in planners)
    assert sorted(set(checked)) == ["JumpAStar", "RRTConnect"]
    assert "Upload a database first" not in dom


def _refused(capsys, *args: str) -> str:
    """The one-line error of ``gridplan arena ARGS``, which must exit with status 2."""
    assert main(["arena", *args]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gridplan arena: error: ")
    return lines[0]


def test_arena_refuses_a_missing_or_foreign_database_and_a_busy_port(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    missing = _refused(capsys, str(tmp_path / "none.db"))
    assert "no database at" in missing and "gridplan compare" in missing
    assert "results/ace_lab/ace_lab.db" in _refused(capsys)  # the default study's database
    foreign = tmp_path / "notes.db"
    foreign.write_text("not a database")
    assert "not an OMPL benchmark database" in _refused(capsys, str(foreign))
    empty = tmp_path / "empty.db"
    sqlite3.connect(empty).close()
    assert "not an OMPL benchmark database" in _refused(capsys, str(empty))
    benchmark_db = tmp_path / "ok.db"
    with sqlite3.connect(benchmark_db) as db:
        db.execute("CREATE TABLE experiments (id INTEGER PRIMARY KEY, name TEXT)")
        db.execute("INSERT INTO experiments (name) VALUES ('case3')")
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        taken = _refused(capsys, str(benchmark_db), "--port", str(port))
    assert f"port {port} on 127.0.0.1 is in use" in taken


def _start_arena(database: Path, port: int) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "gridplan_ompl.cli", "arena", str(database), "--port", str(port)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )  # fmt: skip


def _after_one_ctrl_c(server: subprocess.Popen) -> tuple[int, str]:
    """Exit status and stderr of ``server`` after one SIGINT (it must end within 30 s)."""
    server.send_signal(signal.SIGINT)
    try:
        _, err = server.communicate(timeout=30)
    finally:
        _end_group(server)
    return server.returncode, err


def test_one_ctrl_c_stops_arena_while_it_starts(small_database):
    port = _free_port()
    server = _start_arena(small_database, port)
    assert server.stdout is not None
    # It prints this line just before the server starts.
    assert server.stdout.readline().startswith("Planner Arena on http://127.0.0.1:")
    status, err = _after_one_ctrl_c(server)
    assert status == 0 and err == "", err


async def _open_session(port: int, opened: threading.Event) -> None:
    """Keep a Shiny session open, as a browser tab does, until the server closes it."""
    async with websockets.connect(f"ws://127.0.0.1:{port}/websocket/") as session:
        await session.send('{"method": "init", "data": {}}')
        opened.set()
        with contextlib.suppress(websockets.ConnectionClosed):
            async for _ in session:
                pass


def test_one_ctrl_c_stops_arena_with_a_session_open(small_database):
    port = _free_port()
    server = _start_arena(small_database, port)
    try:
        _wait_until_listening(port, server)
        opened = threading.Event()
        with ThreadPoolExecutor(1) as pool:
            session = pool.submit(asyncio.run, _open_session(port, opened))
            assert opened.wait(30), session.exception()
            status, err = _after_one_ctrl_c(server)
            session.result(timeout=30)  # the server closed it
    finally:
        _end_group(server)
    assert status == 0 and err == "", err
