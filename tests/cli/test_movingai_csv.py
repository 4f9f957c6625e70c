"""``gridplan movingai --out FILE.csv``: a row per query, its numbers as precise as they
are meaningful (the published length as printed, ours to 1e-8, times to the microsecond)."""

from __future__ import annotations

import contextlib
import csv
import io

from gridplan_ompl.cli import main
from gridplan_ompl.world import load_movingai_queries

from ..support.data import MOVINGAI

ARENA = MOVINGAI / "arena.map.scen"


def test_the_csv_gives_the_published_length_as_printed_and_ours_to_eight_decimals(tmp_path):
    out = tmp_path / "arena.csv"
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["movingai", str(ARENA), "--out", str(out)]) == 0
    rows = list(csv.DictReader(out.open()))
    queries = load_movingai_queries(ARENA)
    assert [row["optimal_length"] for row in rows] == [query.printed for query in queries]
    for row, query in zip(rows, queries, strict=True):
        decimals = row["length"].partition(".")[2]
        assert len(decimals) == 8 and row["matches"] == "1"
        assert abs(float(row["length"]) - query.optimal_length) <= query.tolerance + 5e-9
        assert len(row["planning_time"].partition(".")[2]) == 6
