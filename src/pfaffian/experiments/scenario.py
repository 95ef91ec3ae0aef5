"""Scenario files (TOML): every value of an experiment, validated field by field.

A scenario names its vehicle with the top-level key ``model`` (default ``"rover"``, see
:mod:`pfaffian.models.vehicle`) and has the sections ``[vehicle]`` (its parameters; Table I
for the rover), ``[uncertainty]`` (variant and runtime parameters of the vehicle's
uncertainty model), ``[controller]``, ``[reference]`` (``kind`` = the paper's
``steering-commands``, rover only, or an output path: ``figure-eight``, ``lane-change``),
``[simulation]``, ``[metrics]`` and ``[contact]`` (the ground: ``model`` rolling or slip,
``friction_coefficient`` μ, default 1.0, ``gravity_mps2``, default the vehicle's —
lunar 1.636 m/s² for the rover, Table I's g_u — and ``slip_stiffness_scale``;
:mod:`pfaffian.experiments.contact_section`), plus ``name``
and ``description``. The schema of
``[vehicle]``, ``[uncertainty]`` and ``[reference]`` follows the model and the reference
kind. Missing keys take the defaults (the paper's values for the rover); unknown keys and
sections are errors. Every error is a :class:`~pfaffian.errors.ValidationError`
naming the field (``controller.eps1``) and the allowed range, so that the command line can
print one line and exit with status 2.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pfaffian.control.switching import EPS1_MAX
from pfaffian.errors import ValidationError
from pfaffian.experiments.contact_section import check_contact, contact_fields
from pfaffian.models.rover import RoverParameters
from pfaffian.models.vehicle import Vehicle, module_search_path, vehicle_by_name
from pfaffian.sim.simulate import INTEGRATORS


@dataclass(frozen=True)
class Field:
    """Schema of one scenario value.

    Parameters
    ----------
    kind : str
        ``"float"``, ``"int"``, ``"str"`` or ``"pair"`` (two positive floats: a diagonal).
    default : object
        Value when the key is missing.
    allowed : str
        Human-readable allowed range, used in error messages.
    check : callable
        Predicate on the converted value.
    """

    kind: str
    default: Any
    allowed: str
    check: Callable[[Any], bool]


def _real(default: float, allowed: str, check: Callable[[float], bool]) -> Field:
    return Field("float", default, allowed, check)


def _positive(default: float, unit: str) -> Field:
    return _real(default, f"> 0 {unit}".strip(), lambda v: v > 0)


def _choice(default: str, choices: tuple[str, ...]) -> Field:
    return Field("str", default, " | ".join(choices), lambda v: v in choices)


def _vehicle_fields(vehicle: Vehicle) -> dict[str, Field]:
    fields: dict[str, Field] = {}
    for name, parameter in vehicle.parameters.items():
        if parameter.positive:
            fields[name] = _positive(parameter.default, parameter.unit)
        else:
            fields[name] = _real(parameter.default, f"finite, {parameter.unit}", math.isfinite)
    return fields


def _bounded(default: float, low: float, high: float, unit: str) -> Field:
    return _real(default, f"{low:g} ≤ value ≤ {high:g} {unit}", lambda v: low <= v <= high)


def _uncertainty_fields(vehicle: Vehicle) -> dict[str, Field]:
    fields = {"variant": _choice(vehicle.variants[0], vehicle.variants)}
    for name, value in vehicle.uncertainty_defaults.items():
        low, high, unit = vehicle.uncertainty_ranges[name]
        fields[name] = _bounded(value, low, high, unit)
    return fields


#: Reference kinds: the paper's quasi-velocity commands (rover only) and output paths.
REFERENCE_KINDS = ("steering-commands", "figure-eight", "lane-change")
#: Vehicles whose quasi-velocities are [wheel spin rate, steering rate] (Remark 13 commands).
COMMAND_VEHICLES = ("rover",)

_OFFSET = _real(0.5, "|offset| ≤ 10 m", lambda v: abs(v) <= 10)
_REFERENCE_FIELDS: dict[str, dict[str, Field]] = {
    "steering-commands": {
        "acceleration_mps2": _bounded(0.18, 1e-6, 10.0, "m/s²"),
        "acceleration_time_s": _positive(100.0, "s"),
        "first_steer_time_s": _real(10.0, "≥ 0 s", lambda v: v >= 0),
        "first_steer_rad": _real(0.047225, "|δ| < π/2 rad", lambda v: abs(v) < math.pi / 2),
        "second_steer_time_s": _real(40.0, "≥ 0 s", lambda v: v >= 0),
        "second_steer_rad": _real(-0.052794, "|δ| < π/2 rad", lambda v: abs(v) < math.pi / 2),
        "ramp_s": _positive(2.0, "s"),
    },
    "figure-eight": {
        "size_m": _bounded(10.0, 0.1, 1e4, "m"),
        "period_s": _bounded(60.0, 1.0, 1e5, "s"),
        "ramp_s": _bounded(5.0, 0.1, 1e3, "s"),
    },
    "lane-change": {
        "speed_mps": _bounded(5.0, 0.01, 100.0, "m/s"),
        "ramp_s": _bounded(5.0, 0.1, 1e3, "s"),
        "start_s": _real(10.0, "≥ 0 s", lambda v: v >= 0),
        "duration_s": _bounded(4.0, 0.1, 1e3, "s"),
        "width_m": _real(3.5, "|width| ≤ 100 m", lambda v: abs(v) <= 100),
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
        "kind": _choice(kind, REFERENCE_KINDS),
        **_REFERENCE_FIELDS[kind],
        "initial_lateral_offset_m": _OFFSET,
    }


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
    return {
        "vehicle": _vehicle_fields(vehicle),
        "uncertainty": _uncertainty_fields(vehicle),
        "controller": {
            "Kv": Field(
                "pair", [1.0, 1.0], "two numbers > 0 (diagonal of K_v)", lambda v: min(v) > 0
            ),
            "Ke": Field(
                "pair", [1.0, 1.0], "two numbers > 0 (diagonal of K_e)", lambda v: min(v) > 0
            ),
            "tf_s": _real(10.0, "0 < tf_s ≤ 1000 s", lambda v: 0 < v <= 1000),
            "eps1": _real(
                0.31, f"0 < eps1 < 1/(1+√2) = {EPS1_MAX:.4f}", lambda v: 0 < v < EPS1_MAX
            ),
            "eps2": _positive(1.0, "m/s²"),
            "kappa": _positive(0.55, "m/s"),
            "beta0": _positive(1e-4, "m/s²"),
            "initial_integral": _choice("integral", ("integral", "double_integral")),
        },
        "reference": reference_fields(reference_kind),
        "simulation": {
            "dt_s": _real(1e-3, "0 < dt_s ≤ 0.01 s", lambda v: 0 < v <= 0.01),
            "duration_s": _real(120.0, "0 < duration_s ≤ 3600 s", lambda v: 0 < v <= 3600),
            "integrator": _choice("euler", INTEGRATORS),
            "log_every": Field("int", 10, "integer ≥ 1", lambda v: v >= 1),
        },
        "metrics": {
            "steady_state_start_s": _real(15.0, "≥ 0 s", lambda v: v >= 0),
            "convergence_tolerance_m": _positive(0.05, "m"),
            "chattering_corner_hz": _positive(1.0, "Hz"),
            "speed_window_start_s": _real(100.0, "≥ 0 s", lambda v: v >= 0),
        },
        "contact": {key: Field(*spec) for key, spec in contact_fields(vehicle).items()},
    }


#: Section names of every scenario.
SECTIONS = (
    "vehicle", "uncertainty", "controller", "reference", "simulation", "metrics", "contact",
)  # fmt: skip
TOP_LEVEL = {"name", "description", "model"}


def _convert(section: str, key: str, value: Any, field: Field) -> Any:
    where = f"{section}.{key}"
    if field.kind == "str":
        if not isinstance(value, str):
            raise ValidationError(where, f"is {value!r}", field.allowed)
        converted: Any = value
    elif field.kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValidationError(where, f"is {value!r}, not an integer", field.allowed)
        converted = value
    elif field.kind == "pair":
        if (
            not isinstance(value, list)
            or len(value) != 2
            or any(isinstance(v, bool) or not isinstance(v, int | float) for v in value)
        ):
            raise ValidationError(where, f"is {value!r}", field.allowed)
        converted = [float(v) for v in value]
        if not all(math.isfinite(v) for v in converted):
            raise ValidationError(where, f"is {value!r}", field.allowed)
    else:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValidationError(where, f"is {value!r}, not a number", field.allowed)
        converted = float(value)
        if not math.isfinite(converted):
            raise ValidationError(where, f"is {value!r}", field.allowed)
    if not field.check(converted):
        raise ValidationError(where, f"is {value!r}", field.allowed)
    return converted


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
        Section → key → validated value (defaults filled in).
    model : str, optional
        Name of the vehicle (:data:`pfaffian.models.vehicle.VEHICLE_NAMES`).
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
            Section → key → new value.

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
        raw: dict[str, Any] = {
            "name": self.name, "description": self.description, "model": self.model,
        }  # fmt: skip
        for section, values in self.values.items():
            raw[section] = {**values, **dict(changes.get(section, {}))}
        return parse_scenario(raw)


def _check_layout(raw: Mapping[str, Any]) -> None:
    for key, value in raw.items():
        if key in TOP_LEVEL:
            if not isinstance(value, str):
                raise ValidationError(key, f"is {value!r}", "a string")
        elif key not in SECTIONS:
            hint = " (the vehicle's parameters are in [vehicle])" if key == "rover" else ""
            raise ValidationError(
                key,
                f"is not a scenario section or key{hint}",
                ", ".join([*sorted(TOP_LEVEL), *SECTIONS]),
            )
        elif not isinstance(value, Mapping):
            raise ValidationError(key, "must be a table ([section])")


def _reference_kind(raw: Mapping[str, Any], model: str) -> str:
    default = "steering-commands" if model in COMMAND_VEHICLES else "figure-eight"
    kind = raw.get("reference", {}).get("kind", default)
    if kind not in REFERENCE_KINDS:
        raise ValidationError("reference.kind", f"is {kind!r}", " | ".join(REFERENCE_KINDS))
    if kind == "steering-commands" and model not in COMMAND_VEHICLES:
        raise ValidationError(
            "reference.kind",
            f"steering-commands need η = [spin rate, steering rate]; model {model!r} has not",
            "figure-eight | lane-change",
        )
    return kind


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
    model = raw.get("model", "rover")
    vehicle = vehicle_by_name(model)
    kind = _reference_kind(raw, model)
    values: dict[str, dict[str, Any]] = {}
    for section, fields in scenario_schema(vehicle, kind).items():
        given = dict(raw.get(section, {}))
        unknown = sorted(set(given) - set(fields))
        if unknown:
            raise ValidationError(
                f"{section}.{unknown[0]}", "is not a known key", ", ".join(fields)
            )
        values[section] = {
            key: _convert(section, key, given[key], field) if key in given else field.default
            for key, field in fields.items()
        }
    reference = values["reference"]
    if kind == "steering-commands" and (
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
    check_contact(values, vehicle)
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
