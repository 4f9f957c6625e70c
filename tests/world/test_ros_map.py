"""ROS map_server maps: nav2's pixel rules, the map's placement, bad files, and planning on
a corridor map and on Nav2's depot map."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from ompl import base as ob
from PIL import Image

from gridplan_ompl import (
    GridAStar,
    GridplanInputError,
    JumpAStar,
    ModifiedAStar,
    load_robot,
    make_setup,
)
from gridplan_ompl.world import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    draw_floor_plan,
    load_world,
    occupancy_mesh_world,
)
from gridplan_ompl.world.ros_map import MAX_MAP_CELLS

from ..support.data import DEPOT
from ..support.maps import (
    CORRIDOR_ORIGIN,
    CORRIDOR_RESOLUTION,
    CORRIDOR_SIZE,
    LOWER_DOOR_ROWS,
    UPPER_DOOR_ROWS,
    WALL_COLUMNS,
    blocked_squares,
    path_clearance,
    pixel_centre,
    read_pgm,
    write_corridor_map,
    write_map_yaml,
    write_pgm,
)

IMAGE_MODES = {"L": 1, "LA": 2, "RGB": 3, "RGBA": 4}


def nav2_value(pixel: list[int], has_alpha: bool, mode: str, negate: bool, occ: float, free: float):
    """One pixel's OccupancyGrid value, transcribed from nav2_map_server's
    ``loadMapFromFile`` (map_io.cpp): 8-bit channels, alpha last when present."""
    colour = pixel[:-1] if has_alpha else pixel
    channels = [colour[0]] * 3 if len(colour) == 1 else list(colour)
    alpha = pixel[-1] if has_alpha else 255
    if mode == "trinary" and has_alpha:
        channels.append(alpha)
    shade = sum(channels) / len(channels) / 255
    occupancy = shade if negate else 1.0 - shade
    if mode == "trinary":
        return 100 if occ < occupancy else 0 if occupancy < free else -1
    if mode == "scale":
        if alpha != 255:
            return -1
        if occ < occupancy:
            return 100
        if occupancy < free:
            return 0
        return int(np.rint((occupancy - free) / (occ - free) * 100.0))
    percent = math.floor(shade * 255 + 0.5)  # std::round; shade * 255 is never a half
    return percent if 0 <= percent <= 100 else -1


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    image_mode=st.sampled_from(sorted(IMAGE_MODES)),
    mode=st.sampled_from(["trinary", "scale", "raw"]),
    negate=st.booleans(),
    thresholds=st.sampled_from([(0.65, 0.196), (0.65, 0.25), (0.9, 0.1), (0.51, 0.49)]),
    seed=st.integers(0, 2**32 - 1),
)
def test_cells_follow_nav2s_pixel_rules_and_costmap_reading(
    tmp_path_factory, image_mode, mode, negate, thresholds, seed
):
    folder = tmp_path_factory.mktemp("map")
    rng = np.random.default_rng(seed)
    height, width, channels = 7, 9, IMAGE_MODES[image_mode]
    pixels = rng.integers(0, 256, (height, width, channels), dtype=np.uint8)
    if channels in (2, 4):  # many opaque pixels, some translucent and transparent
        pixels[..., -1] = rng.choice([255, 255, 128, 0], (height, width))
    Image.fromarray(pixels.squeeze()).save(folder / "map.png")
    occupied, free = thresholds
    yaml = write_map_yaml(
        folder / "map.yaml", "map.png", mode=mode, negate=int(negate),
        occupied_thresh=occupied, free_thresh=free,
    )  # fmt: skip
    world = load_world(yaml)
    has_alpha = channels in (2, 4)
    for row in range(height):
        for column in range(width):
            value = nav2_value(
                pixels[row, column].tolist(), has_alpha, mode, negate, occupied, free
            )
            # Nav2's static layer: -1 unknown, >= 100 lethal, anything else free.
            expected = UNKNOWN if value == -1 else OCCUPIED if value >= 100 else FREE
            assert world.cells[column, height - 1 - row] == expected, (row, column, value)


def test_sixteen_bit_images_are_scaled_to_their_full_range(tmp_path):
    levels = np.array([[0, 20000, 30000, 40000, 50000, 65535]], dtype=">u2")
    (tmp_path / "deep.pgm").write_bytes(b"P5\n6 1\n65535\n" + levels.tobytes())
    world = load_world(write_map_yaml(tmp_path / "deep.yaml", "deep.pgm"))
    # Occupancy 1 - level / 65535: 1, 0.69 (> occupied_thresh 0.65), 0.54, 0.39, 0.24
    # (between the thresholds), 0 (< free_thresh 0.196).
    assert world.cells[:, 0].tolist() == [OCCUPIED, OCCUPIED, UNKNOWN, UNKNOWN, UNKNOWN, FREE]


def test_map_is_placed_by_origin_and_resolution_with_image_row_zero_at_the_top(tmp_path):
    world = load_world(write_corridor_map(tmp_path))
    width, height = CORRIDOR_SIZE
    (x0, y0), (x1, y1) = world.bounds
    assert (x0, y0) == CORRIDOR_ORIGIN
    assert (x1, y1) == pytest.approx(
        (CORRIDOR_ORIGIN[0] + width * CORRIDOR_RESOLUTION, CORRIDOR_ORIGIN[1] + height * 0.05)
    )
    assert world.grid.shape == (width, height)

    def cell_at(column: float, row: float) -> int:
        x, y = pixel_centre(column, row)
        return world.cells[int((x - x0) / world.resolution), int((y - y0) / world.resolution)]

    door_row = sum(UPPER_DOOR_ROWS) // 2
    wall_column = WALL_COLUMNS[0]
    assert cell_at(wall_column, door_row) == FREE
    assert cell_at(wall_column, sum(LOWER_DOOR_ROWS) // 2) == UNKNOWN
    assert cell_at(wall_column, height // 2 - 3) == OCCUPIED
    # The upper door is in the upper half of the map: high y.
    assert pixel_centre(wall_column, door_row)[1] > (y0 + y1) / 2


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"origin": "[0.0, 0.0, 0.3]"}, "yaw 0.3 rad is not supported"),
        ({"origin": "[0.0, 0.0]"}, "origin must be"),
        ({"mode": "fuzzy"}, "mode must be one of"),
        ({"negate": 2}, "negate must be 0 or 1"),
        ({"resolution": 0}, "resolution"),
        ({"free_thresh": 0.7}, "thresholds must satisfy"),
        ({"occupied_thresh": "high"}, "occupied_thresh must be a finite number"),
    ],
)
def test_bad_map_settings_are_refused(tmp_path, settings, message):
    write_corridor_map(tmp_path)
    yaml = write_map_yaml(tmp_path / "bad.yaml", "corridor.pgm", **settings)
    with pytest.raises(GridplanInputError, match=message):
        load_world(yaml)


def test_bad_map_files_are_refused(tmp_path):
    write_corridor_map(tmp_path)
    cases = {
        "missing.yaml": None,
        "nokey.yaml": "image: corridor.pgm\nresolution: 0.05\n",
        "list.yaml": "- 1\n- 2\n",
        "broken.yaml": "image: [unclosed\n",
    }
    messages = {
        "missing.yaml": "not found",
        "nokey.yaml": "lacks origin, negate, occupied_thresh, free_thresh",
        "list.yaml": "must be a map_server YAML mapping",
        "broken.yaml": "not valid YAML",
    }
    for name, text in cases.items():
        if text is not None:
            (tmp_path / name).write_text(text)
        with pytest.raises(GridplanInputError, match=messages[name]):
            load_world(tmp_path / name)


@pytest.mark.parametrize(
    ("image", "content", "message"),
    [
        ("absent.pgm", None, "absent.pgm .*not found"),
        ("text.pgm", b"this is not an image\n", "could not be read as an image"),
        ("truncated.pgm", b"P5\n40 30\n255\n" + bytes(100), "could not be decoded"),
        ("huge.pgm", f"P5\n10000 {MAX_MAP_CELLS // 10000 + 1}\n255\n".encode(), "more than"),
    ],
)
def test_images_that_do_not_match_their_yaml_are_refused(tmp_path, image, content, message):
    if content is not None:
        (tmp_path / image).write_bytes(content)
    yaml = write_map_yaml(tmp_path / "map.yaml", image)
    with pytest.raises(GridplanInputError, match=message):
        load_world(yaml)


def test_absolute_image_path_is_used_as_it_stands(tmp_path):
    write_corridor_map(tmp_path)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    yaml = write_map_yaml(elsewhere / "map.yaml", str(tmp_path / "corridor.pgm"))
    assert load_world(yaml).grid.shape == CORRIDOR_SIZE


def _plan(world, planner_class, start, goal):
    ss = make_setup(start=start, goal=goal, world=world)
    planner = planner_class(ss.getSpaceInformation(), resolution=CORRIDOR_RESOLUTION)
    ss.setPlanner(planner)
    assert ss.solve(10.0).getStatus() == ob.PlannerStatus.EXACT_SOLUTION
    return planner.last_path


CORRIDOR_START = pixel_centre(10, 40)  # left room, bottom
CORRIDOR_GOAL = pixel_centre(70, 40)  # right room, bottom


def _wall_crossing_rows(path: np.ndarray) -> np.ndarray:
    """Image rows at which the path crosses the middle of the dividing wall."""
    x_wall = pixel_centre(sum(WALL_COLUMNS) / 2 - 0.5, 0)[0]
    k = np.flatnonzero(np.diff(np.sign(path[:, 0] - x_wall)) != 0)
    t = (x_wall - path[k, 0]) / (path[k + 1, 0] - path[k, 0])
    y = path[k, 1] + t * (path[k + 1, 1] - path[k, 1])
    return CORRIDOR_SIZE[1] - (y - CORRIDOR_ORIGIN[1]) / CORRIDOR_RESOLUTION


@pytest.mark.parametrize("planner_class", [GridAStar, ModifiedAStar, JumpAStar])
def test_corridor_path_takes_the_door_off_the_straight_line_and_keeps_the_radius_off(
    tmp_path, planner_class
):
    world = load_world(write_corridor_map(tmp_path))
    robot = load_robot()
    path = _plan(world, planner_class, CORRIDOR_START, CORRIDOR_GOAL)
    rows = _wall_crossing_rows(path)
    assert len(rows) == 1 and UPPER_DOOR_ROWS[0] < rows[0] < UPPER_DOOR_ROWS[1]
    low, high = blocked_squares(world.grid.blocked, world.grid.origin, world.resolution)
    assert path_clearance(path, low, high, robot.radius) >= robot.radius

    # Unknown cells allowed: the lower door opens and the path is shorter through it.
    open_world = load_world(write_corridor_map(tmp_path), allow_unknown=True)
    shortcut = _plan(open_world, planner_class, CORRIDOR_START, CORRIDOR_GOAL)
    rows = _wall_crossing_rows(shortcut)
    assert len(rows) == 1 and LOWER_DOOR_ROWS[0] < rows[0] < LOWER_DOOR_ROWS[1]
    length = np.linalg.norm(np.diff(path, axis=0), axis=1).sum()
    assert np.linalg.norm(np.diff(shortcut, axis=0), axis=1).sum() < length - 1.0


def test_both_obstacle_representations_plan_the_same_path(tmp_path):
    world = load_world(write_corridor_map(tmp_path))
    mesh_world = occupancy_mesh_world(world)
    np.testing.assert_allclose(mesh_world.bounds, world.bounds)
    on_grid = _plan(world, JumpAStar, CORRIDOR_START, CORRIDOR_GOAL)
    on_mesh = _plan(mesh_world, JumpAStar, CORRIDOR_START, CORRIDOR_GOAL)
    np.testing.assert_allclose(on_mesh, on_grid)


def test_depot_is_read_with_its_own_thresholds():
    world = load_world(DEPOT)
    pixels = read_pgm(DEPOT.with_suffix(".pgm"))
    assert world.grid.shape == (pixels.shape[1], pixels.shape[0])
    # free_thresh 0.25: map_saver's unknown grey 205 (occupancy 0.196) reads as free.
    expected = np.where(pixels == 0, OCCUPIED, FREE)[::-1].T
    np.testing.assert_array_equal(world.cells, expected)


def test_show_draws_the_depot_the_right_way_up(tmp_path):
    """Rendered pixels at the world position of image pixels match the image: the image's
    top row lies at the largest y, as map_server places it."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from gridplan_ompl.cli.show import show_figure

    world = load_world(DEPOT)
    pixels = read_pgm(DEPOT.with_suffix(".pgm"))
    figure = show_figure(world, load_robot(), [])
    canvas = FigureCanvasAgg(figure)
    canvas.draw()
    rendered = np.asarray(canvas.buffer_rgba())[:, :, :3].mean(axis=2) / 255
    canvas_height = canvas.get_width_height()[1]
    ax = figure.axes[0]
    height = pixels.shape[0]
    # Pixels whose whole 5 x 5 neighbourhood has their value, so rendering cannot blur them.
    solid = {
        value: [
            (row, column)
            for row in range(2, height - 2)
            for column in range(2, pixels.shape[1] - 2)
            if (pixels[row - 2 : row + 3, column - 2 : column + 3] == value).all()
        ]
        for value in (0, 254)
    }
    rng = np.random.default_rng(0)
    for value, expect_dark in ((0, True), (254, False)):
        chosen = rng.choice(len(solid[value]), min(60, len(solid[value])), replace=False)
        for row, column in (solid[value][k] for k in chosen):
            x = world.grid.origin[0] + (column + 0.5) * world.resolution
            y = world.grid.origin[1] + (height - row - 0.5) * world.resolution
            px, py = ax.transData.transform((x, y))
            shade = rendered[int(canvas_height - py), int(px)]
            assert (shade < 0.3) == expect_dark, (row, column, shade)


def test_floor_plan_of_a_map_spans_its_bounds(tmp_path):
    from matplotlib.figure import Figure

    world = load_world(write_corridor_map(tmp_path))
    ax = Figure().add_subplot()
    draw_floor_plan(ax, world, load_robot())
    (x0, y0), (x1, y1) = world.bounds
    assert ax.get_xlim()[0] < x0 < x1 < ax.get_xlim()[1]
    assert ax.get_ylim()[0] < y0 < y1 < ax.get_ylim()[1]  # y grows upwards
    assert ax.images[0].get_extent() == [x0, x1, y0, y1]


def test_write_pgm_matches_pillows_reading(tmp_path):
    pixels = np.arange(12, dtype=np.uint8).reshape(3, 4) * 20
    write_pgm(tmp_path / "p.pgm", pixels)
    np.testing.assert_array_equal(np.asarray(Image.open(tmp_path / "p.pgm")), pixels)
