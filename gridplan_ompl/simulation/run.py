"""The run loop: the controller commands the wheels, MuJoCo steps, and the run is recorded.

At each control instant the robot's pose (the root body's, exact: the controller is given
perfect localisation) goes to the controller, and its wheel speed command holds for one
control period of physics steps. After every physics step, the contacts between a robot
geom and an obstacle geom are collected into contact events.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import mujoco
import numpy as np

from .controllers import Controller
from .model import SimulationModel
from .reference import PoseTrack, Reference


@dataclass(frozen=True)
class Contact:
    """The robot touching one obstacle without a break: when (s), where it first touched
    (m, world frame) and how deep it went (m)."""

    robot_part: str
    obstacle: str
    start: float
    end: float
    position: tuple[float, float, float]
    depth: float


@dataclass(frozen=True)
class ExecutedRun(PoseTrack):
    """The robot's state at each control instant (a PoseTrack), the contacts with
    obstacles, and the simulated and wall-clock time of the run (s)."""

    contacts: list[Contact]
    simulated_time: float
    wall_time: float


class _ContactLog:
    """Robot-obstacle geom pairs in touch, merged over consecutive physics steps."""

    def __init__(self, scene: SimulationModel) -> None:
        self.scene = scene
        robot, solid = scene.robot_geoms, scene.solid_geoms
        # robot_first[a, b]: geom a is the robot's and geom b an obstacle.
        self.robot_first = np.outer(robot, solid)
        self.robot_or_solid = self.robot_first | self.robot_first.T
        self.open: dict[tuple[int, int], dict] = {}
        self.closed: list[Contact] = []

    def update(self, data: mujoco.MjData) -> None:
        """Take in the contacts after a physics step (one step after another)."""
        contacts = data.contact
        pairs = contacts.geom
        hits = self.robot_or_solid[pairs[:, 0], pairs[:, 1]] & (contacts.dist < 0)
        if not hits.any():
            if self.open:
                for key in list(self.open):
                    self._close(key)
            return
        touching = set()
        for i in np.flatnonzero(hits):
            a, b = (int(g) for g in pairs[i])
            key = (a, b) if self.robot_first[a, b] else (b, a)
            touching.add(key)
            depth = -float(contacts.dist[i])
            event = self.open.get(key)
            if event is None:
                self.open[key] = {
                    "start": data.time,
                    "end": data.time,
                    "position": tuple(float(p) for p in contacts.pos[i]),
                    "depth": depth,
                }
            else:
                event["end"] = data.time
                event["depth"] = max(event["depth"], depth)
        for key in [key for key in self.open if key not in touching]:
            self._close(key)

    def finish(self) -> list[Contact]:
        for key in list(self.open):
            self._close(key)
        return sorted(self.closed, key=lambda contact: contact.start)

    def _close(self, key: tuple[int, int]) -> None:
        event = self.open.pop(key)
        model = self.scene.model
        robot_part, obstacle = (model.geom(g).name for g in key)
        self.closed.append(Contact(robot_part=robot_part, obstacle=obstacle, **event))


def run(scene: SimulationModel, reference: Reference, controller: Controller) -> ExecutedRun:
    """Drive the robot from the reference's first pose for the reference's whole span."""
    model = scene.model
    data = mujoco.MjData(model)
    scene.place(data, reference.x[0], reference.y[0], reference.theta[0])
    steps_per_period = round(reference.period / model.opt.timestep)
    left, right = scene.wheel_actuators
    root, velocity = scene.root_body, np.zeros(6)
    log = _ContactLog(scene)
    rows = []
    started = time.perf_counter()
    for k in range(len(reference.t)):
        x, y = (float(p) for p in data.xpos[root, :2])
        heading = _heading(data.xquat[root])
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, root, velocity, 0)
        speed = velocity[3] * math.cos(heading) + velocity[4] * math.sin(heading)
        rows.append((data.time, x, y, heading, speed, velocity[2]))
        if k == len(reference.t) - 1:
            break
        data.ctrl[left], data.ctrl[right] = controller.command(k, x, y, heading)
        for _ in range(steps_per_period):
            mujoco.mj_step(model, data)
            log.update(data)
    wall_time = time.perf_counter() - started
    t, x, y, theta, v, omega = np.array(rows).T
    return ExecutedRun(
        t=t,
        x=x,
        y=y,
        theta=np.unwrap(theta),
        v=v,
        omega=omega,
        contacts=log.finish(),
        simulated_time=float(data.time),
        wall_time=wall_time,
    )


def _heading(quaternion: np.ndarray) -> float:
    """Yaw (rad) of a unit quaternion (w, x, y, z)."""
    w, x, y, z = quaternion
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
