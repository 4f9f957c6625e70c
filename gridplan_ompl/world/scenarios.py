"""Named planning queries (start and goal in metres) stored in a YAML file beside a world."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import yaml

from ..checks import Point, point
from ..errors import GridplanInputError
from ..resources import default_scenarios_file
from .movingai import load_movingai_queries


@dataclass(frozen=True)
class Scenario:
    """A start, a goal and one line saying what the query tests."""

    name: str
    start: Point
    goal: Point
    description: str = ""

    def __iter__(self):
        """Unpack as ``start, goal = scenario``."""
        return iter((self.start, self.goal))


def own_scenarios(world_file: Path | None) -> Path | None:
    """The scenario file beside a world file: ``scenarios.yaml`` in its folder, or
    ``X.map.scen`` beside a MovingAI map ``X.map``; None when there is neither."""
    if world_file is None:
        return None
    for candidate in (world_file.parent / "scenarios.yaml", Path(f"{world_file}.scen")):
        if candidate.is_file():
            return candidate
    return None


def scenarios_beside(world_file: Path | None) -> Path:
    """The scenario file of a world (``own_scenarios``), else the shipped lab's."""
    return own_scenarios(world_file) or default_scenarios_file()


def load_scenarios(path: str | Path | None = None) -> dict[str, Scenario]:
    """Scenarios by name from a YAML mapping ``name: {start: [x, y], goal: [x, y], description}``,
    or from a MovingAI ``.scen`` file (named by line number, in cells).

    Each value unpacks as ``(start, goal)``.
    """
    path = Path(path) if path is not None else default_scenarios_file()
    if path.suffix == ".scen":
        return _movingai_scenarios(path)
    if not path.is_file():
        raise GridplanInputError(f"scenario file {path} not found")
    try:
        data = yaml.safe_load(path.read_text())
    except UnicodeDecodeError:
        raise GridplanInputError(f"scenario file {path} is not a text file") from None
    except yaml.YAMLError as err:
        said = " ".join(str(err).split())
        raise GridplanInputError(f"scenario file {path} is not valid YAML: {said}") from None
    if not isinstance(data, dict) or not data:
        raise GridplanInputError(
            f"scenario file {path} must map scenario names to {{start, goal}} entries"
        )
    return {str(name): _scenario(path, str(name), entry) for name, entry in data.items()}


def write_scenarios(scenarios: dict[str, Scenario], path: Path, note: str) -> Path:
    """Write ``scenarios`` as a scenario file ``load_scenarios`` reads back to the same
    points, after a comment line saying ``note``; returns ``path``."""
    entries = {
        name: {
            "start": list(scenario.start),
            "goal": list(scenario.goal),
            **({"description": scenario.description} if scenario.description else {}),
        }
        for name, scenario in scenarios.items()
    }
    text = yaml.safe_dump(entries, sort_keys=False, default_flow_style=None)
    path.write_text(f"# {note}\n{text}")
    return path


def _movingai_scenarios(path: Path) -> dict[str, Scenario]:
    return {
        query.name: Scenario(
            name=query.name,
            start=(float(query.start[0]), float(query.start[1])),
            goal=(float(query.goal[0]), float(query.goal[1])),
            description=f"bucket {query.bucket}, optimal length {query.optimal_length:g}",
        )
        for query in load_movingai_queries(path)
    }


def _scenario(path: Path, name: str, entry: object) -> Scenario:
    if not isinstance(entry, dict):
        raise GridplanInputError(f"scenario file {path}: {name!r} must be a mapping")
    missing = {"start", "goal"} - set(entry)
    if missing:
        raise GridplanInputError(f"scenario file {path}: {name!r} lacks {sorted(missing)}")
    return Scenario(
        name=name,
        start=point(entry["start"], f"scenario file {path}: {name}.start"),
        goal=point(entry["goal"], f"scenario file {path}: {name}.goal"),
        description=str(entry.get("description", "")),
    )
