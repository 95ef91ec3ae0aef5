"""External plants: independent physics engines behind pfaffian's controllers.

:mod:`pfaffian.plants.mujoco` generates an MJCF model from a vehicle's
:class:`~pfaffian.models.multibody.MultibodyDescription` and runs the trackers of
:mod:`pfaffian.control` on it. Above :mod:`pfaffian.sim`, below :mod:`pfaffian.experiments`.
"""

from pfaffian.plants import mujoco

__all__ = ["mujoco"]
