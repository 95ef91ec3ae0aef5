"""Concrete systems built only from the public core API.

:mod:`pfaffian.models.vehicle` is the catalogue of shipped vehicles (what scenarios select
with ``model = ...``); :func:`model_by_name` gives the reduction of one with its default
parameters, and :data:`MODELS` lists their names.
"""

from __future__ import annotations

from pfaffian.mechanics import ReducedSystem
from pfaffian.models.vehicle import VEHICLE_NAMES, vehicle_by_name

#: Names of the shipped models (the command line's ``pfaffian analyze NAME``).
MODELS: tuple[str, ...] = VEHICLE_NAMES


def model_by_name(name: str) -> ReducedSystem:
    """The reduction of a shipped model.

    Parameters
    ----------
    name : str
        One of :data:`MODELS`.

    Returns
    -------
    ReducedSystem
        The model with its default parameters.

    Raises
    ------
    ValidationError
        For an unknown name.
    """
    vehicle = vehicle_by_name(name)
    return vehicle.reduce(vehicle.default_parameters())
