"""ROS bags: the size and write time of the bags ``plan --bag`` and ``simulate --bag`` write
for the lab's case 2, and the read time of a map from a bag against its YAML and image.

1. Case 2 on the lab as ``gridplan plan --case case2`` plans it (JumpAStar, 5 cm) and as
   ``gridplan simulate --case case2`` runs it (5 cm safety margin, tracking controller):
   ``write_bag`` for each, MCAP and sqlite3, best of N; the folder's size; how long the
   mesh's /map cells take of it (``MeshWorld.obstacle_cells``). A command pays once more,
   in a fresh process: importing rosbags and building its typestore (measured apart).
2. Nav2's depot map (604 x 307 cells) on /map, written with rosbags' own Writer as a
   rosbag2 MCAP folder, a sqlite3 folder and a ROS 1 bag: ``load_world`` of each against
   ``load_world`` of the YAML and PGM, best of N taken in turn; the ratio is bag / YAML.

Run: python benchmarks/bag_benchmark.py   (needs the ros extra: pip install '.[ros]')
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from ompl import util as ou
from rosbags.rosbag1 import Writer as Ros1Writer
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
from timing import best_of, best_of_interleaved

from gridplan_ompl import load_robot, load_world, time_parameterize
from gridplan_ompl.export.rosbag import BagRun, write_bag
from gridplan_ompl.runs.queries import QuerySolver
from gridplan_ompl.simulation import simulate_trajectory
from gridplan_ompl.world import load_scenarios, read_map_yaml
from gridplan_ompl.world.ros_map import map_server_values, read_map_image

ROOT = Path(__file__).resolve().parent.parent
DEPOT = ROOT / "tests" / "data" / "ros-maps" / "depot" / "depot.yaml"
REPEATS = 5
GRID = "nav_msgs/msg/OccupancyGrid"


def case2_runs() -> dict[str, BagRun]:
    """What ``plan --case case2`` and ``simulate --case case2`` put in their bags."""
    world, robot = load_world(), load_robot()
    start, goal = load_scenarios()["case2"]
    runs = {}
    for name, margin in (("plan", 0.0), ("simulate", 0.05)):
        solver = QuerySolver(world, robot, "JumpAStar", 0.05, 10.0, margin)
        result = solver.solve(start, goal)
        trajectory = time_parameterize(
            solver.simplified(result.path), robot, mode="smooth", si=solver.si
        )
        executed = (
            simulate_trajectory(trajectory, world, robot).executed if name == "simulate" else None
        )
        runs[name] = BagRun(world, robot, 0.05, result.path, trajectory, executed)
    return runs


def folder_size(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.iterdir())


def write_times(runs: dict[str, BagRun], scratch: Path) -> None:
    print("| bag | storage | messages | size (kB) | write (s) | of it /map cells (s) |")
    print("|---|---|---|---|---|---|")
    first = next(iter(runs.values()))
    cells = best_of(REPEATS, lambda: first.world.obstacle_cells(first.robot, first.resolution))
    for name, run in runs.items():
        for storage in ("mcap", "sqlite3"):
            written: list[tuple[Path, dict[str, int]]] = []

            def write(name=name, run=run, storage=storage, written=written) -> None:
                folder = Path(tempfile.mkdtemp(dir=scratch))
                written.append((folder, write_bag(folder, f"{name}_bag", run, storage=storage)))

            seconds = best_of(REPEATS, write)
            folder, counts = written[-1]
            print(
                f"| {name} case2 | {storage} | {sum(counts.values())} | "
                f"{folder_size(folder) / 1000:.0f} | {seconds:.3f} | {cells:.3f} |"
            )


FIRST_USE = """
import time
start = time.perf_counter()
from rosbags.rosbag2 import Writer
from rosbags.typesys import Stores, get_typestore
imported = time.perf_counter()
get_typestore(Stores.ROS2_JAZZY)
print(imported - start, time.perf_counter() - imported)
"""


def first_use() -> None:
    """What a fresh process pays before its first bag: the import and the typestore."""
    times = [
        [float(v) for v in subprocess.check_output([sys.executable, "-c", FIRST_USE]).split()]
        for _ in range(REPEATS)
    ]
    imported, typestore = (min(column) for column in zip(*times, strict=True))
    print(f"\nfirst use in a fresh process: import {imported:.3f} s, typestore {typestore:.3f} s")


def depot_bags(scratch: Path) -> dict[str, Path]:
    """The depot on /map as rosbags' writers store it, in three forms."""
    metadata = read_map_yaml(DEPOT)
    values = map_server_values(read_map_image(metadata.image, DEPOT), metadata)
    height, width = values.shape
    bags = {}
    for store_name, form in ((Stores.ROS2_JAZZY, "mcap"), (Stores.ROS2_JAZZY, "sqlite3"),
                             (Stores.ROS1_NOETIC, "ros1")):  # fmt: skip
        store = get_typestore(store_name)
        T = store.types
        stamp = T["builtin_interfaces/msg/Time"](sec=0, nanosec=0)
        header_fields = {"stamp": stamp, "frame_id": "map"} | ({"seq": 0} if form == "ros1" else {})
        pose = T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=0.0, y=0.0, z=0.0),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        )
        info = T["nav_msgs/msg/MapMetaData"](
            map_load_time=stamp, resolution=0.05, width=width, height=height, origin=pose
        )
        message = T[GRID](
            header=T["std_msgs/msg/Header"](**header_fields),
            info=info,
            data=values[::-1].ravel().astype(np.int8),
        )
        if form == "ros1":
            path = scratch / "depot.bag"
            with Ros1Writer(path) as writer:
                connection = writer.add_connection("/map", GRID, typestore=store, latching=1)
                writer.write(connection, 1, store.serialize_ros1(message, GRID))
        else:
            path = scratch / f"depot_{form}"
            plugin = StoragePlugin.MCAP if form == "mcap" else StoragePlugin.SQLITE3
            with Writer(path, version=8, storage_plugin=plugin) as writer:
                connection = writer.add_connection("/map", GRID, typestore=store)
                writer.write(connection, 1, store.serialize_cdr(message, GRID))
        bags[form] = path
    return bags


def read_times(scratch: Path) -> None:
    bags = depot_bags(scratch)
    reference = load_world(DEPOT)
    for path in bags.values():
        assert np.array_equal(load_world(path).cells, reference.cells)
    runs = {"YAML + PGM": lambda: load_world(DEPOT)}
    runs |= {f"bag ({form})": (lambda path=path: load_world(path)) for form, path in bags.items()}
    best = best_of_interleaved(REPEATS, runs)
    print("\n| depot read as | load_world (ms) | / YAML + PGM |")
    print("|---|---|---|")
    for name, seconds in best.items():
        print(f"| {name} | {seconds * 1000:.1f} | {seconds / best['YAML + PGM']:.2f} |")


def main() -> None:
    ou.setLogLevel(ou.LOG_WARN)
    print(f"best of {REPEATS}; Python {sys.version.split()[0]}\n")
    with tempfile.TemporaryDirectory() as scratch:
        write_times(case2_runs(), Path(scratch))
        first_use()
        read_times(Path(scratch))


if __name__ == "__main__":
    main()
