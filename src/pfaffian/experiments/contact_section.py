"""The ``[contact]`` section of a scenario and the plant it selects.

Keys (each validated for type and range, a :class:`~pfaffian.errors.ValidationError` naming
the field otherwise):

* ``model`` – ``"rolling"`` (default: the ideal rolling constraints of the paper) or
  ``"slip"`` (the wheels slip; the contact rows become tyre forces,
  :mod:`pfaffian.sim.slip_plant`);
* ``friction_coefficient`` – μ of the tyre law (and of an external engine's ground),
  0.001 ≤ μ ≤ 10, default 1;
* ``gravity_mps2`` – g for the normal loads, default the vehicle's (the rover's is Table I's
  lunar g_u = 1.636 m/s²);
* ``slip_stiffness_scale`` – k multiplying both slip stiffnesses, 10⁻³ ≤ k ≤ 10⁶, default 1.

The slip model needs a vehicle with a contact description (``Vehicle.contact``) and the
Euler integrator (the slip plant's own step is the linearly implicit Euler step of
:mod:`pfaffian.sim.slip_plant`).
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache
from typing import Any

import numpy as np

import pfaffian.schema as schema
from pfaffian.errors import ValidationError
from pfaffian.experiments.shipped_kernels import Configuration
from pfaffian.mechanics.numeric import NumericModel, compile_reduced_system
from pfaffian.models.vehicle import Vehicle, vehicle_by_name
from pfaffian.sim.feasibility import Feasibility, check_reference
from pfaffian.sim.reference import ReferenceTable
from pfaffian.sim.slip_plant import SlipPlant, TyreParameters

#: Contact models.
CONTACT_MODELS = ("rolling", "slip")


def contact_fields(vehicle: Vehicle, _kind: str = "") -> dict[str, schema.Field]:
    """The schema of ``[contact]`` for a vehicle.

    Parameters
    ----------
    vehicle : Vehicle
        The scenario's vehicle (its gravity is the default).
    _kind : str, optional
        The reference kind (unused: the section is the same for every reference).

    Returns
    -------
    dict
        Key → :class:`~pfaffian.schema.Field`.
    """
    return {
        "model": schema.choice("rolling", CONTACT_MODELS),
        "friction_coefficient": schema.real(
            1.0, "0.001 ≤ value ≤ 10 (sliding friction μ)", lambda v: 1e-3 <= v <= 10
        ),
        "gravity_mps2": schema.bounded(vehicle.gravity_mps2, 0.01, 100.0, "m/s²"),
        "slip_stiffness_scale": schema.real(
            1.0,
            "1e-3 ≤ value ≤ 1e6 (multiplies the slip stiffnesses)",
            lambda v: 1e-3 <= v <= 1e6,
        ),
    }


def check_contact(values: Mapping[str, Mapping[str, Any]], vehicle: Vehicle) -> None:
    """Cross-section checks of a slip scenario.

    Parameters
    ----------
    values : Mapping
        Validated section → key → value.
    vehicle : Vehicle
        The vehicle.

    Raises
    ------
    ValidationError
        ``contact.model = "slip"`` for a vehicle without a contact description, or with
        the RK4 integrator.
    """
    if values["contact"]["model"] != "slip":
        return
    if vehicle.contact is None:
        raise ValidationError(
            "contact.model",
            f"is 'slip', but vehicle {vehicle.name!r} has no wheel contact description",
            "rolling",
        )
    if values["simulation"]["integrator"] != "euler":
        raise ValidationError(
            "simulation.integrator",
            f"is {values['simulation']['integrator']!r} with contact.model = 'slip'",
            "euler (the slip plant's linearly implicit Euler step)",
        )


@lru_cache(maxsize=8)
def slip_model(configuration: Configuration) -> NumericModel:
    """The slip reduction of a vehicle compiled with its uncertainty and contact kernels.

    Parameters
    ----------
    configuration : Configuration
        The vehicle, its parameters and variant.

    Returns
    -------
    NumericModel
        Cached per process and on disk.
    """
    from pfaffian.mechanics.contact import contact_extension, slip_reduction  # sympy

    model, parameters, variant = configuration
    vehicle = vehicle_by_name(model)
    values = dict(parameters)
    if vehicle.contact is None:
        raise ValidationError("contact.model", f"vehicle {model!r} has no contact", "rolling")
    contact = vehicle.contact(values, vehicle.uncertainty_defaults)
    rolling = vehicle.reduce(values)
    reduced = slip_reduction(rolling.system, contact)
    uncertainty = vehicle.uncertainty(reduced.system, variant, {})
    return compile_reduced_system(reduced, uncertainty, extension=contact_extension(contact))


def slip_plant(
    vehicle: Vehicle,
    values: Mapping[str, Mapping[str, Any]],
    rolling: NumericModel,
    uncertainty: Mapping[str, float],
) -> SlipPlant:
    """The slip plant of a scenario's values.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (with a contact description).
    values : Mapping
        Validated sections (``vehicle``, ``uncertainty``, ``contact``).
    rolling : NumericModel
        The vehicle's compiled rolling model (the controller's).
    uncertainty : Mapping[str, float]
        Every runtime uncertainty value.

    Returns
    -------
    SlipPlant
        The true plant.
    """
    if vehicle.contact is None:
        raise ValidationError(
            "contact.model", f"vehicle {vehicle.name!r} has no contact", "rolling"
        )
    parameters = tuple(sorted(values["vehicle"].items()))
    model = slip_model(Configuration(vehicle.name, parameters, values["uncertainty"]["variant"]))
    contact = vehicle.contact(dict(values["vehicle"]), uncertainty)
    section = values["contact"]
    tyre = TyreParameters(
        friction_coefficient=section["friction_coefficient"],
        gravity_mps2=section["gravity_mps2"],
        stiffness_scale=section["slip_stiffness_scale"],
    )
    theta = np.array([uncertainty[name] for name in model.uncertainty_parameters])
    return SlipPlant(model, rolling, contact, tyre, theta)


def reference_feasibility(
    plant: SlipPlant, reference: ReferenceTable, position: tuple[str, str], model: NumericModel
) -> Feasibility:
    """The reference checked against the slip plant's contact (:mod:`pfaffian.sim.feasibility`).

    Parameters
    ----------
    plant : SlipPlant
        The slip plant (contact, μ, g).
    reference : ReferenceTable
        The reference (desired restricted coordinates at dt/2).
    position : tuple of str
        The restricted coordinates of the frame origin.
    model : NumericModel
        The rolling model (coordinate names).

    Returns
    -------
    Feasibility
        Verdict, peaks and the worst point.
    """
    index = [model.coordinate_names.index(name) for name in position]
    time_s = np.arange(reference.samples) * reference.spacing_s
    tyre = plant.tyre
    return check_reference(
        time_s, reference.q[:, index], plant.contact, tyre.friction_coefficient,
        tyre.gravity_mps2,
    )  # fmt: skip
