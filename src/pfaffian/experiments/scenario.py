"""Scenario files (TOML): every value of an experiment, validated field by field.

A scenario names its vehicle in ``[vehicle]`` with ``name`` (default ``"rover"``, see
:mod:`pfaffian.models.vehicle`; a shipped or registered name, or ``module:attribute``),
beside its parameters (Table I for the rover), and has the sections ``[uncertainty]``
(variant and runtime parameters of the vehicle's uncertainty model), ``[controller]``,
``[reference]`` (``kind`` = the paper's ``steering-commands``, for a vehicle with
:attr:`~pfaffian.models.vehicle.Vehicle.steering_commands`, or an output path:
``figure-eight``, ``lane-change``), ``[simulation]``, ``[metrics]`` and ``[contact]`` (the
ground: ``model`` rolling or slip, ``friction_coefficient`` μ, default 1.0,
``gravity_mps2``, default the vehicle's — lunar 1.636 m/s² for the rover, Table I's g_u —
and ``slip_stiffness_scale``; :mod:`pfaffian.experiments.contact_section`), the real
controller's ``[actuators]`` and ``[sampling]`` (:mod:`pfaffian.experiments.control_sections`),
plus ``name`` and ``description``. The schema of ``[vehicle]``, ``[uncertainty]`` and
``[reference]`` follows the vehicle and the reference kind. Missing keys take the defaults
(the paper's values for the rover); unknown keys and sections are errors. Every error is a
:class:`~pfaffian.errors.ValidationError` naming the field (``controller.eps1``) and the
allowed range, so that the command line can print one line and exit with status 2.

The top-level key ``model = "NAME"`` of earlier files is read as ``[vehicle] name``, with a
one-line ``FutureWarning`` (a TOML file cannot have both a key ``vehicle`` and a table
``[vehicle]``, hence the name inside the table).

Adding a section
----------------
Every section is one entry of :data:`SECTION_FIELDS`: a function of the vehicle and the
reference kind that returns the section's table of :class:`~pfaffian.schema.Field`
records (:mod:`pfaffian.schema`: ``real``, ``positive``, ``bounded``, ``integer``,
``choice``, ``pair``). Its values are then read, defaulted, range-checked and reported like
every other section's, and ``Scenario.section("name")`` returns them. A check across keys
or sections goes into :func:`check_consistency`. For example, a ``[wind]`` section::

    from pfaffian import schema

    def wind_fields(vehicle, kind):
        return {
            "speed_mps": schema.real(0.0, "0 ≤ speed_mps ≤ 50 m/s", lambda v: 0 <= v <= 50),
            "profile": schema.choice("steady", ("steady", "gusts")),
        }

    SECTION_FIELDS["wind"] = wind_fields   # or an entry in the literal below

(``[actuators]`` and ``[sampling]``, :mod:`pfaffian.experiments.control_sections`, are
such entries; their checks against ``dt_s`` are :func:`check_sampling`.)
"""

from __future__ import annotations

import math
import tomllib
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pfaffian import schema
from pfaffian.control.switching import EPS1_MAX
from pfaffian.errors import ValidationError
from pfaffian.experiments.contact_section import check_contact, contact_fields
from pfaffian.experiments.control_sections import (
    actuator_fields,
    allocation_fields,
    check_allocation,
    check_sampling,
    sampling_fields,
)
from pfaffian.models.rover_data import RoverParameters
from pfaffian.models.vehicle import Vehicle, module_search_path, vehicle_by_name
from pfaffian.schema import Field
from pfaffian.sim.simulate import INTEGRATORS

#: Reference kinds: the paper's quasi-velocity commands and output paths.
REFERENCE_KINDS = ("steering-commands", "figure-eight", "lane-change")


def _at_least(low: float) -> Callable[[float], bool]:
    return lambda v: v >= low


_STEER = "|δ| < π/2 rad"
_REFERENCE_FIELDS: dict[str, dict[str, Field]] = {
    "steering-commands": {
        "acceleration_mps2": schema.bounded(0.18, 1e-6, 10.0, "m/s²"),
        "acceleration_time_s": schema.positive(100.0, "s"),
        "first_steer_time_s": schema.real(10.0, "≥ 0 s", _at_least(0)),
        "first_steer_rad": schema.real(0.047225, _STEER, lambda v: abs(v) < math.pi / 2),
        "second_steer_time_s": schema.real(40.0, "≥ 0 s", _at_least(0)),
        "second_steer_rad": schema.real(-0.052794, _STEER, lambda v: abs(v) < math.pi / 2),
        "ramp_s": schema.positive(2.0, "s"),
    },
    "figure-eight": {
        "size_m": schema.bounded(10.0, 0.1, 1e4, "m"),
        "period_s": schema.bounded(60.0, 1.0, 1e5, "s"),
        "ramp_s": schema.bounded(5.0, 0.1, 1e3, "s"),
    },
    "lane-change": {
        "speed_mps": schema.bounded(5.0, 0.01, 100.0, "m/s"),
        "ramp_s": schema.bounded(5.0, 0.1, 1e3, "s"),
        "start_s": schema.real(10.0, "≥ 0 s", _at_least(0)),
        "duration_s": schema.bounded(4.0, 0.1, 1e3, "s"),
        "width_m": schema.real(3.5, "|width| ≤ 100 m", lambda v: abs(v) <= 100),
    },
}


def reference_fields(kind: str) -> dict[str, Field]:
    """The ``[reference]`` schema of a reference kind.

    Parameters
    ----------
    kind : str
        One of :data:`REFERENCE_KINDS`.

    Returns
    -------
    dict
        Key → field (``kind`` and ``initial_lateral_offset_m`` included).
    """
    return {
        "kind": schema.choice(kind, REFERENCE_KINDS),
        **_REFERENCE_FIELDS[kind],
        "initial_lateral_offset_m": schema.real(0.5, "|offset| ≤ 10 m", lambda v: abs(v) <= 10),
    }


def _gain(name: str) -> Field:
    return schema.pair([1.0, 1.0], f"two numbers > 0 (diagonal of {name})", lambda v: min(v) > 0)


_CONTROLLER_FIELDS = {
    "Kv": _gain("K_v"),
    "Ke": _gain("K_e"),
    "tf_s": schema.real(10.0, "0 < tf_s ≤ 1000 s", lambda v: 0 < v <= 1000),
    "eps1": schema.real(0.31, f"0 < eps1 < 1/(1+√2) = {EPS1_MAX:.4f}", lambda v: 0 < v < EPS1_MAX),
    "eps2": schema.positive(1.0, "m/s²"),
    "kappa": schema.positive(0.55, "m/s"),
    "beta0": schema.positive(1e-4, "m/s²"),
    "initial_integral": schema.choice("integral", ("integral", "double_integral")),
}
_SIMULATION_FIELDS = {
    "dt_s": schema.real(1e-3, "0 < dt_s ≤ 0.01 s", lambda v: 0 < v <= 0.01),
    # ten hours: a streamed run's memory does not grow with it (pfaffian.sim.streaming)
    "duration_s": schema.real(120.0, "0 < duration_s ≤ 36000 s", lambda v: 0 < v <= 36000),
    "integrator": schema.choice("euler", INTEGRATORS),
    "log_every": schema.integer(10, 1),
}
_METRICS_FIELDS = {
    "steady_state_start_s": schema.real(15.0, "≥ 0 s", _at_least(0)),
    "convergence_tolerance_m": schema.positive(0.05, "m"),
    "chattering_corner_hz": schema.positive(1.0, "Hz"),
    "speed_window_start_s": schema.real(100.0, "≥ 0 s", _at_least(0)),
}


def _vehicle_fields(vehicle: Vehicle, _kind: str) -> dict[str, Field]:
    return {
        name: schema.positive(p.default, p.unit)
        if p.positive
        else schema.real(p.default, f"finite, {p.unit}")
        for name, p in vehicle.parameters.items()
    }


def _uncertainty_fields(vehicle: Vehicle, _kind: str) -> dict[str, Field]:
    fields = {"variant": schema.choice(vehicle.variants[0], vehicle.variants)}
    for name, value in vehicle.uncertainty_defaults.items():
        low, high, unit = vehicle.uncertainty_ranges[name]
        fields[name] = schema.bounded(value, low, high, unit)
    return fields


#: Section → its fields for a vehicle and a reference kind (see "Adding a section").
SECTION_FIELDS: dict[str, Callable[[Vehicle, str], dict[str, Field]]] = {
    "vehicle": _vehicle_fields,
    "uncertainty": _uncertainty_fields,
    "controller": lambda _vehicle, _kind: _CONTROLLER_FIELDS,
    "reference": lambda _vehicle, kind: reference_fields(kind),
    "simulation": lambda _vehicle, _kind: _SIMULATION_FIELDS,
    "metrics": lambda _vehicle, _kind: _METRICS_FIELDS,
    "contact": contact_fields,
    "allocation": allocation_fields,
    "actuators": actuator_fields,
    "sampling": sampling_fields,
}
#: Section names of every scenario.
SECTIONS = tuple(SECTION_FIELDS)
#: The top-level keys (not sections).
TOP_LEVEL = {"name": schema.text(None), "description": schema.text(""), "model": schema.text()}


def scenario_schema(vehicle: Vehicle, reference_kind: str) -> dict[str, dict[str, Field]]:
    """Section → key → field for a vehicle and a reference kind.

    Parameters
    ----------
    vehicle : Vehicle
        The scenario's vehicle.
    reference_kind : str
        One of :data:`REFERENCE_KINDS`.

    Returns
    -------
    dict
        The schema.
    """
    return {section: fields(vehicle, reference_kind) for section, fields in SECTION_FIELDS.items()}


@dataclass(frozen=True)
class Scenario:
    """A validated scenario.

    Parameters
    ----------
    name : str
        Short name.
    description : str
        What it is.
    values : dict
        Section → key → validated value (defaults filled in; ``values["vehicle"]`` holds the
        vehicle's parameters only).
    model : str, optional
        Name of the vehicle (``[vehicle] name``; :data:`pfaffian.models.vehicle.
        VEHICLE_NAMES`, a registered name or ``module:attribute``).
    """

    name: str
    description: str
    values: dict[str, dict[str, Any]]
    model: str = "rover"

    def section(self, name: str) -> dict[str, Any]:
        """One section's values.

        Parameters
        ----------
        name : str
            Section name.

        Returns
        -------
        dict
            Key → value.
        """
        return dict(self.values[name])

    @property
    def vehicle(self) -> Vehicle:
        """The vehicle description."""
        return vehicle_by_name(self.model)

    @property
    def rover(self) -> RoverParameters:
        """The rover parameters (rover scenarios only).

        Raises
        ------
        ValidationError
            For a scenario of another vehicle.
        """
        if self.model != "rover":
            raise ValidationError("model", f"is {self.model!r}", "rover")
        return RoverParameters.from_mapping(self.values["vehicle"])

    def with_changes(self, changes: Mapping[str, Mapping[str, Any]]) -> Scenario:
        """A copy with some values replaced (validated again).

        Parameters
        ----------
        changes : Mapping
            Section → key → new value (a key by its name now or an earlier one,
            :attr:`~pfaffian.schema.Field.aliases`).

        Returns
        -------
        Scenario
            The modified scenario.
        """
        unknown = set(changes) - set(self.values)
        if unknown:
            raise ValidationError(
                sorted(unknown)[0], "is not a scenario section", ", ".join(SECTIONS)
            )
        raw: dict[str, Any] = {"name": self.name, "description": self.description}
        fields = scenario_schema(self.vehicle, self.values["reference"]["kind"])
        for section, values in self.values.items():
            change = schema.current_keys(changes.get(section, {}), section, fields[section])
            raw[section] = {**values, **change}
        raw["vehicle"].setdefault("name", self.model)
        return parse_scenario(raw)


def _check_layout(raw: Mapping[str, Any]) -> None:
    for key, value in raw.items():
        if key in TOP_LEVEL:
            TOP_LEVEL[key].convert(value, key)
        elif key not in SECTIONS:
            hint = " (the vehicle's parameters are in [vehicle])" if key == "rover" else ""
            raise ValidationError(
                key,
                f"is not a scenario section or key{hint}",
                ", ".join([*sorted(TOP_LEVEL), *SECTIONS]),
            )
        elif not isinstance(value, Mapping):
            raise ValidationError(key, "must be a table ([section])")


def _vehicle(raw: Mapping[str, Any]) -> tuple[Vehicle, str]:
    """The vehicle named by ``[vehicle] name`` (or the deprecated top-level ``model``)."""
    section = raw.get("vehicle", {})
    field = "vehicle.name"
    name = section.get("name", "rover")
    if "model" in raw:
        if "name" in section:
            raise ValidationError("model", "is given with vehicle.name", "vehicle.name only")
        field, name = "model", raw["model"]
        warnings.warn(
            f"scenario key model = {name!r} is deprecated: write name = {name!r} in [vehicle]",
            FutureWarning,
            stacklevel=4,
        )
    try:
        return vehicle_by_name(name), name
    except ValidationError as error:  # vehicle_by_name names its argument "model"
        raise ValidationError(field, error.message, error.allowed) from None


def _reference_kind(raw: Mapping[str, Any], vehicle: Vehicle) -> str:
    default = "steering-commands" if vehicle.steering_commands else "figure-eight"
    kind = raw.get("reference", {}).get("kind", default)
    if kind not in REFERENCE_KINDS:
        raise ValidationError("reference.kind", f"is {kind!r}", " | ".join(REFERENCE_KINDS))
    if kind == "steering-commands" and not vehicle.steering_commands:
        raise ValidationError(
            "reference.kind",
            f"steering-commands need η = [spin rate, steering rate]; model {vehicle.name!r} "
            "has not",
            "figure-eight | lane-change",
        )
    return kind


def check_consistency(values: Mapping[str, Mapping[str, Any]], vehicle: Vehicle) -> None:
    """The checks across keys and sections of a scenario's values.

    Parameters
    ----------
    values : Mapping
        Section → key → value, each section already checked against its fields.
    vehicle : Vehicle
        The scenario's vehicle (its own checks across its parameters and uncertainty).

    Raises
    ------
    ValidationError
        Naming the later of two inconsistent fields.
    """
    reference = values["reference"]
    if reference["kind"] == "steering-commands" and (
        reference["second_steer_time_s"] <= reference["first_steer_time_s"]
    ):
        raise ValidationError(
            "reference.second_steer_time_s",
            f"is {reference['second_steer_time_s']}, not after first_steer_time_s",
            "> first_steer_time_s",
        )
    simulation = values["simulation"]
    steps = round(simulation["duration_s"] / simulation["dt_s"])
    if steps < 2:
        raise ValidationError("simulation.duration_s", "is shorter than two steps", "≥ 2·dt_s")
    if values["metrics"]["steady_state_start_s"] >= simulation["duration_s"]:
        raise ValidationError(
            "metrics.steady_state_start_s",
            f"is {values['metrics']['steady_state_start_s']} s, not before the end of the run "
            f"at {simulation['duration_s']} s (the steady-state metrics would be empty)",
            "< simulation.duration_s",
        )
    if simulation["log_every"] > steps:
        raise ValidationError("simulation.log_every", f"exceeds the {steps} steps", f"≤ {steps}")
    if vehicle.check_parameters is not None:
        try:
            vehicle.check_parameters(values["vehicle"])
        except ValidationError as error:  # the model names its own record (car.c): re-home it
            key = error.field.rpartition(".")[2]
            raise ValidationError(f"vehicle.{key}", error.message, error.allowed) from None
    uncertainty = dict(values["uncertainty"])
    uncertainty.pop("variant")
    vehicle.check_uncertainty(uncertainty)


def parse_scenario(raw: Mapping[str, Any], source: str = "scenario") -> Scenario:
    """Validate a scenario mapping (as read from TOML).

    Parameters
    ----------
    raw : Mapping
        Top-level keys and sections.
    source : str, optional
        Where it came from (for the default name).

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    ValidationError
        On an unknown model, section or key, a wrong type, or a value out of range.
    """
    _check_layout(raw)
    vehicle, model = _vehicle(raw)
    kind = _reference_kind(raw, vehicle)
    given = {**raw, "vehicle": {k: v for k, v in raw.get("vehicle", {}).items() if k != "name"}}
    values = {
        section: schema.parse_table(given.get(section, {}), section, fields)
        for section, fields in scenario_schema(vehicle, kind).items()
    }
    check_sampling(values, vehicle)
    check_consistency(values, vehicle)
    check_contact(values, vehicle)
    check_allocation(values, vehicle)
    return Scenario(
        str(raw.get("name", Path(source).stem)),
        str(raw.get("description", "")),
        values,
        model,
    )


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario TOML file.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    ValidationError
        If the file is missing, is not valid TOML, or a value is invalid.
    """
    raw = read_toml(path, "scenario")
    with module_search_path(Path(path).parent):  # a vehicle module next to the scenario file
        return parse_scenario(raw, str(path))


def read_toml(path: str | Path, field: str) -> dict[str, Any]:
    """Read a TOML file, with errors that name ``field``.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    field : str
        Field named in the error message (``"scenario"``, ``"spec"``).

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    ValidationError
        If the file cannot be read or is not valid TOML.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise ValidationError(field, f"cannot read {path} ({error.strerror})") from None
    except UnicodeDecodeError as error:
        raise ValidationError(
            field, f"{path} is not UTF-8 text (byte {error.start})", "a UTF-8 TOML file"
        ) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ValidationError(field, f"{path} is not valid TOML: {error}") from None
