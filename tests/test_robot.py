"""The robot description: values from the shipped URDF, clear errors for broken files; and
robots read once are read back from the cache folder: equal, without yourdfpy, keyed by the
file's content; a broken or unwritable cache changes nothing but speed."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from gridplan_ompl import GridplanInputError, load_robot
from gridplan_ompl.resources import default_robot_file


def test_turtlebot2_dimensions_and_limits_come_from_the_urdf(turtlebot):
    assert turtlebot.radius == pytest.approx(0.177)
    assert turtlebot.height == pytest.approx(0.40)
    assert 0 < turtlebot.ground_clearance < 0.02
    assert turtlebot.wheel_radius == pytest.approx(0.035)
    assert turtlebot.wheel_separation == pytest.approx(0.230)
    assert turtlebot.max_linear_speed == pytest.approx(0.7)
    assert turtlebot.max_angular_speed == pytest.approx(math.pi)
    assert turtlebot.max_wheel_speed == pytest.approx(20.0)
    assert turtlebot.max_wheel_acceleration == pytest.approx(28.5)
    assert turtlebot.wheel_joints == ("wheel_left_joint", "wheel_right_joint")


def test_mass_is_the_sum_of_the_links_masses_and_the_inertia_a_rigid_bodys(turtlebot):
    masses = [float(m.get("value")) for m in ET.parse(default_robot_file()).iter("mass")]
    assert len(masses) == 6  # body, plate stack, two wheels, two casters
    assert turtlebot.mass == pytest.approx(sum(masses))
    # The robot is left-right symmetric and its mass sits low, inside the body cylinder.
    x, y, z = turtlebot.centre_of_mass
    assert abs(x) < 1e-3 and y == pytest.approx(0, abs=1e-12)
    assert turtlebot.ground_clearance < z < turtlebot.height / 2
    inertia = np.array(turtlebot.inertia)
    np.testing.assert_allclose(inertia, inertia.T)
    moments = np.linalg.eigvalsh(inertia)
    assert moments.min() > 0 and 2 * moments.max() <= moments.sum()
    # Bounds for the yaw inertia: at most all mass on the body cylinder's rim, at least
    # the base and stack as uniform discs of the Kobuki's radius.
    assert 0.5 * turtlebot.mass * 0.15**2 < inertia[2, 2] < turtlebot.mass * turtlebot.radius**2


def _edited_urdf(tmp_path: Path, old: str, new: str) -> Path:
    text = default_robot_file().read_text()
    assert old in text
    path = tmp_path / "robot.urdf"
    path.write_text(text.replace(old, new))
    return path


def test_a_different_radius_in_the_file_is_read(tmp_path):
    robot = load_robot(_edited_urdf(tmp_path, 'radius="0.177"', 'radius="0.25"'))
    assert robot.radius == pytest.approx(0.25)


def test_the_body_cylinder_is_placed_by_its_full_pose(tmp_path, turtlebot):
    body = '<origin xyz="0 0 0.1949" rpy="0 0 0"/>'
    upside_down = body.replace('rpy="0 0 0"', 'rpy="3.14159265 0 0.7"')
    robot = load_robot(_edited_urdf(tmp_path, body, upside_down))
    assert (robot.radius, robot.height, robot.ground_clearance) == pytest.approx(
        (turtlebot.radius, turtlebot.height, turtlebot.ground_clearance)
    )


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        (
            '<max_linear_speed value="0.7"/>',
            '<max_linear_speed value="-0.7"/>',
            "finite number > 0",
        ),
        ('<max_linear_speed value="0.7"/>', '<max_linear_speed value="fast"/>', "not a number"),
        ('<max_linear_speed value="0.7"/>', '<max_linear_speed value="nan"/>', "got nan"),
        ('<max_wheel_acceleration value="28.5"/>', "", "max_wheel_acceleration"),
        ('type="continuous"', 'type="fixed"', "two continuous wheel joints"),
        ('radius="0.177"', 'radius="0"', "radius of the collision cylinder.*> 0"),
        ("</robot>", "", "not valid XML"),
        ('<joint name="base_joint"', "<joint", "not a valid URDF"),
        ('radius="0.177" length', 'radius="wide" length', "not a valid URDF"),
        (
            '<origin xyz="0 0 0.0102" rpy="0 0 0"/>',
            '<origin xyz="0 0 0.0102" rpy="0.3 0 0"/>',
            "not vertical",
        ),
        ('<origin xyz="0 0 0.1949"', '<origin xyz="0.05 0 0.1949"', "off the robot's origin"),
        ('<origin xyz="0 0 0.0102"', '<origin xyz="0 0 -0.02"', "below the floor"),
        ('<axis xyz="0 0 1"/>', '<axis xyz="1 0 0"/>', r"left \(\+y\) axis"),
        ('<axis xyz="0 0 1"/>', '<axis xyz="0 0 -1"/>', "would not drive forward"),
        ('<limit effort="6.0" velocity="20.0"/>', "", "has no <limit>"),
        ('<mass value="2.18"/>', '<mass value="0"/>', "mass of link 'base_link'.*> 0"),
        ('ixx="0.019055"', 'ixx="-0.019055"', "inertia of link 'base_link' is not a rigid"),
        ('izz="0.033764"', 'izz="0.05"', "each at most the sum of the other two"),
    ],
)
def test_broken_robot_files_get_errors_naming_the_problem(tmp_path, old, new, message):
    path = _edited_urdf(tmp_path, old, new)
    with pytest.raises(GridplanInputError, match=message) as error:
        load_robot(path)
    assert str(path) in str(error.value)
    assert "\n" not in str(error.value)


def test_missing_robot_file_is_reported(tmp_path):
    with pytest.raises(GridplanInputError, match="not found"):
        load_robot(tmp_path / "nope.urdf")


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
