"""Concrete systems built only from the public core API.

:mod:`pfaffian.models.vehicle` is the catalog of shipped vehicles: a :class:`Vehicle` is
what a scenario selects by name (:data:`VEHICLE_NAMES`, :func:`vehicle_by_name`; your own
with :func:`register_vehicle`). Each vehicle's module builds its
:class:`~pfaffian.mechanics.system.ConstrainedSystem` and reduction (``rover``, ``car``,
``differential_drive``, ``chaplygin_sleigh``). In pfaffian a *model* is always the compiled
:class:`~pfaffian.mechanics.numeric.NumericModel` of a reduced system.
"""

from pfaffian.models.vehicle import (
    VEHICLE_NAMES,
    Parameter,
    Vehicle,
    register_vehicle,
    vehicle_by_name,
)

__all__ = ["VEHICLE_NAMES", "Parameter", "Vehicle", "register_vehicle", "vehicle_by_name"]
