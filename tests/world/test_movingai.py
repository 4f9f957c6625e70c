"""MovingAI benchmark files: .map worlds (point robot, y down the file), .scen queries,
the precision of the published lengths, and malformed files."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from gridplan_ompl import GridplanInputError, load_robot, make_setup
from gridplan_ompl.cli import main
from gridplan_ompl.runs.queries import solve_queries
from gridplan_ompl.world import (
    load_movingai_map,
    load_movingai_queries,
    load_scenarios,
    load_world,
    own_scenarios,
)
from gridplan_ompl.world.movingai import (
    LengthFormat,
    check_queries_fit,
    length_format,
    map_beside,
)

from ..support.data import MOVINGAI
from ..support.gridworld import read_movingai_map

MAPS = ("arena", "den312d")


@pytest.mark.parametrize("name", MAPS)
def test_map_cells_are_the_files_characters_with_x_the_column_and_y_the_row(name):
    world = load_world(MOVINGAI / f"{name}.map")
    np.testing.assert_array_equal(~world.grid.blocked, read_movingai_map(MOVINGAI / f"{name}.map"))
    width, height = world.grid.shape
    # Cell (x, y) is the unit square around (x, y): scenario points are cell centres.
    assert world.bounds == ((-0.5, -0.5), (width - 0.5, height - 0.5))
    assert world.y_down and world.point_robot


def test_crlf_files_read_the_same(tmp_path):
    text = (MOVINGAI / "arena.map").read_text()
    crlf = tmp_path / "arena.map"
    crlf.write_bytes(text.replace("\n", "\r\n").encode())
    np.testing.assert_array_equal(
        load_movingai_map(crlf).grid.blocked, load_movingai_map(MOVINGAI / "arena.map").grid.blocked
    )
    scen = tmp_path / "arena.map.scen"
    scen.write_bytes((MOVINGAI / "arena.map.scen").read_text().replace("\n", "\r\n").encode())
    assert load_movingai_queries(scen) == load_movingai_queries(MOVINGAI / "arena.map.scen")


@pytest.mark.parametrize("name", MAPS)
def test_the_optimal_lengths_need_y_counted_down_from_the_top_row(name):
    """Read with y counted up from the bottom row, some scenario starts or goals would
    stand on blocked cells; read as documented, none do."""
    world = load_movingai_map(MOVINGAI / f"{name}.map")
    queries = load_movingai_queries(MOVINGAI / f"{name}.map.scen")
    check_queries_fit(queries, world)
    blocked, height = world.grid.blocked, world.grid.shape[1]
    flipped = [
        q for q in queries if blocked[q.start[0], height - 1 - q.start[1]]
        or blocked[q.goal[0], height - 1 - q.goal[1]]
    ]  # fmt: skip
    assert flipped


def test_the_robot_is_a_point():
    world = load_movingai_map(MOVINGAI / "arena.map")
    robot = load_robot()
    assert world.robot_radius(robot) == 0.0
    assert world.robot_radius(robot, safety_margin=0.1) == 0.1
    free = np.argwhere(~world.grid.blocked)
    x, y = next((x, y) for x, y in free if world.grid.blocked[x + 1, y])
    ss = make_setup(start=(x, y), goal=(x, y), world=world, robot=robot)
    si = ss.getSpaceInformation()
    state = si.allocState()
    # On the edge of the blocked cell: valid for a point, a disk would overlap it.
    state[0], state[1] = x + 0.5, y
    assert si.isValid(state)
    state[0] = x + 0.5 + 1e-9
    assert not si.isValid(state)


def test_scenarios_are_named_by_line_number_and_found_beside_the_map():
    path = MOVINGAI / "arena.map.scen"
    assert own_scenarios(MOVINGAI / "arena.map") == path
    assert map_beside(path, load_movingai_queries(path)) == MOVINGAI / "arena.map"
    scenarios = load_scenarios(path)
    lines = path.read_text().splitlines()
    fields = lines[4].split("\t")  # line 5
    assert scenarios["5"].start == (float(fields[4]), float(fields[5]))
    assert scenarios["5"].goal == (float(fields[6]), float(fields[7]))
    assert len(scenarios) == len(lines) - 1


def test_map_named_by_the_queries_is_looked_up_beside_the_scenario_file(tmp_path):
    scen = tmp_path / "queries.scen"
    scen.write_text("version 1\n0\tmaps/dao/arena.map\t49\t49\t1\t11\t1\t12\t1\n")
    assert map_beside(scen, load_movingai_queries(scen)) == tmp_path / "arena.map"


ROOT_TWO = math.sqrt(2)
# Wrong octile lengths a checker must still catch: one diagonal too many, a diagonal as
# two straight moves, three straight moves for two diagonals.
WRONG_BY = (ROOT_TWO, 2 - ROOT_TWO, 3 - 2 * ROOT_TWO)


def test_the_length_format_is_read_from_every_length_of_the_file():
    assert length_format(["1.00000000", "123.45678901"]) == LengthFormat(fixed=True, digits=8)
    # %g drops trailing zeros: every length exact to the most digits any of them shows.
    assert length_format(["3.41421", "127.87", "2", "0"]) == LengthFormat(fixed=False, digits=6)
    assert length_format(["2", "3"]) == LengthFormat(fixed=False, digits=1)


@pytest.mark.parametrize("length", [1.0, 11.89949493, 356.41125488, 1503.60129699])
def test_a_fixed_decimal_tolerance_is_half_a_digit_plus_the_generators_sqrt2(length):
    tolerance = LengthFormat(fixed=True, digits=8).tolerance(length)
    # A path of length L has at most L / sqrt(2) diagonals, each summed 3.7e-10 short.
    assert tolerance >= 5e-9 + length / ROOT_TWO * (ROOT_TWO - 1.414213562)
    assert tolerance < 5e-9 + length / ROOT_TWO * (ROOT_TWO - 1.414213562) + 1e-9


@pytest.mark.parametrize("length", [3.41421, 125.971, 999.999, 2300.0])
def test_a_percent_g_tolerance_covers_a_float32_running_sum_and_stays_below_0_17(length):
    tolerance = LengthFormat(fixed=False, digits=6).tolerance(length)
    half_digit = 0.5 * 10.0 ** (math.floor(math.log10(length)) - 5)
    # Each float32 addition rounds by at most 2^-24 of its partial sum, at most L.
    assert tolerance >= half_digit + 2.0**-24 * length * (length + 1) / 2
    assert tolerance < min(WRONG_BY)


def _octile(straight: int, diagonal: int) -> float:
    return straight + diagonal * ROOT_TWO


def test_an_exact_length_that_a_float32_sum_printed_on_the_other_side_matches(tmp_path):
    """An exact 235.764502 (100 straight moves and 96 diagonals) printed 235.764, as a dao
    file does: half a unit in the last digit alone would call it a mismatch."""
    scen = _write(
        tmp_path, "open.map.scen",
        "version 1\n0\topen.map\t197\t97\t0\t0\t196\t96\t235.764\n"
        "0\topen.map\t197\t97\t0\t0\t1\t1\t1.41421\n",
    )  # fmt: skip
    query, other = load_movingai_queries(scen)
    exact = _octile(100, 96)
    assert abs(exact - 235.764) > 0.5e-3 and query.matches(exact)
    assert other.matches(ROOT_TWO)
    for wrong in WRONG_BY:
        assert not query.matches(exact + wrong) and not query.matches(exact - wrong)


@pytest.fixture(scope="module")
def boston(tmp_path_factory):
    """Real lines of a city map (every tenth, and the 20 longest) with ModifiedAStar's
    lengths for them."""
    lines = (MOVINGAI / "Boston_0_256.map.scen").read_text().splitlines()
    chosen = sorted({*range(1, len(lines), 10), *range(len(lines) - 20, len(lines))})
    scen = tmp_path_factory.mktemp("boston") / "Boston_0_256.map.scen"
    scen.write_text("\n".join([lines[0], *(lines[k] for k in chosen)]) + "\n")
    queries = load_movingai_queries(scen)
    world = load_movingai_map(MOVINGAI / "Boston_0_256.map")
    return queries, solve_queries(world, queries, "ModifiedAStar", 10.0)


def test_real_city_map_lines_match_the_optimal_lengths(boston):
    queries, results = boston
    assert len(queries) > 100 and all(result.solved for result in results)
    assert max(query.optimal_length for query in queries) > 350
    assert [q.line for q, r in zip(queries, results, strict=True) if not q.matches(r.length)] == []
    # Those 8 decimals are not the exact length: the city files sum sqrt(2) as 1.414213562.
    differences = [abs(r.length - q.optimal_length) for q, r in zip(queries, results, strict=True)]
    assert max(differences) > 1e-8


def test_planted_wrong_lengths_on_city_map_lines_are_mismatches(boston, tmp_path):
    queries, results = boston
    for wrong in WRONG_BY:
        planted = [
            f"0\tBoston_0_256.map\t256\t256\t{q.start[0]}\t{q.start[1]}\t{q.goal[0]}\t"
            f"{q.goal[1]}\t{q.optimal_length + sign * wrong:.8f}"
            for q in queries
            for sign in (1, -1)
            if q.optimal_length >= wrong
        ]
        scen = _write(tmp_path, "planted.scen", "version 1\n" + "\n".join(planted) + "\n")
        by_query = {(q.start, q.goal): r.length for q, r in zip(queries, results, strict=True)}
        wrongly = load_movingai_queries(scen)
        assert wrongly[0].tolerance < 1e-6
        assert [q.line for q in wrongly if q.matches(by_query[(q.start, q.goal)])] == []


def test_movingai_lists_planted_mismatches_with_both_lengths_and_exits_1(tmp_path, capsys):
    lines = (MOVINGAI / "arena.map.scen").read_text().splitlines()
    planted = {}
    for k, wrong in zip((40, 90, 150), WRONG_BY, strict=True):
        fields = lines[k].split("\t")
        planted[k + 1] = (float(fields[8]), float(fields[8]) + wrong)
        lines[k] = "\t".join([*fields[:8], f"{float(fields[8]) + wrong:g}"])
    scen = _write(tmp_path, "arena.map.scen", "\n".join(lines) + "\n")
    (tmp_path / "arena.map").write_bytes((MOVINGAI / "arena.map").read_bytes())
    assert main(["movingai", str(scen)]) == 1
    out = capsys.readouterr().out
    assert f"matching    {len(lines) - 4} of {len(lines) - 1} lengths match" in out
    mismatch = (
        r"^  line (\d+): .*: ours (\d+\.\d{8}), published (\d+\.\d{8}) \(printed [\d.]+\), "
        r"ours - published ([-+][\d.e-]+), tolerance"
    )
    listed = re.findall(mismatch, out, re.M)
    assert [int(line) for line, *_ in listed] == sorted(planted)
    for line, ours, published, difference in listed:
        optimal, wrong = planted[int(line)]
        assert float(ours) == pytest.approx(optimal, abs=1e-4)
        assert float(published) == pytest.approx(wrong, abs=1e-4)
        assert float(difference) == pytest.approx(float(ours) - float(published), rel=1e-2)
    # The tolerance is stated in the output, and the largest difference among matches.
    assert re.search(r"^tolerance   [\d.e-]+ to [\d.e-]+: half a unit in the last", out, re.M)
    assert re.search(r"lengths match the published optimal length \(largest \|ours", out)


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


GOOD_MAP = "type octile\nheight 2\nwidth 3\nmap\n..@\n.T.\n"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "the header must be"),
        ("type octile\nheight 2\nwidth 3\n..@\n.T.\n", "line 4 is '..@'"),
        ("type octile\nheight two\nwidth 3\nmap\n..@\n.T.\n", "height: expected a whole number"),
        ("type octile\nlength 2\nwidth 3\nmap\n..@\n.T.\n", "line 2 is 'length 2'"),
        ("type tile\nheight 2\nwidth 3\nmap\n..@\n.T.\n", "only 'type octile'"),
        ("type octile\nheight 3\nwidth 3\nmap\n..@\n.T.\n", "says 3 rows, the file has 2"),
        ("type octile\nheight 2\nwidth 3\nmap\n..@\n.T\n", r"row 1 \(line 6\) has 2 characters"),
        ("type octile\nheight 2\nwidth 3\nmap\n..@\n.X.\n", "unknown terrain 'X' at x = 1"),
    ],
)
def test_malformed_maps_are_refused(tmp_path, text, message):
    with pytest.raises(GridplanInputError, match=message):
        load_movingai_map(_write(tmp_path, "bad.map", text))


def test_a_good_small_map_reads(tmp_path):
    world = load_movingai_map(_write(tmp_path, "small.map", GOOD_MAP + "\n\n"))
    np.testing.assert_array_equal(
        world.grid.blocked, [[False, False], [False, True], [True, False]]
    )


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("version 1\n", "holds no queries"),
        ("version 1\n0\tsmall.map\t3\t2\t0\t0\t1\t1\n", "line 2 has 8 fields, a query needs 9"),
        ("version 1\n0\tsmall.map\t3\t2\t0\t0\t1\tone\t1\n", "line 2: expected a whole number"),
        ("version 1\n0\tsmall.map\t3\t2\t0\t0\t1\t1\t-2\n", "optimal length must be a number >= 0"),
        ("version 1\n0\tsmall.map\t3\t2\t0\t0\t1\t1\tnan\n", "optimal length must be a number"),
    ],
)
def test_malformed_scenario_lines_are_refused(tmp_path, text, message):
    with pytest.raises(GridplanInputError, match=message):
        load_movingai_queries(_write(tmp_path, "bad.scen", text))


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("0\tsmall.map\t4\t2\t0\t0\t1\t1\t1.41421", "is for a 4 x 2 map"),
        ("0\tsmall.map\t3\t2\t0\t5\t1\t1\t1.41421", r"start \(0, 5\) lies off the map"),
        ("0\tsmall.map\t3\t2\t0\t0\t2\t0\t1.41421", r"goal \(2, 0\) is a blocked cell"),
    ],
)
def test_queries_that_do_not_fit_their_map_are_refused(tmp_path, line, message):
    world = load_movingai_map(_write(tmp_path, "small.map", GOOD_MAP))
    queries = load_movingai_queries(_write(tmp_path, "small.map.scen", f"version 1\n{line}\n"))
    with pytest.raises(GridplanInputError, match=message):
        check_queries_fit(queries, world)
