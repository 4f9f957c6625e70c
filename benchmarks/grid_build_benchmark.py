"""Issue 27's figures: the first query (grid build + search), a second process's first
query with the disk cache warm, and warm queries, ours against tcod's CustomGraph A*
under the same rules and pyastar2d; peak memory of each; on Boston_0_256, Paris_1_1024
and a 4096 x 4096 tiling of Paris (16.8 million cells).

Run: python benchmarks/grid_build_benchmark.py [--quick]
(needs the bench extra: pip install '.[bench]', and ../shared/data/movingai or --maps DIR)

Every figure comes from a fresh process started for it, one after the other:

- ours: ``QuerySolver`` with ModifiedAStar or JumpPointSearch at resolution 1.0, as
  ``gridplan movingai`` solves (its 10 s time limit per query). The compiled search is
  loaded first on an 8 x 8 map (the "kernels" column), then the map is loaded (not timed);
  "setup" is the solver's construction (the occupancy checker, the validity grid's build
  or load, the planner's graph), of which "grid" is the validity grid's build alone
  (timed through ``grid.progress.showing_builds``); "search" is the first query's solve.
  The grid cache is off (GRIDPLAN_NO_CACHE=1) in the "cache off" process; a fresh
  GRIDPLAN_CACHE_DIR is filled by a "cache on, empty" process (builds and writes the grid)
  and read by the processes after it ("cache warm").
- tcod: ``references.tcod_graph`` (no corner cutting, octile heuristic): "setup" is the
  graph's construction and its Pathfinder, "search" the first query; each query clears
  the Pathfinder (tcod then resets its whole-grid arrays).
- pyastar2d: weights of 1 on free cells and inf on blocked ones, ``allow_diagonal=True``:
  its rules are not these (see the note it prints), so its lengths are not compared.

Warm time is the mean over the queries of the best of the passes (the queries solved
again after the first query). Memory is resident size from /proc/self/status: the size
just after the map was loaded, where the peak is reset (/proc/self/clear_refs), the peak
above it after setup and after the first query, per cell, and the process's peak (VmHWM:
a child's ru_maxrss counts its parent's peak too). The queries are QUERIES scenario lines
spread evenly over each file (all buckets); the 4096 map's are TILED_QUERIES of Paris's,
spread likewise, each moved into one tile or from one tile to another (start in tile
(a, b), goal in tile (3 - a, 3 - b)), with the optimal lengths that tcod finds, written
by this script beside the map in a temporary folder.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
DEFAULT_MAPS = HERE.parent.parent / "shared" / "data" / "movingai"
TILES = 4
TIME_LIMIT = 10.0  # gridplan movingai's default
PLANNERS = ("ModifiedAStar", "JumpPointSearch")
QUERIES = 200  # scenario lines a map, at most
# On the 4096 map tcod and pyastar2d take 0.3-2 s a query (both reset whole-grid arrays
# at every query), and tcod finds the optimal lengths of the .scen written for it first.
TILED_QUERIES = 50
QUICK = 10
PASSES = 3  # warm passes on maps up to PASSES_CELLS cells, one beyond
PASSES_CELLS = 2_000_000


# Child processes ------------------------------------------------------------------------


def _status(field: str) -> int:
    """A /proc/self/status size field (VmRSS, VmHWM), in bytes."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) * 1024
    raise RuntimeError(f"no {field} in /proc/self/status")


def _reset_peak() -> None:
    """Make the peak resident size (VmHWM) the current one (Linux 4.0+)."""
    Path("/proc/self/clear_refs").write_text("5")


class _Memory:
    """The resident size just after the map was loaded, and the peak above it at the
    points the caller marks."""

    def __init__(self) -> None:
        import gc

        gc.collect()
        self.peak_before = _status("VmHWM")
        self.baseline = _status("VmRSS")
        _reset_peak()
        self.marks: dict[str, int] = {}

    def mark(self, point: str) -> None:
        """Note the peak above the map's resident size so far as ``point``."""
        self.marks[point] = _status("VmHWM") - self.baseline

    def figures(self) -> dict[str, int]:
        """The marks, the baseline and the process's peak (before the map's load too)."""
        peak = max(_status("VmHWM"), self.peak_before)
        return {**self.marks, "baseline": self.baseline, "peak": peak}


def _pick(queries: list, count: int) -> list:
    """Up to ``count`` of ``queries``, spread evenly over them (the first one first)."""
    if len(queries) <= count:
        return list(queries)
    step = (len(queries) - 1) / (count - 1) if count > 1 else 0
    return [queries[round(k * step)] for k in range(count)]


def _warm(run: Callable[[Any], float], queries: list, passes: int) -> list[float]:
    """Per query, the least of ``passes`` times ``run(query)`` returned."""
    best = [float("inf")] * len(queries)
    for _ in range(passes):
        for k, query in enumerate(queries):
            best[k] = min(best[k], run(query))
    return best


def child_ours(map_file: str, scen: str, planner: str, count: str, passes: str, tiny: str) -> dict:
    """Our first query (kernels, setup, grid build, search) and warm queries."""
    from ompl import util as ou
    from references import cell_path_length

    from gridplan_ompl import load_robot
    from gridplan_ompl.grid.progress import showing_builds
    from gridplan_ompl.runs.queries import QuerySolver
    from gridplan_ompl.world import load_movingai_map, load_movingai_queries

    ou.setLogLevel(ou.LOG_ERROR)
    robot = load_robot()
    started = time.perf_counter()
    warm_up = load_movingai_map(Path(tiny))
    QuerySolver(warm_up, robot, planner, 1.0, TIME_LIMIT).solve((0, 0), (7, 7))
    kernels = time.perf_counter() - started

    queries = _pick(load_movingai_queries(Path(scen)), int(count))
    world = load_movingai_map(Path(map_file))
    memory = _Memory()
    builds: list[float] = []

    @contextmanager
    def timed_build(total: int) -> Iterator[Callable[[int, int], None]]:
        started = time.perf_counter()
        yield lambda done, total: None
        builds.append(time.perf_counter() - started)

    first = queries[0]
    started = time.perf_counter()
    with showing_builds(timed_build):
        solver = QuerySolver(world, robot, planner, 1.0, TIME_LIMIT)
    setup = time.perf_counter() - started
    memory.mark("setup")
    result = solver.solve(first.start, first.goal)
    memory.mark("first")
    figures: dict[str, Any] = {
        "kernels": kernels,
        "setup": setup,
        "grid": sum(builds),
        "search": result.planning_time,
        "first_solved": result.solved,
    }
    lengths: list[float] = []
    solved: list[bool] = []

    def run(query: Any) -> float:
        result = solver.solve(query.start, query.goal)
        if len(lengths) < len(queries):
            solved.append(result.solved)
            cells = solver.planner.last_cells
            lengths.append(cell_path_length(cells) if result.solved else float("nan"))
        return result.planning_time

    if len(queries) > 1:
        times = _warm(run, queries, int(passes))
        figures.update(
            warm=sum(times) / len(times),
            lengths=lengths,
            timeouts=solved.count(False),
            matching=sum(q.matches(n) for q, n in zip(queries, lengths, strict=True)),
            near=sum(
                abs(n - q.optimal_length) <= 1e-3 for q, n in zip(queries, lengths, strict=True)
            ),
        )
    figures["memory"] = memory.figures()
    return figures


def _reference(
    map_file: str,
    scen: str,
    count: str,
    passes: str,
    prepare: Callable[[Any], Any],
    search: Callable[[Any, tuple[int, int], tuple[int, int]], Any],
) -> dict:
    """A reference's first query (``prepare(free)`` of the map's free cells, then the
    first ``search(prepared, start, goal)``, which returns (K, 2) cells, one cell or None
    where it finds no path) and warm queries."""
    from references import cell_path_length

    from gridplan_ompl.world import load_movingai_map, load_movingai_queries

    queries = _pick(load_movingai_queries(Path(scen)), int(count))
    free = ~load_movingai_map(Path(map_file)).grid.blocked
    memory = _Memory()
    started = time.perf_counter()
    prepared = prepare(free)
    setup = time.perf_counter() - started
    memory.mark("setup")
    first = queries[0]
    started = time.perf_counter()
    search(prepared, first.start, first.goal)
    figures: dict[str, Any] = {"setup": setup, "search": time.perf_counter() - started}
    memory.mark("first")
    lengths: list[float] = []

    def run(query: Any) -> float:
        started = time.perf_counter()
        path = search(prepared, query.start, query.goal)
        seconds = time.perf_counter() - started
        if len(lengths) < len(queries):
            found = path is not None and len(path) > 1
            lengths.append(cell_path_length(path) if found else float("nan"))
        return seconds

    if len(queries) > 1:
        times = _warm(run, queries, int(passes))
        figures.update(warm=sum(times) / len(times), lengths=lengths)
    figures["memory"] = memory.figures()
    return figures


def child_tcod(map_file: str, scen: str, count: str, passes: str) -> dict:
    """tcod's first query (graph construction, first search) and warm queries."""
    from references import TcodSearch, tcod_graph

    return _reference(
        map_file,
        scen,
        count,
        passes,
        lambda free: TcodSearch(tcod_graph(free)),
        lambda reference, start, goal: reference.path(start, goal),
    )


def child_pyastar2d(map_file: str, scen: str, count: str, passes: str) -> dict:
    """pyastar2d's first query (its weights, first search) and warm queries."""
    import numpy as np
    import pyastar2d

    figures = _reference(
        map_file,
        scen,
        count,
        passes,
        lambda free: np.where(free, np.float32(1.0), np.float32(np.inf)),
        lambda weights, start, goal: pyastar2d.astar_path(
            weights, start, goal, allow_diagonal=True
        ),
    )
    figures["rules"] = _pyastar2d_rules()
    return figures


def _pyastar2d_rules() -> dict[str, bool]:
    """pyastar2d's rules, found on two tiny grids: does a diagonal pass between two
    blocked cells (corner cutting), and does it cost as much as a straight step (a
    detour of two diagonals taken over two straight steps)?"""
    import numpy as np
    import pyastar2d

    inf = np.float32(np.inf)
    squeeze = np.array([[1, inf], [inf, 1]], dtype=np.float32)
    corner_cutting = pyastar2d.astar_path(squeeze, (0, 0), (1, 1), allow_diagonal=True)
    # From (0, 0) to (0, 2): straight through (0, 1) (weight 1.5) costs 2.5; the detour
    # through (1, 1) costs 2 if a diagonal step costs the weight of the cell it enters, as a
    # straight one does, and 2.83 if it costs sqrt(2) times that.
    costs = np.array([[1, 1.5, 1], [1, 1, 1]], dtype=np.float32)
    path = pyastar2d.astar_path(costs, (0, 0), (0, 2), allow_diagonal=True)
    return {
        "corner_cutting": corner_cutting is not None,
        "unit_diagonal": path is not None and [1, 1] in path.tolist(),
    }


def child_tile(paris_map: str, paris_scen: str, folder: str, count: str) -> dict:
    """Write Paris tiled TILES x TILES as a .map and a .scen of Paris's lines moved into
    the tiles, with the lengths tcod finds; return the two paths."""
    from references import TcodSearch, cell_path_length, tcod_graph

    from gridplan_ompl.world import load_movingai_map, load_movingai_queries

    lines = Path(paris_map).read_text().replace("\r", "").split("\n")
    rows = [row for row in lines[4:] if row]
    size = len(rows) * TILES
    name = f"{Path(paris_map).stem}_tiled_{TILES}x{TILES}"
    map_file = Path(folder) / f"{name}.map"
    tiled = [row * TILES for row in rows] * TILES
    map_file.write_text(f"type octile\nheight {size}\nwidth {size}\nmap\n" + "\n".join(tiled))
    side = len(rows)
    reference = TcodSearch(tcod_graph(~load_movingai_map(map_file).grid.blocked))
    out = ["version 1"]
    unreachable = 0
    for k, query in enumerate(_pick(load_movingai_queries(Path(paris_scen)), int(count))):
        a, b = k % TILES, (k // TILES) % TILES
        goal_tile = (a, b) if k % 2 == 0 else (TILES - 1 - a, TILES - 1 - b)
        start = (query.start[0] + side * a, query.start[1] + side * b)
        goal = (query.goal[0] + side * goal_tile[0], query.goal[1] + side * goal_tile[1])
        path = reference.path(start, goal)
        if len(path) < 2 and start != goal:
            unreachable += 1
            continue
        length = cell_path_length(path)
        out.append(
            f"{int(length // 4)}\t{map_file.name}\t{size}\t{size}\t{start[0]}\t{start[1]}"
            f"\t{goal[0]}\t{goal[1]}\t{length:.8f}"
        )
    scen = map_file.with_suffix(".map.scen")
    scen.write_text("\n".join(out) + "\n")
    return {"map": str(map_file), "scen": str(scen), "unreachable": unreachable}


CHILDREN: dict[str, Callable[..., dict]] = {
    "ours": child_ours,
    "tcod": child_tcod,
    "pyastar2d": child_pyastar2d,
    "tile": child_tile,
}


# The parent ------------------------------------------------------------------------------


def child(kind: str, *args: object, env: dict[str, str]) -> dict:
    """Run ``kind`` in a fresh process; its figures (the JSON of its last line)."""
    run = subprocess.run(
        [sys.executable, str(Path(__file__).resolve()), "--child", kind, *map(str, args)],
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    if run.returncode != 0:
        raise SystemExit(f"the {kind} process failed:\n{run.stderr[-3000:]}")
    return json.loads(run.stdout.strip().splitlines()[-1])


def measure(map_file: Path, scen: Path, count: int, tiny: Path, cache: Path) -> dict:
    """Every process's figures on one map."""
    base = {k: v for k, v in os.environ.items() if k != "GRIDPLAN_NO_CACHE"}
    cache_off = {**base, "GRIDPLAN_NO_CACHE": "1"}
    cache_on = {**base, "GRIDPLAN_CACHE_DIR": str(cache)}
    cells = _cells(map_file)
    passes = PASSES if cells <= PASSES_CELLS else 1
    runs = {
        "cache off": child("ours", map_file, scen, PLANNERS[0], 1, 1, tiny, env=cache_off),
        "cache on, empty (builds, writes)": child(
            "ours", map_file, scen, PLANNERS[0], 1, 1, tiny, env=cache_on
        ),
    }
    for planner in PLANNERS:
        runs[f"{planner}, cache warm"] = child(
            "ours", map_file, scen, planner, count, passes, tiny, env=cache_on
        )
    runs["tcod"] = child("tcod", map_file, scen, count, passes, env=base)
    runs["pyastar2d"] = child("pyastar2d", map_file, scen, count, passes, env=base)
    return {"cells": cells, "passes": passes, "runs": runs}


def _cells(map_file: Path) -> int:
    with map_file.open() as lines:
        header = dict(next(lines).split() for _ in range(3))
    return int(header["height"]) * int(header["width"])


def report(name: str, figures: dict) -> None:
    """Print one map's tables."""
    cells, runs = figures["cells"], figures["runs"]
    tcod = runs["tcod"]
    queries = len(tcod["lengths"])
    print(f"\n### {name}: {cells:,} cells; warm: {queries} queries, best of {figures['passes']}")
    print(
        "\n| process | kernels (s) | setup (s) | of which grid build (s) | first search (ms) "
        "| first query: setup + search (s) | x tcod |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- |")
    tcod_first = tcod["setup"] + tcod["search"]
    for label, run in runs.items():
        first = run["setup"] + run["search"]
        kernels = f"{run['kernels']:.2f}" if "kernels" in run else ""
        grid = f"{run['grid']:.3f}" if "grid" in run else ""
        print(
            f"| {label} | {kernels} | {run['setup']:.3f} | {grid} | {run['search'] * 1e3:.1f} "
            f"| {first:.3f} | {first / tcod_first:.2f} |"
        )
    print(
        "\n| process | map loaded (MiB) | peak above it after setup (MiB) | bytes/cell "
        "| after the first query (MiB) | bytes/cell | x tcod | process peak (MiB) |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for label, run in runs.items():
        memory = run["memory"]
        print(
            f"| {label} | {memory['baseline'] / 2**20:.0f} | {memory['setup'] / 2**20:.1f} "
            f"| {memory['setup'] / cells:.1f} | {memory['first'] / 2**20:.1f} "
            f"| {memory['first'] / cells:.1f} "
            f"| {memory['first'] / max(tcod['memory']['first'], 1):.2f} "
            f"| {memory['peak'] / 2**20:.0f} |"
        )
    print("\n| warm queries | ms per query | x tcod | lengths |")
    print("| --- | --- | --- | --- |")
    for label, run in runs.items():
        if "warm" in run:
            print(
                f"| {label} | {run['warm'] * 1e3:.3f} | {run['warm'] / tcod['warm']:.3f} "
                f"| {_check(label, run, tcod['lengths'])} |"
            )
    rules = runs["pyastar2d"]["rules"]
    corners = (
        "may pass blocked corners, even between two blocked cells"
        if rules["corner_cutting"]
        else "never passes a blocked corner"
    )
    cost = (
        "the weight of the cell it enters, as a straight one does"
        if rules["unit_diagonal"]
        else "more than a straight one"
    )
    print(
        f"\npyastar2d's rules (found on tiny grids): a diagonal step {corners}, and costs "
        f"{cost}: its lengths are not this benchmark's."
    )


def _check(label: str, run: dict, reference: list[float]) -> str:
    """How a run's lengths compare with tcod's (and, for ours, with the .scen's)."""
    if label == "tcod":
        return "the reference"
    pairs = [(a, b) for a, b in zip(run["lengths"], reference, strict=True) if a == a and b == b]
    differ = sum(abs(a - b) > 1e-6 for a, b in pairs)
    worst = max((abs(a - b) for a, b in pairs), default=0.0)
    line = f"{differ} of {len(reference)} differ from tcod's by over 1e-6 (max {worst:.3g})"
    if "matching" in run:
        line += (
            f"; .scen: {run['matching']} match to its printed precision, {run['near']} within"
            f" 0.001; {run['timeouts']} unsolved"
        )
    elif pairs:
        ratio = sum(a / b for a, b in pairs) / len(pairs)
        line += f"; mean length / tcod's {ratio:.4f}"
    return line


def _load() -> str:
    return " ".join(f"{v:.2f}" for v in os.getloadavg())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--quick", action="store_true", help=f"{QUICK} queries a map, not {QUERIES}"
    )
    parser.add_argument("--maps", type=Path, default=DEFAULT_MAPS, help="MovingAI maps folder")
    options = parser.parse_args()
    count = QUICK if options.quick else QUERIES
    tiled_count = QUICK if options.quick else TILED_QUERIES
    paris = options.maps / "Paris_1_1024.map"
    boston = options.maps / "Boston_0_256.map"
    for path in (paris, boston):
        if not path.is_file() or not Path(f"{path}.scen").is_file():
            raise SystemExit(f"{path} or its .scen not found; pass the maps folder with --maps")
    print(f"load average at start: {_load()} ({os.cpu_count()} cores)")
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="grid-build-") as folder:
        tiny = Path(folder) / "tiny.map"
        tiny.write_text("type octile\nheight 8\nwidth 8\nmap\n" + "\n".join(["." * 8] * 8))
        tiled = child("tile", paris, f"{paris}.scen", folder, tiled_count, env=dict(os.environ))
        maps = [
            (boston.stem, boston, Path(f"{boston}.scen"), count),
            (paris.stem, paris, Path(f"{paris}.scen"), count),
            (Path(tiled["map"]).stem, Path(tiled["map"]), Path(tiled["scen"]), tiled_count),
        ]
        cache = Path(folder) / "cache"
        for name, map_file, scen, queries in maps:
            report(name, measure(map_file, scen, queries, tiny, cache))
        if tiled["unreachable"]:
            print(f"\n{tiled['unreachable']} tiled queries had no path and were left out.")
    print(f"\nload average at end: {_load()}; {time.perf_counter() - started:.0f} s in all")


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--child":
        print(json.dumps(CHILDREN[sys.argv[2]](*sys.argv[3:])))
    else:
        main()
