"""Robots read once are read back from the cache folder: equal, without yourdfpy, keyed
by the file's content; a broken or unwritable cache changes nothing but speed."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from gridplan_ompl import GridplanInputError, load_robot
from gridplan_ompl.resources import default_robot_file


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    folder = tmp_path / "cache"
    monkeypatch.setenv("GRIDPLAN_CACHE_DIR", str(folder))
    return folder


def kept_files(cache: Path) -> list[Path]:
    return sorted((cache / "robots").glob("*.json"))


def copy_of_the_robot(tmp_path: Path, old: str = "", new: str = "") -> Path:
    path = tmp_path / "robot.urdf"
    path.write_text(default_robot_file().read_text().replace(old, new))
    return path


def test_a_robot_read_back_from_the_cache_equals_the_one_read_from_its_file(
    cache, turtlebot, tmp_path
):
    path = copy_of_the_robot(tmp_path)
    first = load_robot(path)
    assert len(kept_files(cache)) == 1
    again = load_robot(path)
    assert again == first
    assert again.source == path
    assert first == type(turtlebot)(**{**turtlebot.__dict__, "source": path})


def test_a_second_process_reads_the_robot_without_yourdfpy(cache):
    script = (
        "import json, sys; from gridplan_ompl import load_robot; r = load_robot(); "
        "print(json.dumps([r.radius, 'yourdfpy' in sys.modules, 'trimesh' in sys.modules]))"
    )
    runs = [
        json.loads(
            subprocess.run(
                [sys.executable, "-c", script], capture_output=True, text=True, check=True
            ).stdout
        )
        for _ in range(2)
    ]
    assert runs == [[0.177, True, True], [0.177, False, False]]


def test_an_edited_file_is_read_again(cache, tmp_path):
    path = copy_of_the_robot(tmp_path)
    assert load_robot(path).radius == pytest.approx(0.177)
    path.write_text(path.read_text().replace('radius="0.177"', 'radius="0.25"'))
    assert load_robot(path).radius == pytest.approx(0.25)
    assert len(kept_files(cache)) == 2


def test_a_file_that_fails_to_read_is_not_kept_and_fails_again(cache, tmp_path):
    path = copy_of_the_robot(tmp_path, 'radius="0.177"', 'radius="0"')
    for _ in range(2):
        with pytest.raises(GridplanInputError, match="radius"):
            load_robot(path)
    assert kept_files(cache) == []


def test_a_damaged_cache_file_is_read_past_and_replaced(cache, tmp_path):
    path = copy_of_the_robot(tmp_path)
    expected = load_robot(path)
    (kept,) = kept_files(cache)
    for damage in ("{not json", json.dumps({"radius": 0.177}), json.dumps([1, 2])):
        kept.write_text(damage)
        assert load_robot(path) == expected
        assert json.loads(kept.read_text())["radius"] == expected.radius


def test_a_cache_folder_that_cannot_be_written_only_costs_time(tmp_path, monkeypatch):
    blocker = tmp_path / "a file"
    blocker.write_text("")
    monkeypatch.setenv("GRIDPLAN_CACHE_DIR", str(blocker / "cache"))  # under a file
    path = copy_of_the_robot(tmp_path)
    assert load_robot(path).radius == pytest.approx(0.177)
    assert load_robot(path).radius == pytest.approx(0.177)


def test_a_cache_file_that_cannot_be_replaced_leaves_no_half_written_file(cache, tmp_path):
    path = copy_of_the_robot(tmp_path)
    load_robot(path)
    (kept,) = kept_files(cache)
    kept.unlink()
    (kept / "in the way").mkdir(parents=True)  # a folder where the file goes: replace fails
    assert load_robot(path).radius == pytest.approx(0.177)
    assert sorted(p.name for p in (cache / "robots").iterdir()) == [kept.name]
