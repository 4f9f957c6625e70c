"""OMPL benchmark logs as text: the logs of one experiment's planners, each run by a
Benchmark of its own, merged into the log one Benchmark of them all writes; and every
planner status named in them (OMPL's own names its last two "Unknown status").

The format is ``Benchmark::saveResultsToStream``'s (OMPL's doc/markdown/benchmark.md): a
header (OMPL's version, the experiment's name and properties, host, start time, the setup
and the CPU between ``<<<|`` and ``|>>>``, the seed, the limits, the total time, the status
enum), then ``N planners`` and each planner's block, which ends with a line ``.``. The
setup ends with one description per planner, after ``Properties of benchmarked planners:``.
"""

from __future__ import annotations

from dataclasses import dataclass

PLANNER_PROPERTIES = "Properties of benchmarked planners:"
# The status enum's names, by value (ompl::base::PlannerStatus::StatusType): OMPL's
# PlannerStatus::asString has none for ABORT and INFEASIBLE and writes "Unknown status".
STATUS_NAMES = (
    "Unknown status",
    "Invalid start",
    "Invalid goal",
    "Unrecognized goal type",
    "Timeout",
    "Approximate solution",
    "Exact solution",
    "Crash",
    "Abort",
    "Infeasible",
)
_BEGIN, _END = "<<<|", "|>>>"


@dataclass(frozen=True)
class _Log:
    """One log, cut where a merge takes it apart."""

    head: list[str]  # OMPL's version, the experiment's name and properties
    host: str
    start: str
    setup: list[str]  # the setup's description, up to its planners' descriptions
    planner_setups: list[str]
    cpu: list[str]  # the CPU's description, between its delimiters
    seed: str
    limits: list[str]  # seconds and MB per run, runs per planner
    total_time: float
    enums: list[str]  # "1 enum type" and the enum lines
    planner_count: int
    planners: list[str]  # the planners' blocks


def merge_logs(texts: list[str]) -> str:
    """One log of the planners of ``texts`` (logs of one experiment, in planner order).

    The merged log has the first log's setup, CPU, seed and limits (equal in all but the
    sampled state-space figures and the seed), every host that ran a planner (separated by
    commas), the earliest start, the sum of the times spent, and every planner's setup
    description and block. ValueError if the logs are not of one experiment.
    """
    logs = [_parse(text) for text in texts]
    first = logs[0]
    for log in logs[1:]:
        if (log.head, log.limits, log.enums) != (first.head, first.limits, first.enums):
            raise ValueError(
                f"the logs are not of one experiment: {first.head[1]!r}, {log.head[1]!r}"
            )
    hosts = ",".join(dict.fromkeys(log.host for log in logs))
    lines = [
        *first.head,
        f"Running on {hosts}",
        f"Starting at {min(log.start for log in logs)}",
        _BEGIN,
        *first.setup,
        *(line for log in logs for line in log.planner_setups),
        _END,
        _BEGIN,
        *first.cpu,
        _END,
        f"{first.seed} is the random seed",
        *first.limits,
        f"{sum(log.total_time for log in logs):g} seconds spent to collect the data",
        *first.enums,
        f"{sum(log.planner_count for log in logs)} planners",
        *(line for log in logs for line in log.planners),
    ]
    return "\n".join(lines) + "\n"


def _parse(text: str) -> _Log:
    lines = text.splitlines()
    reader = _Reader(lines)
    head = [reader.take("OMPL version"), reader.take("Experiment")]
    properties = reader.take_count("experiment properties")
    head += [properties, *reader.next_lines(int(properties.split()[0]))]
    host = reader.take("Running on ").removeprefix("Running on ")
    start = reader.take("Starting at ").removeprefix("Starting at ")
    setup = reader.delimited()
    split = setup.index(PLANNER_PROPERTIES) + 1 if PLANNER_PROPERTIES in setup else len(setup)
    cpu = reader.delimited()
    seed = reader.take_count("is the random seed").split()[0]
    limits = [
        reader.take_count("seconds per run"),
        reader.take_count("MB per run"),
        reader.take_count("runs per planner"),
    ]
    total_time = float(reader.take_count("seconds spent to collect the data").split()[0])
    enums = reader.take_count("enum type", "enum types")
    enums_lines = [enums, *reader.next_lines(int(enums.split()[0]))]
    planner_count = int(reader.take_count("planners").split()[0])
    return _Log(
        head=head,
        host=host,
        start=start,
        setup=setup[:split],
        planner_setups=setup[split:],
        cpu=cpu,
        seed=seed,
        limits=limits,
        total_time=total_time,
        enums=enums_lines,
        planner_count=planner_count,
        planners=reader.rest(),
    )


class _Reader:
    """The lines of a log, read in order; ValueError where a line is not as expected."""

    def __init__(self, lines: list[str]) -> None:
        self.lines = lines
        self.at = 0

    def _line(self) -> str:
        if self.at >= len(self.lines):
            raise ValueError("the log ends early")
        line = self.lines[self.at]
        self.at += 1
        return line

    def take(self, prefix: str) -> str:
        line = self._line()
        if not line.startswith(prefix):
            raise ValueError(f"line {self.at} of the log is {line!r}, expected {prefix!r}...")
        return line

    def take_count(self, *endings: str) -> str:
        """A line ``<number> <ending>``."""
        line = self._line()
        number, _, ending = line.partition(" ")
        if ending not in endings or not number:
            raise ValueError(f"line {self.at} of the log is {line!r}, expected '... {endings[0]}'")
        return line

    def next_lines(self, count: int) -> list[str]:
        return [self._line() for _ in range(count)]

    def delimited(self) -> list[str]:
        """The lines between ``<<<|`` and ``|>>>``."""
        self.take(_BEGIN)
        lines = []
        while not (line := self._line()).startswith(_END):
            lines.append(line)
        return lines

    def rest(self) -> list[str]:
        return self.lines[self.at :]


def with_status_names(text: str) -> str:
    """``text`` (a log) with every value of its status enum named (``STATUS_NAMES``), so
    that Planner Arena and the database say "Infeasible" where OMPL wrote "Unknown
    status"."""
    lines = text.split("\n")
    for k, line in enumerate(lines):
        if line.startswith("status|"):
            count = len(line.split("|")) - 1
            lines[k] = "|".join(["status", *STATUS_NAMES[:count]])
    return "\n".join(lines)
