"""table1.md: the paper's Table I on the study's grid and on the paper's, every planner's
figures, and the differences from the paper, each sentence made from what was run.

The paper's numbers appear for the paper's own cases only (the lab's, from its shipped
scenario file); a study of other cases gets Table I's measures without them. Every
number comes from the study's database, so the table can be re-derived from it.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from ..planners.registry import grid_planners
from .paper import (
    PAPER_GRID_DERIVATION,
    PAPER_NAMES,
    PAPER_PLANNERS,
    PAPER_TABLE_ONE,
    cells_in_paper_cost,
)
from .results import PlannerRuns, StudySettings, read_runs, read_settings

NOT_IN_PAPER = (None, None, None)


def number(value: float, digits: int = 0) -> str:
    """``value`` with ``digits`` decimals, or ``n/a`` when it is not finite."""
    return "n/a" if not np.isfinite(value) else f"{value:.{digits}f}"


def count(n: int, noun: str) -> str:
    """``1 run``, ``2 runs``."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def _and(items: list[str]) -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    return items[0] if len(items) == 1 else f"{', '.join(items[:-1])} and {items[-1]}"


def write_table(database: Path, path: Path) -> Path:
    """Write the study's ``table1.md`` from its database to ``path``: Table I's measures of the
    grid planners (beside the paper's numbers on the lab), every planner's medians, and the
    differences from the paper. Returns ``path``."""
    settings = read_settings(database)
    groups = read_runs(database)
    main = [g for g in groups if not g.paper_grid]
    paper_grid = [g for g in groups if g.paper_grid]
    paper = any(g.paper_case for g in main)
    lines = _header(settings, main, paper_grid)
    if any(g.planner in grid_planners() for g in main):
        grid = f"on the study's grid ({_resolution(main)})"
        lines += [
            "",
            f"## Table I {grid}: ours / the paper's" if paper else f"## Table I's measures {grid}",
            "",
            "Medians over the runs (a grid planner expands the same nodes in every run): "
            "*# of nodes* is the number of expanded nodes; over solved runs, *path to goal* "
            "is the moves in the path (a jump is one move) and *cost* the grid cost in the "
            "paper's units (10 orthogonal, 14 diagonal).",
            "",
            *(_table_one(main) if paper else _measures_rows(main)),
        ]
    if paper_grid:
        lines += [
            "",
            f"## Table I on the paper's grid ({_resolution(paper_grid)}): ours / the paper's",
            "",
            f"{PAPER_GRID_DERIVATION} That is {_resolution(paper_grid)}. The same medians:",
            "",
            *_table_one(paper_grid),
            *_cost_check([g for g in main if g.paper_case]),
        ]
    lines += ["", "## Every planner", "", *_every_planner(main, settings.objective != "length")]
    if paper:
        lines += ["", "## Differences from the paper", "", *_differences(main, paper_grid)]
    else:
        unsolved = [
            note for case in _cases(main) for note in _unsolved_note(case, _in_case(main, case))
        ]
        if unsolved:
            lines += ["", "## Unsolved cases", "", *unsolved]
    path.write_text("\n".join(lines) + "\n")
    return path


def _in_case(groups: list[PlannerRuns], case: str) -> list[PlannerRuns]:
    return [g for g in groups if g.case == case]


def _resolution(groups: list[PlannerRuns]) -> str:
    return f"{next(g.resolution for g in groups if g.planner in grid_planners()):g} m"


def _cases(groups: list[PlannerRuns]) -> list[str]:
    return list(dict.fromkeys(g.case for g in groups))


def _header(
    settings: StudySettings, main: list[PlannerRuns], paper_grid: list[PlannerRuns]
) -> list[str]:
    planners = list(dict.fromkeys(g.planner for g in main))
    lines = [
        f"# Study `{settings.name}`",
        "",
        f"{count(settings.runs, 'run')} per planner and case, {settings.time_limit:g} s per "
        f"run, seed {settings.seed}: {', '.join(planners)} on {', '.join(_cases(main))}.",
    ]
    if settings.objective != "length":
        lines[-1] += (
            f" The objective was {settings.objective}: the optimising planners optimised it, "
            "and it measures every path's cost."
        )
    if settings.weight != 1.0:
        lines[-1] += (
            f" The planners that take a heuristic weight searched with weight "
            f"{settings.weight:g} (a path within {settings.weight:g} times the optimum)."
        )
    if paper_grid:
        lines[-1] += (
            f" The grid planners also ran on the paper's grid ({_resolution(paper_grid)}) "
            "for Table I."
        )
    return lines


def _measures(runs: PlannerRuns | None) -> tuple[float, float, float]:
    """Table I's three medians of one planner in one case (NaN where it did not run)."""
    if runs is None:
        return (float("nan"),) * 3
    return (
        float(np.median(runs.values["expanded"])),
        runs.median_of_solved("path_steps"),
        runs.median_of_solved("grid_cost"),
    )


def _table_one(groups: list[PlannerRuns]) -> list[str]:
    """Table I as the paper lays it out, a row per planner and three columns per case,
    each cell ours and the paper's after a /."""
    by_key = {(g.case, g.planner): g for g in groups}
    cases = _cases(groups)
    lines = [
        "| Search type | "
        + " | ".join(f"{c}: # of nodes | {c}: path to goal | {c}: cost" for c in cases)
        + " |",
        "| --- |" + " --- | --- | --- |" * len(cases),
    ]
    for planner in grid_planners():
        if not any(p == planner for _, p in by_key):
            continue
        cells = []
        for case in cases:
            paper = PAPER_TABLE_ONE.get(planner, {}).get(case, NOT_IN_PAPER)
            cells += [
                f"{number(value)} / {'n/a' if published is None else published}"
                for value, published in zip(
                    _measures(by_key.get((case, planner))), paper, strict=True
                )
            ]
        label = (
            f"{PAPER_NAMES[planner]} ({planner})"
            if planner in PAPER_NAMES
            else f"{planner} (not in the paper)"
        )
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def _measures_rows(groups: list[PlannerRuns]) -> list[str]:
    """Table I's measures of cases that are not the paper's: a row per case and grid
    planner (any number of cases stays readable)."""
    lines = [
        "| case | planner | # of nodes | path to goal | cost |",
        "| --- | --- | --- | --- | --- |",
    ]
    for runs in groups:
        if runs.planner in grid_planners():
            cells = " | ".join(number(value) for value in _measures(runs))
            lines.append(f"| {runs.case} | {runs.planner} | {cells} |")
    return lines


def _cost_check(main: list[PlannerRuns]) -> list[str]:
    """The cell each paper cost implies for our path on the study's grid, as a check."""
    implied: dict[str, list[float]] = {}
    for g in main:
        cells = cells_in_paper_cost(g.case, g.planner) if g.planner in PAPER_PLANNERS else None
        length = g.median_of_solved("length")
        if cells and np.isfinite(length):
            implied.setdefault(g.case, []).append(length / cells)
    if not implied:
        return []
    ranges = "; ".join(
        f"{case} {min(cells):.2f} m" if f"{min(cells):.2f}" == f"{max(cells):.2f}"
        else f"{case} {min(cells):.2f} to {max(cells):.2f} m"
        for case, cells in implied.items()
    )  # fmt: skip
    return [
        "",
        "A check of that cell against the paper's costs: our grid planners' path lengths on "
        "the study's grid, divided by the paper's costs in cell lengths, give cells of "
        f"{ranges}.",
    ]


def _every_planner(main: list[PlannerRuns], costed: bool) -> list[str]:
    """A row per planner and case; with ``costed``, the objective's cost of the path too."""
    simulated = any(np.isfinite(g.values["executed_deviation"]).any() for g in main)
    lines = [
        "Medians over solved runs. Time is the planner's solve time as OMPL's Benchmark "
        "measures it; lengths are in metres before and after OMPL's path simplification; the "
        "trajectory is the smooth TOPP-RA trajectory of the simplified path under the "
        "TurtleBot2's limits.",
        *_time_note(main),
    ]
    if costed:
        lines[0] += " *Cost* is the objective's cost of the planner's path."
    header = "| case | planner | solved | time (s) | length (m) |" + (" cost |" if costed else "")
    header += " simplified length (m) | trajectory duration (s) |"
    rule = "| --- | --- | --- | --- | --- | --- | --- |" + (" --- |" if costed else "")
    if simulated:
        lines += [
            "",
            "Each trajectory was also driven in MuJoCo with the tracking controller (Kanayama "
            "et al. 1990): *executed deviation* is the median over solved runs of the largest "
            "distance between the robot and the planned path, *contacts* the total number of "
            "contacts between the robot and the world over all runs.",
        ]
        header += " executed deviation (cm) | contacts |"
        rule += " --- | --- |"
    lines += ["", header, rule]
    for runs in main:
        row = (
            f"| {runs.case} | {runs.planner} | {int(runs.solved().sum())}/{len(runs.solved())} "
            f"| {number(runs.median_of_solved('time'), 4)} "
            f"| {number(runs.median_of_solved('length'), 3)} "
            + (f"| {number(runs.median_of_solved('objective_cost'), 3)} " if costed else "")
            + f"| {number(runs.median_of_solved('simplified_length'), 3)} "
            f"| {number(runs.median_of_solved('trajectory_duration'), 2)} |"
        )
        if simulated:
            contacts = runs.values["executed_contacts"][runs.solved()]
            total = float(contacts[np.isfinite(contacts)].sum()) if contacts.size else np.nan
            row += (
                f" {number(100 * runs.median_of_solved('executed_deviation'), 2)} "
                f"| {number(total)} |"
            )
        lines.append(row)
    return lines


def _time_note(main: list[PlannerRuns]) -> list[str]:
    grid = [g for g in main if g.planner in grid_planners()]
    if not grid:
        return []
    runs = [(g, k) for g in grid for k in range(len(g.values["time"]))]
    slowest, k = max(runs, key=lambda run: run[0].values["time"][run[1]])
    median = np.median(np.concatenate([g.values["time"] for g in grid]))
    return [
        "",
        "A grid planner's first run in a case also builds its validity grid, and the first "
        "search of the process also compiles or loads numba's search kernel: single slow runs "
        f"that would pull a mean up. Here the slowest grid run, run {k + 1} of "
        f"{slowest.planner} on {slowest.case}, took {slowest.values['time'][k]:.3f} s, of "
        f"which {slowest.values['search_time'][k]:.3f} s searching and "
        f"{slowest.values['validity_time'][k]:.3f} s on the validity grid; the median grid "
        f"run took {median:.4f} s.",
    ]


def _differences(main: list[PlannerRuns], paper_grid: list[PlannerRuns]) -> list[str]:
    notes = [
        "- The paper gives no cell size in metres, no start and goal coordinates and no rule "
        "for counting nodes, so its absolute numbers compare only roughly with ours, on "
        "either grid; the ratios between its planners compare better."
    ]
    for case in _cases(main):
        notes += _unsolved_note(case, _in_case(main, case))
        if any(g.paper_case for g in _in_case(main, case)):
            notes += _expansion_note(case, main, paper_grid)
            notes += _cost_note(case, main, paper_grid)
    return notes


def _unsolved_note(case: str, in_case: list[PlannerRuns]) -> list[str]:
    """A note on a case no planner solved, with what the paper's planners did in it if it
    is one of the paper's cases."""
    if any(g.solved().any() for g in in_case):
        return []
    by_status: dict[str, list[str]] = {}
    for g in in_case:
        status = Counter(g.statuses).most_common(1)[0][0]
        by_status.setdefault(status.lower(), []).append(g.planner)
    said = "; ".join(f"{', '.join(names)}: {status}" for status, names in by_status.items())
    note = f"- {case}: no planner found a path ({said})."
    ran = {g.planner for g in in_case if g.paper_case}
    paper = {
        planner: PAPER_TABLE_ONE[planner][case][0]
        for planner in PAPER_PLANNERS
        if planner in ran
        and PAPER_TABLE_ONE[planner].get(case, NOT_IN_PAPER)[0] is not None
        and PAPER_TABLE_ONE[planner][case][1] is None
    }
    if paper:
        nodes = _and([f"{n} ({PAPER_NAMES[p]})" for p, n in paper.items()])
        note += f" The paper's planners found none either, after expanding {nodes} nodes."
    return [note]


def _median_by_grid(
    case: str, planner: str, key: str, main: list[PlannerRuns], paper_grid: list[PlannerRuns]
) -> list[tuple[str, float]]:
    """(grid label, median of ``key`` over solved runs) on each grid the planner ran."""
    found = []
    for label, groups in (("study's", main), ("paper's", paper_grid)):
        for g in groups:
            if g.case == case and g.planner == planner:
                found.append((label, g.median_of_solved(key)))
    return found


def _expansion_note(case: str, main: list[PlannerRuns], paper_grid: list[PlannerRuns]) -> list[str]:
    paper_jump = PAPER_TABLE_ONE["JumpAStar"].get(case, NOT_IN_PAPER)
    paper_modified = PAPER_TABLE_ONE["ModifiedAStar"].get(case, NOT_IN_PAPER)
    if paper_jump[1] is None or paper_modified[1] is None:
        return []
    jump = dict(_median_by_grid(case, "JumpAStar", "expanded", main, paper_grid))
    modified = dict(_median_by_grid(case, "ModifiedAStar", "expanded", main, paper_grid))
    ratios = [
        f"{jump[grid] / modified[grid]:.2f}x on the {grid} grid"
        for grid in jump
        if grid in modified and modified[grid] > 0
    ]
    if not ratios:
        return []
    ratios[0] = ratios[0].replace("x on", "x ModifiedAStar's nodes on", 1)
    return [
        f"- {case}: JumpAStar expands {_and(ratios)}; the paper's proposed planner "
        f"{paper_jump[0] / paper_modified[0]:.2f}x its modified A*'s."
    ]


def _cost_note(case: str, main: list[PlannerRuns], paper_grid: list[PlannerRuns]) -> list[str]:
    ran = [p for p in PAPER_PLANNERS if _median_by_grid(case, p, "grid_cost", main, paper_grid)]
    published = {p: PAPER_TABLE_ONE[p].get(case, NOT_IN_PAPER)[2] for p in ran}
    paper = {p: cost for p, cost in published.items() if cost is not None}
    if "JumpAStar" not in ran or len(ran) < 2 or len(paper) < len(published):
        return []
    costs = {p: dict(_median_by_grid(case, p, "grid_cost", main, paper_grid)) for p in ran}
    on_grids = _and(
        [
            ", ".join(number(costs[p].get(grid, np.nan)) for p in ran) + f" on the {grid} grid"
            for grid in costs["JumpAStar"]
        ]
    )
    note = (
        f"- {case}: the path costs of {', '.join(ran)} are {on_grids}; in the paper "
        + ", ".join(f"{PAPER_NAMES[p]} {paper[p]}" for p in ran)
        + "."
    )
    cheaper = [PAPER_NAMES[p] for p in ran if p != "JumpAStar" and paper["JumpAStar"] < paper[p]]
    if cheaper:
        note += (
            f" The paper's proposed planner costs less than its {_and(cheaper)}, which jumps "
            "made of A*'s own moves cannot give on the same grid."
        )
    if "GridAStar" in ran:
        note += (
            " Our JumpAStar, with its completeness rule (it also searches the cells along "
            "obstacles one by one), never undercuts GridAStar's optimal path."
        )
    return [note]
