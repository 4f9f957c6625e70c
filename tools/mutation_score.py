"""The mutation score of the last ``mutmut run``, less the mutants listed as equivalent.

The equivalent mutants are in pyproject.toml, ``[tool.gridplan.equivalent-mutants]``, as
``"mutant name" = "why it cannot change behaviour"``. Run after ``mutmut run`` from the
repository root: ``python tools/mutation_score.py``. Exits 1 when a survivor is neither
killed nor listed, or a listed mutant no longer survives (so the list cannot rot).
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from collections import Counter
from pathlib import Path

# A mutant that crashes the test process (segfault) or hangs it (timeout) is detected too.
KILLED = {"killed", "timeout", "segfault", "caught by type check"}


def main() -> int:
    config = tomllib.loads(Path("pyproject.toml").read_text())
    equivalent = config["tool"]["gridplan"]["equivalent-mutants"]
    listing = subprocess.run(
        ["mutmut", "results", "--all", "true"], capture_output=True, text=True, check=True
    ).stdout
    status = dict(
        line.strip().rsplit(": ", 1) for line in listing.splitlines() if "__mutmut_" in line
    )
    counts = Counter(status.values())
    killed = sum(counts[name] for name in KILLED)
    listed_survivors = [name for name in equivalent if status.get(name) == "survived"]
    stale = sorted(set(equivalent) - set(listed_survivors))
    unexplained = sorted(
        name for name, state in status.items() if state == "survived" and name not in equivalent
    )
    scored = len(status) - len(listed_survivors) - counts["not checked"]
    print(f"mutants: {len(status)}; " + ", ".join(f"{k}: {v}" for k, v in sorted(counts.items())))
    print(f"equivalent (listed): {len(listed_survivors)}")
    print(f"score: {killed} / {scored} = {killed / max(scored, 1):.1%} of the non-equivalent")
    for name in stale:
        print(f"listed as equivalent but {status.get(name, 'absent')}: {name}")
    for name in unexplained:
        print(f"survived, not listed: {name}")
    return 1 if stale or unexplained else 0


if __name__ == "__main__":
    sys.exit(main())
