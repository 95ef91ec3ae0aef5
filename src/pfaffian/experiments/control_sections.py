"""The scenario sections of the real controller: ``[actuators]`` and ``[sampling]``.

``[actuators]`` (motor limits, :mod:`pfaffian.control.actuators`):

* ``input_limit`` – symmetric saturation |τ| ≤ limit per motor: one number for every
  input, or a table keyed by the vehicle's input groups (``torque_groups``; groups left out
  are unlimited); in the input's own unit (the vehicle's ``input_units``: N·m for a torque,
  N for a thrust);
* ``input_rate_limit_per_s`` – optional slew-rate limit |dτ/dt|, the same two forms, in the
  input's unit per second.

The names of earlier versions, ``torque_limit_Nm`` and ``rate_limit_Nm_per_s``, still read
(:data:`RENAMED`; both spellings in one section are an error naming both).

``[sampling]`` (sampled-data control and sensing, :mod:`pfaffian.control.sampling`):

* ``controller_rate_hz`` – updates per second, zero-order hold in between; the plant keeps
  its step, so 1/(rate·dt_s) must be a whole number of steps;
* ``delay_s`` – measurement delay, a whole number of plant steps;
* ``position_noise_m``, ``angle_noise_rad``, ``velocity_noise`` – standard deviations of the
  white noise on the measured restricted coordinates (the vehicle's ``position``
  coordinates in m, every other coordinate an angle in rad) and quasi-velocities (each in
  its own unit);
* ``seed`` – the noise stream, 0 ≤ seed < 2³².

``[allocation]`` (:mod:`pfaffian.control.traction`):

* ``method`` – ``"pseudo_inverse"`` (default: the paper's minimum-norm allocation, Remark 8),
  ``"load_weighted"`` (minimum of a norm weighted by the wheels' normal loads) or
  ``"traction"`` (the same norm subject to each wheel's friction circle μN and the motor
  limits, an exact small QP per control update). The last two need a vehicle with a wheel
  contact description; μ and g come from ``[contact]``, the limits from ``[actuators]``.

With any ``[sampling]`` key the controller is a sampled-data one (its integral states
advance by Euler at its own period); without, the continuous law runs at every integrator
stage on the true state, as in the paper. Missing keys keep the ideal world (``None``: no
limit, no sampling). Errors are :class:`~pfaffian.errors.ValidationError` naming the field.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from functools import lru_cache
from typing import Any

import numpy as np

import pfaffian.checks as checks
import pfaffian.schema as schema
from pfaffian.control.actuators import ActuatorLimits
from pfaffian.control.allocation import Allocator, PseudoInverseAllocator
from pfaffian.control.sampling import Sampling
from pfaffian.control.traction import (
    ALLOCATION_METHODS,
    LoadWeightedAllocator,
    TractionAllocator,
    WheelTraction,
)
from pfaffian.errors import ValidationError
from pfaffian.mechanics.numeric import NumericModel
from pfaffian.metric_names import RENAMED_KEYS
from pfaffian.models.vehicle import Vehicle, vehicle_by_name

#: The sections this module declares, in scenario order.
CONTROL_SECTIONS = ("actuators", "sampling")

#: Keys of ``[actuators]`` that earlier versions read → their names now
#: (:data:`pfaffian.metric_names.RENAMED_KEYS`).
RENAMED = RENAMED_KEYS["actuators"]
#: The limits, key → the suffix of their unit after the input's unit.
_LIMITS = {"input_limit": "", "input_rate_limit_per_s": "/s"}
_OLD_NAME = {new: old for old, new in RENAMED.items()}
_NOISE = {"position_noise_m": ("m", 10.0), "angle_noise_rad": ("rad", math.pi),
          "velocity_noise": ("the quasi-velocity's unit", 100.0)}  # fmt: skip
_SAMPLING_KEYS = ("controller_rate_hz", "delay_s", *_NOISE, "seed")
_RATE = "0 < rate ≤ 1/dt_s{}, a whole number of plant steps per update"


def group_units(vehicle: Vehicle) -> dict[str, str | None]:
    """The unit of each input group of a vehicle (its ``torque_groups``).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (its ``input_units``, N·m unless given).

    Returns
    -------
    dict
        Group → the unit its inputs share (``"N"``, ``"N·m"``), or ``None`` for a group
        mixing units.
    """
    units = {g: {vehicle.input_unit(name) for name in m} for g, m in vehicle.torque_groups.items()}
    return {group: unit.pop() if len(unit) == 1 else None for group, unit in units.items()}


def limit_unit(key: str, vehicle: Vehicle) -> str:
    """The unit of one ``[actuators]`` limit given as one number for every input.

    Parameters
    ----------
    key : str
        ``"input_limit"`` or ``"input_rate_limit_per_s"``.
    vehicle : Vehicle
        The vehicle (:func:`group_units`).

    Returns
    -------
    str
        ``"N·m"`` (``"N·m/s"``) when every input group has that unit, otherwise the units
        per group, e.g. ``"in each input's unit (thrust: N, yaw: N·m)"``.
    """
    units, per_second = group_units(vehicle), _LIMITS[key]
    shared = set(units.values()) or {"N·m"}
    if len(shared) == 1 and None not in shared:
        return f"{shared.pop()}{per_second}"
    listed = ", ".join(f"{g}: {u}{per_second}" for g, u in units.items() if u is not None)
    return f"in each input's unit{f' ({listed})' if listed else ''}"


def _limit(key: str, vehicle: Vehicle) -> schema.Field:
    """A motor limit: one number for every input, or a table keyed by the input groups."""
    units, per_second = group_units(vehicle), _LIMITS[key]
    allowed = (
        f"a number 0 < value ≤ 1e6 {limit_unit(key, vehicle)}, "
        f"or a table of them keyed by {sorted(units)}"
    )

    def within(value: float) -> bool:
        return 0 < value <= 1e6

    def read(value: object, where: str) -> Any:
        if not isinstance(value, Mapping):
            return checks.number(value, where, allowed, within)
        unknown = sorted(set(value) - set(units))
        if unknown:
            raise ValidationError(
                f"{where}.{unknown[0]}", "is not an input group", ", ".join(units) or "none"
            )
        return {
            g: checks.number(v, f"{where}.{g}", _group_range(units[g], per_second), within)
            for g, v in value.items()
        }

    return schema.custom(None, allowed, read, aliases=(_OLD_NAME[key],))


def _group_range(unit: str | None, per_second: str) -> str:
    """The allowed text of one group's limit, in the group's unit where it has one."""
    return f"0 < value ≤ 1e6 {unit}{per_second}" if unit else "0 < value ≤ 1e6 (each input's unit)"


def actuator_fields(vehicle: Vehicle, _kind: str = "") -> dict[str, schema.Field]:
    """The schema of ``[actuators]`` for a vehicle (its input groups and units).

    Parameters
    ----------
    vehicle : Vehicle
        The scenario's vehicle.
    _kind : str, optional
        The reference kind (unused).

    Returns
    -------
    dict
        Key → :class:`~pfaffian.schema.Field` (every default ``None``: no limit).
    """
    return {key: _limit(key, vehicle) for key in _LIMITS}


def _noise(key: str, unit: str, high: float) -> schema.Field:
    """A standard deviation of measurement noise, 0 ≤ σ ≤ high."""
    return schema.real(None, f"0 ≤ {key} ≤ {high:g} ({unit})", lambda v: 0 <= v <= high)


def sampling_fields(_vehicle: Vehicle, _kind: str = "") -> dict[str, schema.Field]:
    """The schema of ``[sampling]`` (the multiples of dt_s: :func:`check_sampling`).

    Parameters
    ----------
    _vehicle : Vehicle
        The scenario's vehicle (unused).
    _kind : str, optional
        The reference kind (unused).

    Returns
    -------
    dict
        Key → :class:`~pfaffian.schema.Field` (every default ``None``: not sampled).
    """
    noise = {key: _noise(key, unit, high) for key, (unit, high) in _NOISE.items()}
    return {
        "controller_rate_hz": schema.real(None, _RATE.format(""), lambda v: 0 < v <= 1e6),
        "delay_s": schema.real(None, "0 ≤ delay_s ≤ 10 s", lambda v: 0 <= v <= 10),
        **noise,
        "seed": schema.integer(None, 0, 2**32 - 1, "an integer 0 ≤ seed < 2³²"),
    }


def _whole_steps(where: str, period_s: float, dt: float) -> int:
    steps = round(period_s / dt)
    if abs(steps * dt - period_s) > 1e-9 * max(period_s, dt):
        raise ValidationError(
            where, f"gives {period_s / dt:.6g} plant steps", f"a whole number of dt_s = {dt} s"
        )
    return steps


def check_sampling(values: Mapping[str, Mapping[str, Any]], _vehicle: Vehicle) -> None:
    """The sampling period and the delay are whole numbers of plant steps dt_s.

    Parameters
    ----------
    values : Mapping
        Validated section → key → value (``simulation``, ``sampling``).
    _vehicle : Vehicle
        The vehicle (unused).

    Raises
    ------
    ValidationError
        Naming ``sampling.controller_rate_hz`` (above 1/dt_s, or not a whole number of
        steps per update) or ``sampling.delay_s``.
    """
    dt = float(values["simulation"]["dt_s"])
    sampling = values["sampling"]
    rate = sampling["controller_rate_hz"]
    if rate is not None:
        if rate > 1 / dt * (1 + 1e-12):
            allowed = _RATE.format(f" = {1 / dt:g} Hz")
            raise ValidationError("sampling.controller_rate_hz", f"is {rate}", allowed)
        _whole_steps("sampling.controller_rate_hz", 1 / rate, dt)
    if sampling["delay_s"] is not None:
        _whole_steps("sampling.delay_s", sampling["delay_s"], dt)


def _per_input(value: Any, vehicle: Vehicle, inputs: list[str]) -> tuple[float, ...]:
    if value is None:
        return tuple(math.inf for _ in inputs)
    if not isinstance(value, Mapping):
        return tuple(float(value) for _ in inputs)
    limit = {name: float(v) for g, v in value.items() for name in vehicle.torque_groups[g]}
    return tuple(limit.get(name, math.inf) for name in inputs)


def actuator_limits(
    values: Mapping[str, Any], vehicle: Vehicle, model: NumericModel
) -> ActuatorLimits | None:
    """The motors' limits of a validated ``[actuators]`` section.

    Parameters
    ----------
    values : Mapping
        The validated section (:func:`actuator_fields`).
    vehicle : Vehicle
        Its input groups.
    model : NumericModel
        Its input names.

    Returns
    -------
    ActuatorLimits or None
        One limit per input; ``None`` when no limit is set.
    """
    if all(values[key] is None for key in _LIMITS):
        return None
    inputs = model.input_names
    return ActuatorLimits(
        _per_input(values["input_limit"], vehicle, inputs),
        _per_input(values["input_rate_limit_per_s"], vehicle, inputs),
    )


def sampling_of(
    values: Mapping[str, Any], vehicle: Vehicle, model: NumericModel, dt_s: float
) -> Sampling | None:
    """The sampled-data controller of a validated ``[sampling]`` section.

    Parameters
    ----------
    values : Mapping
        The validated section (:func:`sampling_fields`).
    vehicle : Vehicle
        Its ``position`` coordinates (the others of q are angles).
    model : NumericModel
        Its coordinates and quasi-velocities.
    dt_s : float
        Plant step, s.

    Returns
    -------
    Sampling or None
        ``None`` when no key is set (the continuous controller).
    """
    if all(values[key] is None for key in _SAMPLING_KEYS):
        return None
    rate = values["controller_rate_hz"]
    hold = round(1 / (rate * dt_s)) if rate is not None else 1
    delay = round((values["delay_s"] or 0.0) / dt_s)
    position, angle = values["position_noise_m"] or 0.0, values["angle_noise_rad"] or 0.0
    q_sigma = tuple(position if c in vehicle.position else angle for c in model.coordinate_names)
    eta_sigma = tuple(values["velocity_noise"] or 0.0 for _ in model.quasi_velocity_names)
    return Sampling(hold, delay, q_sigma, eta_sigma, values["seed"] or 0)


def allocation_fields(_vehicle: Vehicle, _kind: str = "") -> dict[str, schema.Field]:
    """The schema of ``[allocation]`` (the same for every vehicle and reference).

    Parameters
    ----------
    _vehicle : Vehicle
        The scenario's vehicle (unused: checked across sections by :func:`check_allocation`).
    _kind : str, optional
        The reference kind (unused).

    Returns
    -------
    dict
        Key → :class:`~pfaffian.schema.Field`.
    """
    return {"method": schema.choice("pseudo_inverse", ALLOCATION_METHODS)}


def check_allocation(values: Mapping[str, Mapping[str, Any]], vehicle: Vehicle) -> None:
    """A traction-aware allocation needs the vehicle's wheels.

    Parameters
    ----------
    values : Mapping
        Validated section → key → value.
    vehicle : Vehicle
        The vehicle.

    Raises
    ------
    ValidationError
        Naming ``allocation.method`` for a vehicle without a contact description.
    """
    method = values["allocation"]["method"]
    if method != "pseudo_inverse" and vehicle.contact is None:
        raise ValidationError(
            "allocation.method",
            f"is {method!r}, but vehicle {vehicle.name!r} has no wheel contact description",
            "pseudo_inverse",
        )


@lru_cache(maxsize=8)
def _input_matrix(name: str, parameters: tuple[tuple[str, float], ...]) -> tuple[Any, ...]:
    """B̂ of a vehicle as numbers (full coordinates × inputs) and its coordinate names."""
    system = vehicle_by_name(name).reduce(dict(parameters)).system
    matrix = system.inputs.subs(system.parameters)
    if matrix.free_symbols:
        raise ValidationError(
            "allocation.method",
            f"needs a constant input matrix; B̂ depends on {sorted(map(str, matrix.free_symbols))}",
            "pseudo_inverse",
        )
    names = tuple(str(c) for c in system.coordinates)
    import sympy as sp  # a symbolic matrix: sympy is loaded already

    return np.array(sp.matrix2numpy(matrix, dtype=float)), names


def wheel_traction(
    vehicle: Vehicle,
    values: Mapping[str, Mapping[str, Any]],
    model: NumericModel,
    uncertainty: Mapping[str, float],
) -> WheelTraction:
    """What the allocation knows of a scenario's wheels (:class:`WheelTraction`).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (with a contact description).
    values : Mapping
        Validated sections (``vehicle``, ``contact``, ``actuators``).
    model : NumericModel
        The rolling model (its input names).
    uncertainty : Mapping[str, float]
        Every runtime uncertainty value (the payload's mass and position).

    Returns
    -------
    WheelTraction
        Drive matrix D_ij = B̂[ψ_i, j]/R_i, wheel positions, mass, centre, μ, g, motor limits.
    """
    if vehicle.contact is None:
        raise ValidationError(
            "allocation.method", "needs a wheel contact description", "pseudo_inverse"
        )
    contact = vehicle.contact(dict(values["vehicle"]), uncertainty)
    B_hat, names = _input_matrix(vehicle.name, tuple(sorted(values["vehicle"].items())))
    drive = np.array([B_hat[names.index(w.spin.name)] / w.radius for w in contact.wheels])
    limits = actuator_limits(values["actuators"], vehicle, model)
    unlimited = np.full(model.n_inputs, np.inf)
    torque = np.array(limits.torque_limit) if limits is not None else unlimited
    section = values["contact"]
    return WheelTraction(
        drive, np.array([w.position for w in contact.wheels]), contact.mass, contact.centre,
        section["gravity_mps2"], section["friction_coefficient"], torque,
        np.array(contact.has_lateral),
    )  # fmt: skip


def allocator_of(
    vehicle: Vehicle,
    values: Mapping[str, Mapping[str, Any]],
    model: NumericModel,
    uncertainty: Mapping[str, float],
) -> Allocator:
    """The allocator that ``[allocation] method`` selects.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    values : Mapping
        Validated sections.
    model : NumericModel
        The rolling model.
    uncertainty : Mapping[str, float]
        Every runtime uncertainty value.

    Returns
    -------
    Allocator
        Pseudo-inverse, load-weighted or constrained traction allocation.
    """
    method = values["allocation"]["method"]
    if method == "pseudo_inverse":
        return PseudoInverseAllocator()
    traction = wheel_traction(vehicle, values, model, uncertainty)
    if method == "load_weighted":
        return LoadWeightedAllocator(traction)
    return TractionAllocator(traction)
