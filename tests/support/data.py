"""Where the data the tests read lie: tests/data/, each source and licence in its README."""

from __future__ import annotations

from pathlib import Path

DATA = Path(__file__).resolve().parents[1] / "data"
MOVINGAI = DATA / "movingai"
DEPOT = DATA / "ros-maps" / "depot" / "depot.yaml"
OMPL_MAZES = DATA / "ompl-mazes"
