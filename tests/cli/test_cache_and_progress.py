"""``--no-cache`` keeps the disk cache of grids out of a run; a grid build draws a progress
bar on a terminal."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

from gridplan_ompl.cli import main, options

from ..support.data import MOVINGAI

ARENA = MOVINGAI / "arena.map.scen"


def cached_grids(folder: Path) -> list[Path]:
    return sorted((folder / "grids").glob("*.npz"))


def test_no_cache_neither_writes_nor_reads_the_grid_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("GRIDPLAN_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("GRIDPLAN_NO_CACHE")  # the test suite's own setting
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["movingai", "--no-cache", str(ARENA)]) == 0
        assert cached_grids(tmp_path) == []
        monkeypatch.delenv("GRIDPLAN_NO_CACHE")  # as a new process of the command starts
        assert main(["movingai", str(ARENA)]) == 0
        assert len(cached_grids(tmp_path)) == 1


class Terminal(io.StringIO):
    """stderr as a terminal: tqdm draws only there."""

    def isatty(self) -> bool:
        return True


def test_a_grid_build_draws_a_progress_bar_on_a_terminal(monkeypatch):
    monkeypatch.setattr(options, "BUILD_BAR_DELAY", 0.0)
    terminal = Terminal()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(terminal):
        assert main(["movingai", "--no-cache", str(ARENA)]) == 0
    drawn = terminal.getvalue()
    assert "building the grid" in drawn and "cell" in drawn
    plain = io.StringIO()  # not a terminal: no bar
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(plain):
        assert main(["movingai", "--no-cache", str(ARENA)]) == 0
    assert plain.getvalue() == ""
