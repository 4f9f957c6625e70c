"""tools/mutation_score.py: the score less the equivalent mutants, and the checks that keep
the list of equivalent mutants honest; the list in pyproject.toml is well formed."""

from __future__ import annotations

import importlib.util
import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).parent.parent
spec = importlib.util.spec_from_file_location(
    "mutation_score", ROOT / "tools" / "mutation_score.py"
)
mutation_score = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mutation_score)

A = "pkg.mod.x_f__mutmut_1"
B = "pkg.mod.x_f__mutmut_2"
C = "pkg.other.x_g__mutmut_1"


def test_killed_and_listed_survivors_pass_and_count_apart():
    lines, failed = mutation_score.report(
        {A: "killed", B: "survived", C: "timeout"}, {B: "equivalent: why"}, []
    )
    assert not failed
    assert lines[0] == "pkg.mod: 1 / 1 killed (100.0%); equivalent: 1"
    assert lines[-1] == "all: 2 / 2 killed (100.0%); equivalent: 1"


def test_an_unlisted_survivor_or_a_mutant_without_tests_fails():
    for state in ("survived", "no tests"):
        lines, failed = mutation_score.report({A: "killed", B: state}, {}, [])
        assert failed and lines[-1] == f"{state}, not listed: {B}"


def test_a_listed_mutant_that_no_longer_survives_fails():
    lines, failed = mutation_score.report({A: "killed", B: "killed"}, {B: "why"}, [])
    assert failed and lines[-1] == f"listed as equivalent but killed: {B}"


def test_only_the_named_modules_are_scored():
    lines, failed = mutation_score.report({A: "killed", C: "survived"}, {}, ["pkg.mod"])
    assert not failed and lines == [
        "pkg.mod: 1 / 1 killed (100.0%); no other",
        "all: 1 / 1 killed (100.0%); no other",
    ]


def test_each_listed_equivalent_mutant_names_a_mutant_and_says_why():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    listed = config["tool"]["gridplan"]["equivalent-mutants"]
    assert listed
    for name, why in listed.items():
        assert re.fullmatch(r"gridplan_ompl(\.\w+)+\.x\S+__mutmut_\d+", name), name
        # The kind (equivalent, cosmetic, tuning, unreachable, stricter), then why.
        assert re.fullmatch(
            r"(equivalent|cosmetic|tuning|unreachable|stricter)( [a-z ]+)?: .{20,}", why
        ), name
