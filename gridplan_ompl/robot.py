"""The robot: a differential-drive base read from a URDF file.

yourdfpy reads the standard URDF elements and places every link (forward kinematics at
the zero joint configuration); this module reads only our own ``<motion_limits>``
element by hand. From them come what planning, time parameterisation and simulation
need: the vertical collision cylinder that bounds the robot body, the two continuous
wheel joints, the drive limits, and the robot's total mass and inertia.

Importing yourdfpy takes about half a second (it imports trimesh), more than a whole
planning query: a robot once read is kept in the package's cache folder (``cache.py``)
under a digest of the file's bytes, this reader's source and yourdfpy's version, so later
processes read it back without yourdfpy. A file that fails to read is never kept; a
cache that cannot be read or written is ignored.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .cache import cache_folder, write_atomically
from .checks import positive_number
from .errors import GridplanInputError
from .resources import default_robot_file

if TYPE_CHECKING:
    import yourdfpy

Vector = tuple[float, float, float]
Matrix = tuple[Vector, Vector, Vector]

# Axes and offsets count as vertical, lateral or centred within this (rad or m): URDF files
# write pi/2 with seven or eight digits.
ALIGNMENT_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Robot:
    """A differential-drive robot. Lengths in m, speeds in m/s and rad/s.

    The body is the vertical cylinder of ``radius`` between ``ground_clearance`` and
    ``height`` above the floor. ``mass`` (kg), ``centre_of_mass`` (m, in the robot's
    frame: x forward, y left, z up from the floor) and ``inertia`` (kg m^2, about the
    centre of mass, in the robot's axes) are those of every link that has an
    ``<inertial>``, wheels included; None when no link has one. ``wheel_joints`` names
    the (left, right) wheel joints, which turn forward at positive speeds.
    """

    name: str
    radius: float
    height: float
    ground_clearance: float
    wheel_radius: float
    wheel_separation: float
    max_linear_speed: float
    max_angular_speed: float
    max_wheel_speed: float
    max_wheel_acceleration: float
    wheel_joints: tuple[str, str]
    source: Path
    mass: float | None = None
    centre_of_mass: Vector | None = None
    inertia: Matrix | None = None


def load_robot(path: str | Path | None = None) -> Robot:
    """Read a robot from a URDF file (default: the shipped ``robot/turtlebot2.urdf``)."""
    path = Path(path) if path is not None else default_robot_file()
    if not path.is_file():
        raise GridplanInputError(f"robot file {path} not found; pass the path of a URDF file")
    kept = _cache_file(path)
    with contextlib.suppress(OSError, ValueError, TypeError, KeyError, AttributeError):
        return _robot_from_json(json.loads(kept.read_text()), path)
    robot = _RobotFileReader(path).read()
    with contextlib.suppress(OSError):
        write_atomically(kept, json.dumps(_robot_to_json(robot)).encode())
    return robot


def _cache_file(path: Path) -> Path:
    """Where the robot read from ``path`` is kept: named by a digest of everything the
    reading depends on (the file, this module, yourdfpy's version)."""
    digest = hashlib.sha256(path.read_bytes())
    digest.update(Path(__file__).read_bytes())
    digest.update(metadata.version("yourdfpy").encode())
    return cache_folder("robots") / f"{digest.hexdigest()}.json"


def _robot_to_json(robot: Robot) -> dict:
    fields = dataclasses.asdict(robot)
    del fields["source"]
    return fields


def _robot_from_json(fields: dict, path: Path) -> Robot:
    def tuples(value: Any) -> Any:
        return tuple(tuples(item) for item in value) if isinstance(value, list) else value

    return Robot(**{name: tuples(value) for name, value in fields.items()}, source=path)


class _RobotFileReader:
    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, problem: str) -> GridplanInputError:
        return GridplanInputError(f"robot file {self.path}: {problem}")

    def read(self) -> Robot:
        # Strict XML first: yourdfpy falls back to a recovering parser on broken XML.
        try:
            root = ET.parse(self.path).getroot()
        except ET.ParseError as err:
            raise self.fail(f"not valid XML ({err})") from None
        if root.tag != "robot":
            raise self.fail(f"root element is <{root.tag}>, expected <robot>")
        self.urdf = self.parsed_urdf()
        limits = self.required(root, "motion_limits")

        wheels = [j for j in self.urdf.robot.joints if j.type == "continuous"]
        if len(wheels) != 2:
            raise self.fail(f"expected exactly two continuous wheel joints, found {len(wheels)}")
        base_names = {wheel.parent for wheel in wheels}
        if len(base_names) != 1:
            raise self.fail("the two wheel joints must share one parent link")
        radius, bottom, top = self.body_cylinder(base_names.pop())
        wheel_radius, wheel_separation, wheel_joints = self.wheels(wheels)
        mass, centre_of_mass, inertia = self.mass_properties()
        return Robot(
            name=self.urdf.robot.name,
            radius=radius,
            height=top,
            ground_clearance=bottom,
            wheel_radius=wheel_radius,
            wheel_separation=wheel_separation,
            max_linear_speed=self.limit(limits, "max_linear_speed"),
            max_angular_speed=self.limit(limits, "max_angular_speed"),
            max_wheel_speed=min(self.wheel_speed_limit(wheel) for wheel in wheels),
            max_wheel_acceleration=self.limit(limits, "max_wheel_acceleration"),
            mass=mass,
            centre_of_mass=centre_of_mass,
            inertia=inertia,
            wheel_joints=wheel_joints,
            source=self.path,
        )

    def parsed_urdf(self) -> yourdfpy.URDF:
        import yourdfpy  # here: it imports trimesh, which nothing else planning needs

        try:
            urdf = yourdfpy.URDF.load(str(self.path), build_scene_graph=True, load_meshes=False)
        except KeyError as err:
            raise self.fail(f"not a valid URDF (an element lacks its {err} attribute)") from None
        except AttributeError:
            raise self.fail("not a valid URDF (a <joint> lacks its <parent> or <child>)") from None
        except (ValueError, TypeError) as err:
            # A number that is not one, or a link that is no joint's child or two joints'.
            raise self.fail(f"not a valid URDF ({err})") from None
        if not urdf.validate():
            raise self.fail(f"not a valid URDF ({urdf.errors[0].msg})")
        return urdf

    def placement(self, link: str, offset: np.ndarray | None) -> np.ndarray:
        """4x4 pose of ``offset`` (a pose in ``link``'s frame) in the robot's root frame."""
        if link not in self.urdf.link_map:
            raise self.fail(f"link {link!r} is used by a joint but not defined")
        try:
            in_root = self.urdf.get_transform(link, self.urdf.base_link)
        except ValueError as err:
            raise self.fail(f"link {link!r} is not connected to the root link ({err})") from None
        return in_root if offset is None else in_root @ offset

    def body_cylinder(self, base: str) -> tuple[float, float, float]:
        """(radius, bottom, top) of the base link's collision cylinder, which must stand
        upright on the robot's origin."""
        link = self.urdf.link_map.get(base)
        if link is None:
            raise self.fail(f"wheel parent link {base!r} is not defined")
        radius, length, pose = self.collision_cylinder(base)
        axis, centre = pose[:3, 2], pose[:3, 3]
        if abs(abs(axis[2]) - 1) > ALIGNMENT_TOLERANCE:
            raise self.fail(f"collision cylinder of {base!r} is not vertical")
        if np.hypot(*centre[:2]) > ALIGNMENT_TOLERANCE:
            raise self.fail(
                f"collision cylinder of {base!r} is off the robot's origin by "
                f"({centre[0]:g}, {centre[1]:g}) m; centre it on the root link"
            )
        bottom, top = float(centre[2] - length / 2), float(centre[2] + length / 2)
        if bottom < 0:
            raise self.fail(
                f"collision cylinder of {base!r} reaches {bottom:.4f} m below the floor"
            )
        return radius, bottom, top

    def collision_cylinder(self, name: str) -> tuple[float, float, np.ndarray]:
        """(radius, length, pose in the root frame) of the link's first collision."""
        link = self.urdf.link_map[name]
        if not link.collisions:
            raise self.fail(f"<{name}> has no <collision> element")
        collision = link.collisions[0]
        cylinder = collision.geometry.cylinder if collision.geometry is not None else None
        if cylinder is None:
            raise self.fail(f"the collision of link {name!r} is not a <cylinder>")
        what = f"collision cylinder of link {name!r}"
        return (
            self.positive(cylinder.radius, f"the radius of the {what}"),
            self.positive(cylinder.length, f"the length of the {what}"),
            self.placement(name, collision.origin),
        )

    def wheels(self, wheels: list[yourdfpy.Joint]) -> tuple[float, float, tuple[str, str]]:
        """(radius, separation, (left, right) joint names): the wheels turn forward about
        the lateral axis (positive y points left)."""
        radii, lateral = [], []
        for wheel in wheels:
            radius, _, _ = self.collision_cylinder(wheel.child)
            pose = self.placement(wheel.child, None)
            axis = pose[:3, :3] @ wheel.axis
            if axis[1] <= 0 or abs(axis[1] - np.linalg.norm(axis)) > ALIGNMENT_TOLERANCE:
                raise self.fail(
                    f"joint {wheel.name!r} does not turn about the robot's left (+y) axis, "
                    "so a positive speed would not drive forward"
                )
            radii.append(radius)
            lateral.append(float(pose[1, 3]))
        if not math.isclose(radii[0], radii[1], rel_tol=1e-6):
            raise self.fail(f"wheel radii differ: {radii}")
        separation = self.positive(abs(lateral[0] - lateral[1]), "the wheel separation")
        left, right = wheels if lateral[0] > lateral[1] else reversed(wheels)
        return radii[0], separation, (left.name, right.name)

    def wheel_speed_limit(self, wheel: yourdfpy.Joint) -> float:
        if wheel.limit is None:
            raise self.fail(f"<{wheel.name}> has no <limit> element")
        return self.positive(wheel.limit.velocity, f"the velocity limit of joint {wheel.name!r}")

    def mass_properties(self) -> tuple[float | None, Vector | None, Matrix | None]:
        """Total mass, centre of mass and inertia about it of the links with an inertial."""
        bodies = []
        for link in self.urdf.robot.links:
            if link.inertial is None:
                continue
            mass = self.positive(link.inertial.mass, f"the mass of link {link.name!r}")
            pose = self.placement(link.name, link.inertial.origin)
            rotation = pose[:3, :3]
            inertia = rotation @ self.valid_inertia(link) @ rotation.T
            bodies.append((mass, pose[:3, 3], inertia))
        if not bodies:
            return None, None, None
        masses = np.array([mass for mass, _, _ in bodies])
        positions = np.array([position for _, position, _ in bodies])
        total = float(masses.sum())
        centre = masses @ positions / total
        inertia = np.zeros((3, 3))
        for mass, position, own in bodies:
            d = position - centre
            inertia += own + mass * (d @ d * np.eye(3) - np.outer(d, d))
        return (
            total,
            _vector(centre),
            (_vector(inertia[0]), _vector(inertia[1]), _vector(inertia[2])),
        )

    def valid_inertia(self, link: yourdfpy.Link) -> np.ndarray:
        """The link's inertia tensor, if a rigid body can have it: symmetric with positive
        principal moments, each at most the sum of the other two."""
        inertia = link.inertial.inertia
        if inertia is None:
            raise self.fail(f"the <inertial> of link {link.name!r} has no <inertia>")
        moments = np.linalg.eigvalsh(inertia) if np.isfinite(inertia).all() else [math.nan]
        if not (min(moments) > 0 and 2 * max(moments) <= sum(moments) * (1 + 1e-9)):
            raise self.fail(
                f"the inertia of link {link.name!r} is not a rigid body's: principal moments "
                f"{', '.join(f'{m:g}' for m in moments)} kg m^2 must be positive and each at "
                "most the sum of the other two"
            )
        return inertia

    def required(self, element: ET.Element, tag: str) -> ET.Element:
        found = element.find(tag)
        if found is None:
            where = element.get("name") or element.tag
            raise self.fail(f"<{where}> has no <{tag}> element")
        return found

    def limit(self, limits: ET.Element, tag: str) -> float:
        text = self.required(limits, tag).get("value")
        if text is None:
            raise self.fail(f"<{tag}> has no 'value' attribute")
        try:
            value = float(text)
        except ValueError:
            raise self.fail(f"<{tag} value={text!r}> is not a number") from None
        return self.positive(value, f"<{tag} value>")

    def positive(self, value: float | None, what: str) -> float:
        try:
            return positive_number(value, what)
        except GridplanInputError as err:
            raise self.fail(str(err)) from None


def _vector(values: np.ndarray) -> Vector:
    return (float(values[0]), float(values[1]), float(values[2]))
