"""MuJoCo as a second plant: MJCF from the vehicle description, and the plant adapter.

:mod:`~pfaffian.plants.mujoco.mjcf` writes the model (``docs/mujoco.md`` explains every
setting), :mod:`~pfaffian.plants.mujoco.coordinates` maps MuJoCo's state to the restricted
coordinates q and quasi-velocities η of the reduced model, and
:mod:`~pfaffian.plants.mujoco.loop` runs a controller (or an open-loop torque sequence) on it.
"""
