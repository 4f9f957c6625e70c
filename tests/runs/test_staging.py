"""The staging folder of a resumable run (gridplan_ompl.runs.staging.resumable): results kept as
they arrive and across a crash that cut one short, a folder of other settings or of another
version refused by name, and what an interrupted or failed run says it kept. Real files; the
studies and query runs that use it are tested with real faults in
tests/benchmark/test_distributed.py."""

from __future__ import annotations

import json
from importlib.metadata import version

import pytest

from gridplan_ompl.errors import GridplanInputError, GridplanTaskError
from gridplan_ompl.runs.staging import RESULTS_FILE, RUN_FILE, resumable, unfinished_results

SETTINGS = {"--runs": "2", "--planners": "JumpAStar,RRTstar"}


def _interrupted(folder, results, settings=SETTINGS, resume=False) -> KeyboardInterrupt:
    """A run of ``settings`` in ``folder`` that adds ``results``, then meets Ctrl-C."""
    with (
        pytest.raises(KeyboardInterrupt) as raised,
        resumable(folder, settings, resume, False, "task", "pass --force") as run,
    ):
        run.add(*results)
        raise KeyboardInterrupt
    return raised.value


def test_an_interrupted_run_keeps_its_results_and_says_so(tmp_path):
    folder = tmp_path / ".study.partial"
    interrupt = _interrupted(folder, [("case2", 1.5), ("case3", 2.5)])
    assert str(interrupt) == (
        f"the results of 2 tasks are kept in {folder}: the same command with --resume "
        "continues from there"
    )
    assert unfinished_results(folder) == [("case2", 1.5), ("case3", 2.5)]
    assert json.loads((folder / RUN_FILE).read_text()) == {
        "gridplan version": version("gridplan-ompl"),
        "OMPL version": version("ompl"),
        **SETTINGS,
    }


def test_a_result_cut_short_by_a_crash_is_dropped_and_the_run_goes_on_after_the_rest(tmp_path):
    folder = tmp_path / ".study.partial"
    _interrupted(folder, ["first", "second"])
    whole = (folder / RESULTS_FILE).read_bytes()
    with (folder / RESULTS_FILE).open("ab") as file:  # a third, its writer killed midway
        file.write(whole[:16])  # a result's header and the start of its data
    with resumable(folder, SETTINGS, True, False, "task", "pass --force") as run:
        assert run.kept == ["first", "second"]
        run.add("third")
        assert unfinished_results(folder) == ["first", "second", "third"]
    assert not folder.exists()  # a run that ends well leaves no staging folder


def test_a_run_interrupted_before_any_result_leaves_nothing(tmp_path):
    folder = tmp_path / ".study.partial"
    assert str(_interrupted(folder, [])) == ""  # the command says: nothing was written
    assert list(tmp_path.iterdir()) == []


def test_a_failed_task_is_reported_with_what_is_kept(tmp_path):
    folder = tmp_path / ".queries.csv.partial"
    with (
        pytest.raises(GridplanTaskError) as raised,
        resumable(folder, SETTINGS, False, False, "query", "delete it") as run,
    ):
        run.add(*range(20))
        raise GridplanTaskError("task 'queries on lines 22-41' failed: its worker died")
    assert str(raised.value) == (
        "task 'queries on lines 22-41' failed: its worker died; the results of 20 queries "
        f"are kept in {folder}: the same command with --resume continues from there"
    )


def test_a_folder_of_other_settings_or_another_version_is_refused_by_name(tmp_path):
    folder = tmp_path / ".study.partial"
    _interrupted(folder, ["kept"])
    other = SETTINGS | {"--runs": "3"}
    with pytest.raises(GridplanInputError) as raised:
        _interrupted(folder, ["mixed in"], other, resume=True)
    assert str(raised.value) == (
        f"folder {folder} holds an unfinished run of other settings (--runs: 2 there, 3 "
        "here); resume it with the settings it was started with, or pass --force to start "
        "over"
    )
    run_file = folder / RUN_FILE
    run_file.write_text(run_file.read_text().replace(version("gridplan-ompl"), "0.0.1"))
    with pytest.raises(GridplanInputError, match=r"\(gridplan version: 0\.0\.1 there, "):
        _interrupted(folder, ["mixed in"], resume=True)
    assert unfinished_results(folder) == ["kept"]  # nothing was mixed in


def test_a_new_run_refuses_an_unfinished_one_unless_told_to_start_over(tmp_path):
    folder = tmp_path / ".study.partial"
    _interrupted(folder, ["kept"])
    with pytest.raises(GridplanInputError) as raised:
        _interrupted(folder, ["new"])
    assert str(raised.value) == (
        f"folder {folder} holds an unfinished run; pass --resume to continue it, or pass "
        "--force to start over"
    )
    with resumable(folder, SETTINGS, False, True, "task", "pass --force") as run:
        assert run.kept == []
        run.add("new")
        assert unfinished_results(folder) == ["new"]
