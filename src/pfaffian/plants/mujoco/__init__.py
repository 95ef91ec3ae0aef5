"""MuJoCo as a second plant: MJCF from the vehicle description, and the plant adapter.

:mod:`~pfaffian.plants.mujoco.mjcf` writes the model (``docs/mujoco.md`` explains every
setting), :mod:`~pfaffian.plants.mujoco.coordinates` maps MuJoCo's state to the restricted
coordinates q and quasi-velocities η of the reduced model, and
:mod:`~pfaffian.plants.mujoco.loop` runs a controller (or an open-loop torque sequence) on it.
"""

from pfaffian.plants.mujoco.coordinates import CoordinateMap
from pfaffian.plants.mujoco.engine import MujocoVehicle
from pfaffian.plants.mujoco.loop import LoopTiming, run_closed_loop, run_open_loop
from pfaffian.plants.mujoco.mjcf import ContactSettings, mjcf

__all__ = [
    "ContactSettings",
    "CoordinateMap",
    "LoopTiming",
    "MujocoVehicle",
    "mjcf",
    "run_closed_loop",
    "run_open_loop",
]
