"""The mutation score of the last ``mutmut run``, less the mutants listed as equivalent.

The equivalent mutants are listed in tools/equivalent_mutants.toml, as ``"mutant name" =
"why it cannot change behaviour"``. Run after ``mutmut run`` from the
repository root: ``python tools/mutation_score.py [MODULE ...]``, the modules (dotted
prefixes such as ``gridplan_ompl.grid``) the run covered, all by default. Prints the
score per module and in all; exits 1 when a survivor is neither killed nor listed, or a
listed mutant of a covered module no longer survives (so the list cannot rot).
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from collections import Counter
from pathlib import Path

LISTED = Path(__file__).with_name("equivalent_mutants.toml")
# A mutant that crashes the test process (segfault) or hangs it (timeout) is detected too.
KILLED = {"killed", "timeout", "segfault", "caught by type check"}


def main(modules: list[str]) -> int:
    listed = tomllib.loads(LISTED.read_text())["equivalent-mutants"]
    listing = subprocess.run(
        ["mutmut", "results", "--all", "true"], capture_output=True, text=True, check=True
    ).stdout
    status = {
        name: state
        for name, state in (
            line.strip().rsplit(": ", 1) for line in listing.splitlines() if "__mutmut_" in line
        )
    }
    lines, failed = report(status, listed, modules)
    print("\n".join(lines))
    return 1 if failed else 0


def report(
    status: dict[str, str], equivalent: dict[str, str], modules: list[str]
) -> tuple[list[str], bool]:
    """The score lines of the mutants of ``modules`` (all when empty), given mutmut's
    status of each mutant and the equivalent ones; and whether any survivor is neither
    killed nor listed, or any listed mutant no longer survives."""

    def covered(name: str) -> bool:
        return not modules or any(name.startswith(module + ".") for module in modules)

    status = {name: state for name, state in status.items() if covered(name)}
    equivalent = {name: why for name, why in equivalent.items() if covered(name)}
    by_module: dict[str, Counter[str]] = {}
    for name, state in status.items():
        module = name.split(".x")[0]  # mutmut names a mutant module.x<function>__mutmut_<n>
        if state == "survived" and name in equivalent:
            state = "equivalent"
        by_module.setdefault(module, Counter())[state] += 1
    lines = [f"{module}: {_score(counts)}" for module, counts in sorted(by_module.items())]
    lines.append(f"all: {_score(sum(by_module.values(), Counter()))}")
    stale = sorted(name for name in equivalent if status.get(name) != "survived")
    unexplained = sorted(
        name
        for name, state in status.items()
        if state in ("survived", "no tests") and name not in equivalent
    )
    lines += [f"listed as equivalent but {status.get(name, 'absent')}: {name}" for name in stale]
    lines += [f"{status[name]}, not listed: {name}" for name in unexplained]
    return lines, bool(stale or unexplained)


def _score(counts: Counter[str]) -> str:
    """killed / scored (the mutants run, less the equivalent ones) and the other counts."""
    killed = sum(counts[name] for name in KILLED)
    scored = sum(counts.values()) - counts["equivalent"] - counts["not checked"]
    others = ", ".join(f"{k}: {v}" for k, v in sorted(counts.items()) if k not in KILLED)
    return f"{killed} / {scored} killed ({killed / max(scored, 1):.1%}); {others or 'no other'}"


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
