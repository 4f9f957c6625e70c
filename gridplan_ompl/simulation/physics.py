"""Every physical and numerical setting of the simulation, each with its reason.

Anything not set here is MuJoCo's default: the Newton solver, pyramidal friction cones,
and soft contacts with ``solref = (0.02 s, 1)`` (a critically damped 20 ms contact
response), which the 1 ms step below resolves twenty times over.
"""

from __future__ import annotations

import mujoco

# Physics step (s). The wheels are 0.1 kg bodies on stiff contacts; 1 ms keeps the contact
# response (20 ms) and the wheel servo (10 ms, below) both well resolved.
TIMESTEP = 0.001

# Implicit-in-velocity integration: a velocity actuator acts as a damper on its joint, and
# MuJoCo integrates actuator damping implicitly with this integrator, so the servo is stable
# at any gain (accurate only with the motor inertia below).
INTEGRATOR = mujoco.mjtIntegrator.mjINT_IMPLICITFAST

# Reflected inertia of each wheel's motor (kg m^2), MuJoCo's joint armature: the rotor
# through the Kobuki's 6545:132 (49.6:1) gearbox (kobuki_driver parameters). No rotor
# inertia is published; 4e-7 kg m^2, usual for a small brushed DC motor, is our estimate,
# and 4e-7 * 49.6^2 = 1e-3. It also keeps the servo below numerically sound: on a bare
# 6e-5 kg m^2 wheel the implicit servo let the robot run 20-60 % farther than its wheels
# rolled while accelerating.
WHEEL_ARMATURE = 1e-3

# Wheel velocity servo gain kv (N m s/rad): torque = kv (commanded - actual wheel speed),
# capped at the URDF's <limit effort> (MuJoCo reads it as the joint's actuator force
# range). Per wheel the inertia is about J = m r^2 / 2 + armature = 3.1e-3 kg m^2 (half the
# robot at the rim, plus the motor), so kv = 0.3 gives a servo time constant J / kv of
# 10 ms, and a speed lag at the full wheel acceleration (28.5 rad/s^2) of
# J * 28.5 / kv = 0.3 rad/s (1.5 % of the 20 rad/s limit). Against RK4 at a 0.1 ms step,
# this servo at the 1 ms step ends a 1.6 s run of full acceleration, in-place turn and
# curve within 3 mm of the same place (tests/simulation/test_model.py checks it).
WHEEL_SERVO_GAIN = 0.3

# Sliding friction of tyre on floor: rubber on a hard indoor floor is about 1. MuJoCo takes
# the larger of two touching geoms' values, so both the wheels and the floor get it.
# Torsional and rolling friction do not act (contacts keep condim 3: sliding only).
TYRE_FLOOR_FRICTION = 1.0

# The casters stand for swivel casters, which roll freely in every direction: their
# contacts are frictionless (condim 1), and their higher priority makes that choice win
# over the floor's condim 3.
CASTER_CONDIM = 1
CASTER_PRIORITY = 1

# Controller rate (s): commands are held for this long, as a base's velocity interface
# does (100 Hz). The tracking law's closed-loop bandwidth (at most 3.5 rad/s, see
# controllers.py) is far below it.
CONTROL_PERIOD = 0.01

# After the trajectory ends the controller holds its last (resting) reference this long
# (s), so the final errors are those of a robot at rest.
SETTLE_TIME = 1.0


def apply_settings(spec: mujoco.MjSpec) -> None:
    """Set the step and integrator above on a model specification."""
    spec.option.timestep = TIMESTEP
    spec.option.integrator = INTEGRATOR
