"""tools/mutation_score.py: the score less the equivalent mutants, and the checks that keep
the list of equivalent mutants honest; the list (tools/equivalent_mutants.toml) is well
formed.
tools/mutation_credit.py: the collision model's build is credited to the tests that query
or build a model."""

from __future__ import annotations

import importlib.util
import json
import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).parents[2]


def load_tool(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


mutation_score = load_tool("mutation_score")
mutation_credit = load_tool("mutation_credit")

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
    listed = tomllib.loads(mutation_score.LISTED.read_text())["equivalent-mutants"]
    assert listed
    for name, why in listed.items():
        assert re.fullmatch(r"gridplan_ompl(\.\w+)+\.x\S+__mutmut_\d+", name), name
        # The kind (equivalent, cosmetic, tuning, unreachable, stricter), then why.
        assert re.fullmatch(
            r"(equivalent|cosmetic|tuning|unreachable|stricter)( [a-z ]+)?: .{20,}", why
        ), name


MODEL = "gridplan_ompl.collision.model.xǁCollisionModelǁ"
SECTION = "gridplan_ompl.collision.triangles.x_plane_section"
OCCUPANCY = "gridplan_ompl.collision.occupancy.x__gap"


def test_the_build_is_credited_to_every_test_that_queries_or_builds_a_model(tmp_path):
    stats = {
        "tests_by_mangled_function_name": {
            MODEL + "__init__": ["t::builds"],
            MODEL + "is_valid": ["t::builds", "t::asks"],
            MODEL + "free_radii": ["u::batch"],
            SECTION: ["t::builds", "w::sections"],
            OCCUPANCY: ["v::disk"],
        },
        "duration_by_test": {},
    }
    collision = tmp_path / "gridplan_ompl" / "collision"
    collision.mkdir(parents=True)
    (tmp_path / "mutmut-stats.json").write_text(json.dumps(stats))
    verdicts = {
        MODEL + "__init____mutmut_1": 0,
        MODEL + "__init____mutmut_2": 1,
        MODEL + "is_valid__mutmut_1": 0,
        SECTION + "__mutmut_1": 0,
        SECTION + "__mutmut_2": None,
    }
    (collision / "model.py.meta").write_text(json.dumps({"exit_code_by_key": verdicts}))
    mutation_credit.main(tmp_path)
    tests = json.loads((tmp_path / "mutmut-stats.json").read_text())[
        "tests_by_mangled_function_name"
    ]
    credited = ["t::asks", "t::builds", "u::batch", "w::sections"]
    assert tests[MODEL + "__init__"] == tests[SECTION] == credited
    assert tests[MODEL + "is_valid"] == ["t::builds", "t::asks"]
    assert tests[OCCUPANCY] == ["v::disk"]
    # Survivors of the build run again; kills and the queries' verdicts stay.
    assert json.loads((collision / "model.py.meta").read_text())["exit_code_by_key"] == {
        MODEL + "__init____mutmut_1": None,
        MODEL + "__init____mutmut_2": 1,
        MODEL + "is_valid__mutmut_1": 0,
        SECTION + "__mutmut_1": None,
        SECTION + "__mutmut_2": None,
    }
