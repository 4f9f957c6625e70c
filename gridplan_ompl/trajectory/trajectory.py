"""The Trajectory: evaluation, limit check, sampled records and their CSV/JSON export."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from numbers import Real
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..checks import positive_number
from ..errors import GridplanInputError
from ..robot import Robot
from .constraints import LIMIT_FIELDS
from .geometry import FloatArray
from .motions import Motion
from .plot import PLOT_STEP, plot_trajectory
from .profile import Profile
from .samples import (
    DECIMALS,
    FIELDS,
    TrajectorySamples,
    TrajectoryState,
    rounded,
    sample_times,
    write_columns,
)
from .wheels import WheelPath

CHECK_STEP = 1e-3
# The step (s) of the samples a trajectory is written as: its CSV, JSON and bag /cmd_vel.
SAMPLE_STEP = 0.01


@dataclass(frozen=True)
class Piece:
    """One rest-to-rest motion, its time parameterisation and when it starts (s)."""

    motion: Motion
    profile: Profile
    start: float


class Trajectory:
    """A time-parameterised motion of ``robot`` along ``polyline`` (the cleaned path),
    starting at rest at its first point, heading ``start_heading``, and ending at rest at
    its last point."""

    def __init__(
        self, pieces: Sequence[Piece], robot: Robot, polyline: FloatArray, start_heading: float
    ) -> None:
        self.pieces = tuple(pieces)
        self.robot = robot
        self.polyline = polyline
        self.start_heading = start_heading

    @property
    def duration(self) -> float:
        """Total time in seconds (0 for a path of one point)."""
        return self.pieces[-1].start + self.pieces[-1].profile.duration if self.pieces else 0.0

    @property
    def limits(self) -> dict[str, float]:
        """The robot dimensions and limits the trajectory respects."""
        return {name: float(getattr(self.robot, name)) for name in LIMIT_FIELDS}

    def sample(self, dt: float) -> TrajectorySamples:
        """Samples at 0, dt, 2 dt, ... (each time k dt) and at ``duration``: every step
        exactly ``dt`` seconds but the last, which may be shorter."""
        dt = positive_number(dt, "dt (the sampling step in s)")
        return self._evaluate(sample_times(self.duration, dt))

    def at(self, t: float) -> TrajectoryState:
        """The state at time ``t`` in [0, duration]."""
        if not (isinstance(t, Real) and 0 <= t <= self.duration):
            raise GridplanInputError(f"t is {t!r}; give a time in [0, {self.duration}] s")
        samples = self._evaluate(np.array([float(t)]))
        return TrajectoryState(**{name: float(getattr(samples, name)[0]) for name in FIELDS})

    def check(self) -> dict[str, float]:
        """Largest measured / limit ratio over samples 1 ms apart, per limit."""
        s = self.sample(CHECK_STEP)
        robot = self.robot
        wheel_speed = np.maximum(np.abs(s.wheel_left), np.abs(s.wheel_right))
        wheel_acceleration = np.maximum(
            np.abs(s.wheel_left_acceleration), np.abs(s.wheel_right_acceleration)
        )
        return {
            "wheel_speed": float(wheel_speed.max() / robot.max_wheel_speed),
            "wheel_acceleration": float(wheel_acceleration.max() / robot.max_wheel_acceleration),
            "linear_speed": float(np.abs(s.v).max() / robot.max_linear_speed),
            "yaw_rate": float(np.abs(s.omega).max() / robot.max_angular_speed),
        }

    def to_csv(
        self, path: str | Path, dt: float = SAMPLE_STEP, notes: Mapping[str, int] | None = None
    ) -> None:
        """Write the samples of ``sample(dt)`` as CSV, each quantity to the decimals it
        carries (``samples.DECIMALS``), after ``# name,value`` comment lines: the
        duration, the limits, and ``notes`` (such as the seed the path was made with)."""
        samples = asdict(self.sample(dt))
        with Path(path).open("w") as out:
            out.write(f"# duration,{self.duration:.{DECIMALS['t']}f}\n")
            out.writelines(f"# {name},{value!r}\n" for name, value in self.limits.items())
            out.writelines(f"# {name},{value}\n" for name, value in (notes or {}).items())
            write_columns(out, FIELDS, samples)

    def to_json(self, path: str | Path, dt: float = SAMPLE_STEP) -> None:
        """Write ``{"duration", "dt", "limits", "samples": {field: [values]}}`` as JSON,
        the samples to the decimals they carry (``samples.DECIMALS``)."""
        samples = {
            name: rounded(name, values).tolist() for name, values in asdict(self.sample(dt)).items()
        }
        document = {"duration": self.duration, "dt": dt, "limits": self.limits, "samples": samples}
        Path(path).write_text(json.dumps(document, indent=1))

    def plot(self, floor_plan: Sequence[FloatArray] | None = None) -> Figure:
        """Figure of the path on the floor plan beside speeds over time; see plot_trajectory."""
        return plot_trajectory(
            self.sample(PLOT_STEP), self.polyline, self.robot, self.duration, floor_plan
        )

    def _evaluate(self, t: FloatArray) -> TrajectorySamples:
        if not self.pieces:
            x, y = self.polyline[0]
            rest = {"x": x, "y": y, "theta": self.start_heading}
            columns = {name: np.full(len(t), rest.get(name, 0.0)) for name in FIELDS[1:]}
            return TrajectorySamples(t=t, **columns)
        starts = np.array([piece.start for piece in self.pieces])
        which = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(self.pieces) - 1)
        out = {name: np.empty(len(t)) for name in FIELDS[1:]}
        r, b = self.robot.wheel_radius, self.robot.wheel_separation
        for i, piece in enumerate(self.pieces):
            here = which == i
            if not here.any():
                continue
            s, speed, acceleration = piece.profile.evaluate(t[here] - piece.start)
            path = WheelPath(piece.motion, r, b)
            q, dq, ddq = path(s, 0), path(s, 1), path(s, 2)
            rate = dq * speed[:, None]
            rate_change = dq * acceleration[:, None] + ddq * (speed**2)[:, None]
            out["x"][here], out["y"][here] = piece.motion.positions(s).T
            out["theta"][here] = q[:, 3]
            for column, name in enumerate(("wheel_left", "wheel_right", "v", "omega")):
                out[name][here] = rate[:, column]
            out["wheel_left_acceleration"][here] = rate_change[:, 0]
            out["wheel_right_acceleration"][here] = rate_change[:, 1]
        return TrajectorySamples(t=t, **out)
