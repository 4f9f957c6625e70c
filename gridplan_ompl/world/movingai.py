"""MovingAI grid benchmarks: ``.map`` files as worlds and ``.scen`` files as queries.

Formats (movingai.com/benchmarks/formats.html): a ``.map`` has the header lines ``type
octile``, ``height H``, ``width W``, ``map``, then H rows of W characters, ``.`` ``G``
``S`` passable and ``@`` ``O`` ``T`` ``W`` blocked (CRLF line ends are accepted). A
``.scen`` has an optional ``version`` line, then one query a line: bucket, map, map width,
map height, start x, start y, goal x, goal y, optimal length (tab-separated).

Coordinates: x is the column and y the row, both counted from 0 at the top-left cell, and
the world's metres are cells: cell (x, y) is the unit square centred on (x, y), so a
``.scen`` query's start and goal are used as they stand. y therefore grows downwards,
and floor plans are drawn that way up. The optimal lengths confirm this reading (and
not y counted from the bottom row): they are 8-connected path lengths with diagonal
moves of sqrt(2) that never cut a blocked corner, ModifiedAStar's move rules, on this
grid. The robot is a point (its radius is ignored), as the benchmark counts.

The published lengths are not exact (``length_tolerance``): the files print either a
fixed number of decimals (8 in the city maps' files) or ``%g`` (6 significant digits in
the dao maps' files) of a value their generator summed move by move. In every line of
the city maps Boston_0_256 and Paris_1_1024 (4,710 lines) the printed value is exactly
the double-precision sum with sqrt(2) taken as 1.414213562, which falls short by 3.7e-10
per diagonal (3.1e-7 on a 1,481-cell Paris path); a float32 running sum (diagonals
first) prints other digits in 4,650 of those lines, off by up to 0.02. The dao files
print too few digits to tell how they were summed; they are read as float32 running
sums in an unknown order, which some lines need (an exact 235.764502 printed 235.764).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import GridplanInputError
from .names import world_name
from .occupancy import FREE, OCCUPIED, OccupancyWorld

PASSABLE = ".GS"
BLOCKED = "@OTW"
# The benchmark's generator sums a diagonal move as this, not sqrt(2) (see the module).
GENERATOR_ROOT_TWO = 1.414213562
# Unit roundoff of float64 and float32 sums, and float32's error in sqrt(2).
DOUBLE_UNIT, SINGLE_UNIT = 2.0**-53, 2.0**-24
SINGLE_ROOT_TWO_ERROR = abs(float(np.float32(math.sqrt(2))) - math.sqrt(2))


@dataclass(frozen=True)
class MovingAIQuery:
    """One ``.scen`` line. ``printed`` is its optimal length as the file prints it, and
    ``tolerance`` how far a correct length may lie from that (see ``length_tolerance``)."""

    line: int  # line number in the file, from 1
    bucket: int
    map_name: str
    map_size: tuple[int, int]  # width, height
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float
    printed: str
    tolerance: float

    @property
    def name(self) -> str:
        """The scenario's name: its line number in the ``.scen`` file."""
        return str(self.line)

    def matches(self, length: float) -> bool:
        """Does ``length`` equal the published optimal length, within the file's precision?"""
        return abs(length - self.optimal_length) <= self.tolerance


def load_movingai_map(path: Path) -> OccupancyWorld:
    """Read a MovingAI ``.map`` file as a point-robot OccupancyWorld (see the module)."""
    where = f"MovingAI map {path}"
    lines = _lines(path, where)
    fields = {}
    for number, line in enumerate(lines[:3], start=1):
        words = line.split()
        if len(words) != 2 or words[0] not in ("type", "height", "width"):
            raise _header_error(where, number, line)
        fields[words[0]] = words[1]
    if len(lines) < 4 or lines[3].strip() != "map" or len(fields) != 3:
        raise _header_error(where, 4, lines[3] if len(lines) > 3 else "")
    if fields["type"] != "octile":
        raise GridplanInputError(f"{where}: only 'type octile' maps are supported")
    height, width = (_count(fields[key], f"{where}: {key}") for key in ("height", "width"))
    if not (height and width):
        raise GridplanInputError(
            f"{where}: the header says {width} x {height} cells; a map needs one at least"
        )
    rows = lines[4:]
    while rows and not rows[-1].strip():
        rows.pop()
    if len(rows) != height:
        raise GridplanInputError(
            f"{where}: the header says {height} rows, the file has {len(rows)}"
        )
    for y, row in enumerate(rows):
        if len(row) != width:
            raise GridplanInputError(
                f"{where}: row {y} (line {y + 5}) has {len(row)} characters, "
                f"the header says {width}"
            )
    terrain = np.frombuffer("".join(rows).encode("utf-32-le"), dtype=np.uint32)
    terrain = terrain.reshape(height, width)  # [y, x]
    known = np.isin(terrain, [ord(c) for c in PASSABLE + BLOCKED])
    if not known.all():
        y, x = np.argwhere(~known)[0]
        raise GridplanInputError(
            f"{where}: row {y} (line {y + 5}) has the unknown terrain {rows[y][x]!r} at "
            f"x = {x}; passable are {PASSABLE!r}, blocked {BLOCKED!r}"
        )
    cells = np.where(np.isin(terrain, [ord(c) for c in BLOCKED]), OCCUPIED, FREE).T  # [x, y]
    return OccupancyWorld(
        cells,
        origin=(-0.5, -0.5),
        resolution=1.0,
        point_robot=True,
        y_down=True,
        name=world_name(path),
        source=path,
        kind="MovingAI map",
    )


def load_movingai_queries(path: Path) -> list[MovingAIQuery]:
    """Every query of a ``.scen`` file; GridplanInputError naming a malformed line."""
    where = f"MovingAI scenario file {path}"
    lines = _lines(path, where)
    first = 1 if lines and lines[0].split()[:1] == ["version"] else 0
    parsed = []
    for number, line in enumerate(lines[first:], start=first + 1):
        if not line.strip():
            continue
        fields = line.split("\t") if "\t" in line else line.split()
        if len(fields) != 9:
            raise GridplanInputError(
                f"{where}: line {number} has {len(fields)} fields, a query needs 9 (bucket, map, "
                "width, height, start x, start y, goal x, goal y, optimal length)"
            )
        what = f"{where}: line {number}"
        bucket, width, height, sx, sy, gx, gy = (
            _count(fields[k], what) for k in (0, 2, 3, 4, 5, 6, 7)
        )
        length = fields[8].strip()
        try:
            optimal = float(length)
        except ValueError:
            optimal = math.nan
        if not (math.isfinite(optimal) and optimal >= 0):
            raise GridplanInputError(
                f"{what}: the optimal length must be a number >= 0, got {length!r}"
            )
        parsed.append((number, bucket, fields[1], (width, height), (sx, sy), (gx, gy), length))
    if not parsed:
        raise GridplanInputError(f"{where} holds no queries")
    lengths = length_format([entry[-1] for entry in parsed])
    return [
        MovingAIQuery(
            *entry[:-1],
            optimal_length=float(entry[-1]),
            printed=entry[-1],
            tolerance=lengths.tolerance(float(entry[-1])),
        )
        for entry in parsed
    ]


@dataclass(frozen=True)
class LengthFormat:
    """How a ``.scen`` file prints its optimal lengths: ``digits`` decimals when
    ``fixed`` (sums in double precision), else ``%g`` with ``digits`` significant digits
    (float32 sums)."""

    fixed: bool
    digits: int

    def tolerance(self, printed: float) -> float:
        """``length_tolerance`` of a length printed in this format."""
        if self.fixed:
            return length_tolerance(printed, 10.0**-self.digits, single=False)
        exponent = math.floor(math.log10(printed)) if printed > 0 else 0
        return length_tolerance(printed, 10.0 ** (exponent - self.digits + 1), single=True)

    def describe(self) -> str:
        """The format and the sums it is read as, in words."""
        if self.fixed:
            return (
                f"{self.digits} decimals of a double-precision sum with sqrt(2) taken "
                f"as {GENERATOR_ROOT_TWO}"
            )
        return f"{self.digits} significant digits (%g) of a float32 running sum"


def length_format(printed: list[str]) -> LengthFormat:
    """The format of the lengths a ``.scen`` file prints, read from all of them: fixed
    decimals when every length shows the same number (``1.00000000``, ``11.89949493``),
    else ``%g``, every length exact to the most significant digits any of them shows
    (``3.41421``, ``127.87``, ``2``)."""
    decimals = {len(text.partition(".")[2]) for text in printed}
    if len(decimals) == 1 and min(decimals) > 0:
        return LengthFormat(fixed=True, digits=min(decimals))
    digits = max(len(text.replace(".", "").lstrip("0")) for text in printed)
    return LengthFormat(fixed=False, digits=digits)


def length_tolerance(printed: float, last_digit: float, single: bool) -> float:
    """How far a correct length may lie from a published one, ``printed`` with its last
    digit worth ``last_digit``: half that digit, plus the most the generator's sum can be
    off the exact a + b sqrt(2), plus the most our float64 sum can.

    A path of length L has at most L / sqrt(2) diagonals and at most L moves (each is at
    least 1), so the partial sums of a running sum add up to at most L (L + 1) / 2, and
    a sum rounded at unit u is off by at most u times that. The generator's diagonals
    are off by 3.7e-10 each (its 1.414213562, ``single=False``, the fixed-decimal files)
    or by float32's error in sqrt(2) (``single=True``, the ``%g`` files, whose sums are
    float32). On a 1,500-cell path that is 4e-7 in a fixed-decimal file and 0.07 in a
    ``%g`` file: below 0.17 (3 - 2 sqrt(2): three straight moves in place of two
    diagonals) up to lengths of about 2,360.
    """
    diagonals = printed / math.sqrt(2)
    partial_sums = printed * (printed + 1) / 2
    if single:
        theirs = diagonals * SINGLE_ROOT_TWO_ERROR + SINGLE_UNIT * partial_sums
    else:
        theirs = diagonals * (math.sqrt(2) - GENERATOR_ROOT_TWO) + DOUBLE_UNIT * partial_sums
    return last_digit / 2 + theirs + DOUBLE_UNIT * partial_sums


def map_beside(scenario_file: Path, queries: list[MovingAIQuery]) -> Path:
    """The map a ``.scen`` file is for: ``X.map`` for ``X.map.scen``, else the file its
    queries name, looked up in the scenario file's folder."""
    if scenario_file.name.endswith(".map.scen"):
        return scenario_file.with_suffix("")
    return scenario_file.parent / Path(queries[0].map_name).name


def check_queries_fit(queries: list[MovingAIQuery], world: OccupancyWorld) -> None:
    """GridplanInputError unless every query is for this map's size and has its start
    and goal on passable cells."""
    size = world.grid.shape
    for query in queries:
        what = f"scenario line {query.line}"
        if query.map_size != size:
            raise GridplanInputError(
                f"{what} is for a {query.map_size[0]} x {query.map_size[1]} map, but "
                f"{world.source} is {size[0]} x {size[1]}; pass the right map with --map"
            )
        for label, (x, y) in (("start", query.start), ("goal", query.goal)):
            if not (0 <= x < size[0] and 0 <= y < size[1]):
                raise GridplanInputError(f"{what}: {label} ({x}, {y}) lies off the map")
            if world.grid.blocked[x, y]:
                raise GridplanInputError(f"{what}: {label} ({x}, {y}) is a blocked cell")


def _header_error(where: str, number: int, line: str) -> GridplanInputError:
    return GridplanInputError(
        f"{where}: the header must be the lines 'type octile', 'height H', 'width W' and "
        f"'map'; line {number} is {line!r} (is this a MovingAI .map file?)"
    )


def _lines(path: Path, where: str) -> list[str]:
    if not path.is_file():
        raise GridplanInputError(f"{where} not found")
    try:
        text = path.read_text()
    except UnicodeDecodeError:
        raise GridplanInputError(f"{where} is not a text file") from None
    return [line.rstrip("\r") for line in text.split("\n")]


def _count(text: str, what: str) -> int:
    if not text.strip().isdigit():
        raise GridplanInputError(f"{what}: expected a whole number >= 0, got {text!r}")
    return int(text)
