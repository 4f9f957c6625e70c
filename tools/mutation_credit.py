"""Credit the collision model's build to every test that queries or builds a model.

mutmut runs a mutant only against the tests it saw call the mutated function. A model
built by a module- or session-scoped fixture is built while the first test that uses it
runs, so mutmut credits the build (the mesh's sections and solids, the raster, the
footprint) to that one test, though every later test of the module queries the model it
built. This adds every test that queried a ``CollisionModel`` or called a build function
(reading what a build made) to the tests of each build function, and forgets the build
functions' survivors, so that the next ``mutmut run`` checks them against those tests.

Run from the repository root after mutmut has collected its stats (the first
``mutmut run``), then ``mutmut run`` again: ``python tools/mutation_credit.py``.
"""

from __future__ import annotations

import json
from pathlib import Path

MODEL = "gridplan_ompl.collision.model.xǁCollisionModelǁ"
BUILD = (
    MODEL + "__init__",
    "gridplan_ompl.collision.triangles.",
    "gridplan_ompl.collision.solids.",
    "gridplan_ompl.collision.raster.x_build_section_raster",
    "gridplan_ompl.collision.raster.x__section_height",
    "gridplan_ompl.collision.raster.x__inside_section",
    "gridplan_ompl.collision.footprint.x_build_footprint",
    "gridplan_ompl.collision.footprint.x__floor_polygons",
    "gridplan_ompl.collision.footprint.x__vertical_segments",
    "gridplan_ompl.collision.footprint.x__clip",
    "gridplan_ompl.collision.footprint.x__hull",
    "gridplan_ompl.collision.footprint.x__merged",
    "gridplan_ompl.collision.footprint.x__indexed",
)
QUERIES = tuple(
    MODEL + name
    for name in (
        "collides",
        "is_valid",
        "are_valid",
        "free_radii",
        "interior_motions_valid",
        "clearance",
    )
)


def credit(tests_by_function: dict[str, list[str]]) -> list[str]:
    """Add the tests of the queries and of the build to each build function's tests, in
    place; the names of the build functions changed."""
    model_tests = {
        test
        for name, tests in tests_by_function.items()
        if name.startswith(QUERIES + BUILD)
        for test in tests
    }
    changed = []
    for name, tests in tests_by_function.items():
        if name.startswith(BUILD) and not model_tests <= set(tests):
            tests_by_function[name] = sorted(model_tests | set(tests))
            changed.append(name)
    return changed


def main(mutants: Path = Path("mutants")) -> None:
    stats_file = mutants / "mutmut-stats.json"
    stats = json.loads(stats_file.read_text())
    changed = credit(stats["tests_by_mangled_function_name"])
    stats_file.write_text(json.dumps(stats))
    forgotten = 0
    for meta_file in (mutants / "gridplan_ompl" / "collision").glob("*.meta"):
        meta = json.loads(meta_file.read_text())
        verdicts = meta["exit_code_by_key"]
        for mutant, code in verdicts.items():
            if code == 0 and mutant.startswith(BUILD):
                verdicts[mutant] = None
                forgotten += 1
        meta_file.write_text(json.dumps(meta))
    print(
        f"{len(changed)} build functions credited to the tests that query or build a model; "
        f"{forgotten} survivors to run again"
    )


if __name__ == "__main__":
    main()
