"""``simulate_trajectory``: one planned trajectory executed in MuJoCo, and its result."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from ..errors import GridplanInputError
from ..robot import Robot
from ..trajectory import Trajectory
from ..world import World, first_off_floor, floor_text
from . import physics
from .controllers import KanayamaGains, KanayamaTracking, controller_named
from .metrics import Deviation, deviation
from .model import SimulationModel, build_model
from .reference import reference_from
from .run import Contact, ExecutedRun, run

# A trajectory's wheel speeds are only right for a robot with the same wheels.
DRIVE_FIELDS = ("wheel_radius", "wheel_separation")


@dataclass(frozen=True)
class SimulationResult:
    """An executed trajectory: the controller's name, the recorded run, and its deviation
    from the plan."""

    controller: str
    executed: ExecutedRun
    deviation: Deviation

    @property
    def contacts(self) -> list[Contact]:
        """Every contact between the robot and the world during the run."""
        return self.executed.contacts

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.executed.simulated_time / self.executed.wall_time


def simulate_trajectory(
    trajectory: Trajectory,
    world: World,
    robot: Robot,
    controller: str = "tracking",
    scene: SimulationModel | None = None,
) -> SimulationResult:
    """Drive ``robot`` (its URDF file's MuJoCo model) through ``world`` along
    ``trajectory`` with the ``controller`` named (``"tracking"``: Kanayama's tracking law;
    ``"open-loop"``: the planned wheel speeds), from the trajectory's first pose until
    ``physics.SETTLE_TIME`` after its end.

    ``robot`` is the robot that drives, with its own limits; the trajectory may have been
    planned for other limits but must be for the same wheels. Raises GridplanInputError for
    an unknown controller, a trajectory for other wheels or leaving the world's floor, and
    a world or robot MuJoCo cannot model. ``scene`` is ``build_model(world, robot)``, to
    reuse one model for many trajectories; it is built when omitted.
    """
    driver_class = controller_named(controller)
    _check_same_wheels(trajectory, robot)
    _check_inside(trajectory, world)
    scene = scene if scene is not None else build_model(world, robot)
    reference = reference_from(trajectory, physics.CONTROL_PERIOD, physics.SETTLE_TIME)
    driver = driver_class(reference, robot)
    executed = run(scene, reference, driver)
    return SimulationResult(controller, executed, deviation(executed, trajectory))


def controller_description(controller: str) -> dict[str, object]:
    """What the named controller is, for reports: its law and, for the tracking law, its
    citation and gains."""
    described: dict[str, object] = {"name": controller, "law": controller_named(controller).law}
    if controller == KanayamaTracking.name:
        described["citation"] = KanayamaTracking.citation
        described["gains"] = asdict(KanayamaGains())
    return described


def _check_same_wheels(trajectory: Trajectory, robot: Robot) -> None:
    for name in DRIVE_FIELDS:
        planned, here = getattr(trajectory.robot, name), getattr(robot, name)
        if not math.isclose(planned, here, rel_tol=1e-9):
            raise GridplanInputError(
                f"the trajectory was planned for {name} {planned:g} m, but robot "
                f"{robot.name!r} has {here:g} m; simulate it with the robot it was planned for"
            )


def _check_inside(trajectory: Trajectory, world: World) -> None:
    samples = trajectory.sample(0.01)
    first = first_off_floor(world, samples.x, samples.y)
    if first is not None:
        raise GridplanInputError(
            f"the trajectory leaves world {world.name!r} at t = {samples.t[first]:.2f} s, at "
            f"({samples.x[first]:g}, {samples.y[first]:g}) m; its floor spans {floor_text(world)}"
        )
