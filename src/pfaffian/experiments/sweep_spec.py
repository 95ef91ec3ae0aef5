"""Sweep specifications (TOML): a scenario, grids, distributions, samples and a seed.

A sweep runs one scenario many times. Its specification names the scenario file (relative to
the specification), changes some of its values for every case (``[overrides]``, sections as in
a scenario, and ``duration_s`` for shortened runs), and then varies:

* **grids** (``[grid]``) – every combination is run: the controller kind (``"opid"``,
  ``"ors"``), the controller settings κ, ε₁, ε₂, β₀, t_f, K_v, K_e (keys ``kappa``, ``eps1``,
  ``eps2``, ``beta0``, ``tf_s``, ``Kv``, ``Ke``), and ``uncertainty_scale``, a factor on every
  uncertainty magnitude (the vehicle's
  :attr:`~pfaffian.models.vehicle.Vehicle.scaled_uncertainties`), and the keys of the
  real-world sections (:data:`SCENARIO_AXES`, named ``section.key``: the contact's μ and
  slip stiffness, the motors' input and rate limits, the controller rate, delay and noise
  levels, the allocation method; the axes ``actuators.torque_limit_Nm`` and
  ``actuators.rate_limit_Nm_per_s`` of earlier versions still read,
  :data:`pfaffian.metric_names.RENAMED_AXES`),
  each value validated by the scenario's own check;
* **distributions** (``[distributions]``) – each uncertain parameter of the scenario's
  vehicle (:func:`drawable`: payload mass, its path amplitudes and frequencies, inertia
  law, the rover's unbalanced mass and radius, friction, drag; not the vehicle's
  ``fixed_uncertainties`` and ``derived_rates``) drawn from ``uniform``,
  ``normal`` or ``truncated_normal``, ``samples`` times, within the vehicle's physical
  ranges; and the numeric keys of :data:`SCENARIO_AXES` within their ranges (a drawn
  controller rate is rounded to a whole number of plant steps per update). Any vehicle's
  scenario can be swept.

Example::

    scenario = "paper.toml"
    samples = 4
    seed = 2024
    duration_s = 40.0

    [overrides.metrics]
    steady_state_start_s = 15.0

    [grid]
    controller = ["opid", "ors"]
    kappa = [0.1, 0.3, 0.55, 1.0]

    [distributions]
    m_l = { kind = "truncated_normal", mean = 250.0, std = 25.0, low = 200.0, high = 300.0 }
    friction = { kind = "uniform", low = 120.0, high = 160.0 }

A real-world sweep (TOML's dotted keys are the ``section.key`` axes)::

    [grid]
    controller = ["opid", "ors"]
    contact.friction_coefficient = [0.3, 0.6, 1.0]
    sampling.controller_rate_hz = [1000.0, 100.0, 20.0]
    allocation.method = ["pseudo_inverse", "load_weighted"]

    [distributions]
    actuators.input_limit = { kind = "uniform", low = 20.0, high = 60.0 }

Cases are the grid points (the Cartesian product, in the order of :data:`GRID_AXES`) times the
samples. OPID has no switching law, so κ and β₀ do not apply to it: its points ignore those
axes and are run once per remaining setting. Random draws are **common across grid points**:
sample *k* uses the generator ``numpy.random.default_rng([seed, k, crc32(name)])`` for each
parameter, so every controller setting sees the same uncertainty realisations (a paired
comparison) and the draws do not depend on the number of workers, the order in which cases
finish, or which other parameters are drawn. The uncertainty scale multiplies the magnitudes
after the draw. A vehicle's ``derived_rates`` (the rover's printed rates of Table I,
``*_rate_printed``) are amplitude × frequency products; they are rescaled with their
amplitude and frequency so that ΔĈ stays consistent with the drawn laws.

Every error is a :class:`~pfaffian.errors.ValidationError` naming the field
(``distributions.m_l.high``, ``grid.kappa``) and the allowed range; unknown keys are errors.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import zlib
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

import pfaffian.checks as checks
from pfaffian import schema
from pfaffian.errors import ValidationError
from pfaffian.experiments.case import CONTROLLERS
from pfaffian.experiments.control_sections import RENAMED, limit_unit
from pfaffian.experiments.scenario import Scenario, load_scenario, read_toml
from pfaffian.metric_names import RENAMED_AXES, current_name
from pfaffian.models.vehicle import Vehicle

#: Controller settings that a grid may vary (keys of the scenario's ``[controller]``).
CONTROLLER_AXES = ("kappa", "eps1", "eps2", "beta0", "tf_s", "Kv", "Ke")
#: Keys of the real-world scenario sections that a grid may vary (``section.key``), and
#: the physical ranges of those a distribution may draw (low, high, unit; ``None``: grid
#: only). A drawn controller rate is rounded to the nearest whole number of plant steps.
SCENARIO_AXES: dict[str, tuple[float, float, str] | None] = {
    "contact.friction_coefficient": (1e-3, 10.0, "(μ)"),
    "contact.slip_stiffness_scale": (1e-3, 1e6, "(scale)"),
    "actuators.input_limit": (1e-6, 1e6, "(the input's unit)"),
    "actuators.input_rate_limit_per_s": (1e-6, 1e6, "(the input's unit per s)"),
    "sampling.controller_rate_hz": (1e-3, 1e6, "Hz"),
    "sampling.delay_s": (0.0, 10.0, "s"),
    "sampling.position_noise_m": (0.0, 10.0, "m"),
    "sampling.angle_noise_rad": (0.0, float(np.pi), "rad"),
    "sampling.velocity_noise": (0.0, 100.0, "(the quasi-velocity's unit)"),
    "allocation.method": None,
}
#: Every grid axis, in the order of the Cartesian product (the first varies slowest).
GRID_AXES = ("controller", *CONTROLLER_AXES, "uncertainty_scale", *SCENARIO_AXES)
#: Settings without effect on OPID (no switching law): OPID points ignore these axes.
SWITCHING_ONLY = ("kappa", "beta0")
#: Largest uncertainty scale.
MAX_SCALE = 100.0
#: Largest number of cases of one sweep.
MAX_CASES = 1_000_000
#: Samples drawn together (and cached) by :meth:`SweepSpec.draws`.
DRAW_BLOCK = 4096

Ranges = Mapping[str, tuple[float, float, str]]


def drawable(vehicle: Vehicle) -> dict[str, tuple[float, float, str]]:
    """The uncertainty parameters of a vehicle that a sweep may draw, with their ranges.

    Parameters
    ----------
    vehicle : Vehicle
        The base scenario's vehicle.

    Returns
    -------
    dict
        Name → (low, high, unit): the vehicle's own physical ranges
        (:attr:`~pfaffian.models.vehicle.Vehicle.uncertainty_ranges`).
    """
    return {
        name: limits
        for name, limits in vehicle.uncertainty_ranges.items()
        if name in vehicle.uncertainty_defaults
        and name not in vehicle.fixed_uncertainties
        and name not in vehicle.derived_rates
    }


def scenario_ranges(vehicle: Vehicle | None = None) -> dict[str, tuple[float, float, str]]:
    """The scenario keys that a sweep may draw (``section.key``), with their ranges.

    Parameters
    ----------
    vehicle : Vehicle, optional
        The base scenario's vehicle: the motor limits are in its inputs' units
        (:func:`~pfaffian.experiments.control_sections.limit_unit`).

    Returns
    -------
    dict
        Name → (low, high, unit) (:data:`SCENARIO_AXES` without the grid-only keys).
    """
    ranges = {name: limits for name, limits in SCENARIO_AXES.items() if limits is not None}
    if vehicle is not None:
        for key in RENAMED.values():
            low, high, _ = ranges[f"actuators.{key}"]
            ranges[f"actuators.{key}"] = (low, high, limit_unit(key, vehicle))
    return ranges


def input_units(vehicle: Vehicle) -> dict[str, str]:
    """The unit of each input a vehicle names (its input groups and ``input_units``).

    Stored in ``sweep.json``, so that the report labels the metrics of the inputs without
    the model (the orchestrating process never builds it).

    Parameters
    ----------
    vehicle : Vehicle
        Its groups (``torque_groups``) and its units (``input_units``, N·m unless given).

    Returns
    -------
    dict
        Input name → unit (``"N·m"``, ``"N"``).
    """
    named = [name for members in vehicle.torque_groups.values() for name in members]
    return {name: vehicle.input_unit(name) for name in [*named, *vehicle.input_units]}


#: Distribution kinds and their keys.
DISTRIBUTION_KEYS = {
    "uniform": ("low", "high"),
    "normal": ("mean", "std"),
    "truncated_normal": ("mean", "std", "low", "high"),
}


def distribution_fields(limits: tuple[float, float, str]) -> dict[str, dict[str, schema.Field]]:
    """The keys of each distribution kind for a parameter of some physical range.

    Parameters
    ----------
    limits : tuple
        The parameter's (low, high, unit) (:func:`drawable`).

    Returns
    -------
    dict
        Kind → key → field: ``low`` and ``high`` within the physical range, ``std`` > 0.
    """
    low, high, unit = limits
    physical = _physical_range(limits)
    keys = {
        "mean": schema.real(schema.REQUIRED, f"a number, {unit}"),
        "std": schema.real(schema.REQUIRED, f"> 0 {unit}", lambda v: v > 0),
        "low": schema.real(schema.REQUIRED, physical, lambda v: v >= low),
        "high": schema.real(schema.REQUIRED, physical, lambda v: v <= high),
    }
    return {kind: {key: keys[key] for key in names} for kind, names in DISTRIBUTION_KEYS.items()}


#: Metrics that the report may use as the steady-state error, and as the chattering measure.
ERROR_METRICS = (
    "max_position_error_m",
    "rms_position_error_m",
    "max_output_error_m",
    "rms_output_error_m",
)
CHATTERING_METRICS = ("chattering_rms", "chattering_peak")
#: The top-level keys of a specification (the tables are read by their own parsers).
TOP_LEVEL = {
    "name": schema.text(None),
    "description": schema.text(""),
    "scenario": schema.text(schema.REQUIRED, "path of a scenario TOML file"),
    "samples": schema.integer(1, 1, MAX_CASES),
    "seed": schema.integer(0, 0, 2**63 - 1),
    "duration_s": schema.real(None, "0 < duration_s ≤ 3600 s", lambda v: 0 < v <= 3600),
    "batch_size": schema.integer(None, 1, 100_000),
    "overrides": schema.subtable(),
    "grid": schema.subtable(),
    "distributions": schema.subtable(),
    "report": schema.subtable(),
}


@dataclass(frozen=True)
class Distribution:
    """A distribution of one uncertain parameter.

    Parameters
    ----------
    name : str
        The parameter (a key of :func:`drawable` of the vehicle).
    kind : str
        ``"uniform"`` (``low``, ``high``), ``"normal"`` (``mean``, ``std``) or
        ``"truncated_normal"`` (``mean``, ``std``, ``low``, ``high``: a normal conditioned on
        ``low ≤ x ≤ high``).
    parameters : dict of str to float
        The keys of the kind, in the parameter's unit.
    """

    name: str
    kind: str
    parameters: dict[str, float]

    def sample(self, rng: np.random.Generator) -> float:
        """One draw.

        Parameters
        ----------
        rng : numpy.random.Generator
            The generator (one per case and parameter, see the module docstring).

        Returns
        -------
        float
            The value.
        """
        return float(self.sample_each([rng])[0])

    def sample_each(self, rngs: Sequence[np.random.Generator]) -> np.ndarray:
        """One draw from each generator (vectorised; equal to :meth:`sample` for each).

        The truncated normal is drawn by inversion, as ``scipy.stats.truncnorm.rvs`` does
        (one uniform number per generator through the quantile function), with the quantile
        function evaluated once for all generators.

        Parameters
        ----------
        rngs : sequence of numpy.random.Generator
            The generators.

        Returns
        -------
        numpy.ndarray
            The values, one per generator.
        """
        p = self.parameters
        if self.kind == "uniform":
            return np.array([rng.uniform(p["low"], p["high"]) for rng in rngs], dtype=float)
        if self.kind == "normal":
            return np.array([rng.normal(p["mean"], p["std"]) for rng in rngs], dtype=float)
        from scipy.stats import truncnorm

        a = (p["low"] - p["mean"]) / p["std"]
        b = (p["high"] - p["mean"]) / p["std"]
        uniform = np.array([rng.uniform() for rng in rngs], dtype=float)
        values = truncnorm.ppf(uniform, a, b, loc=p["mean"], scale=p["std"])
        return np.clip(values, p["low"], p["high"])

    def to_dict(self) -> dict[str, Any]:
        """JSON-compatible form (as in the TOML file).

        Returns
        -------
        dict
            ``kind`` and the parameters.
        """
        return {"kind": self.kind, **self.parameters}


def parse_distribution(name: str, raw: Any, ranges: Ranges) -> Distribution:
    """Validate one ``[distributions]`` entry.

    Parameters
    ----------
    name : str
        The parameter.
    raw : Any
        The TOML table (``kind`` and its keys).
    ranges : Mapping
        The parameters that may be drawn and their physical ranges (:func:`drawable`).

    Returns
    -------
    Distribution
        The validated distribution.

    Raises
    ------
    ValidationError
        For an unknown parameter or kind, a missing or unknown key, or bounds outside the
        parameter's physical range.
    """
    where = f"distributions.{name}"
    if name not in ranges:
        raise ValidationError(where, "is not a parameter that can be drawn", ", ".join(ranges))
    kind, values = schema.parse_tagged(raw, where, distribution_fields(ranges[name]))
    if "low" in values and values["high"] <= values["low"]:
        raise ValidationError(
            f"{where}.high", f"is {values['high']}, not above low = {values['low']}", "> low"
        )
    return Distribution(name, kind, values)


@dataclass(frozen=True)
class ReportOptions:
    """How the report reads the table.

    Parameters
    ----------
    tracking_tolerance_m : float
        A case "tracked" if it succeeded and its steady-state error is at most this, m.
    error_metric : str
        The steady-state error column (one of :data:`ERROR_METRICS`).
    chattering_metric : str
        The chattering column (one of :data:`CHATTERING_METRICS`).
    """

    tracking_tolerance_m: float = 0.05
    error_metric: str = "max_position_error_m"
    chattering_metric: str = "chattering_rms"

    def __post_init__(self) -> None:
        # a sweep.json an earlier version wrote names the metric by its old name
        object.__setattr__(self, "chattering_metric", current_name(self.chattering_metric))

    def to_dict(self) -> dict[str, Any]:
        """JSON-compatible form.

        Returns
        -------
        dict
            The options.
        """
        return {
            "tracking_tolerance_m": self.tracking_tolerance_m,
            "error_metric": self.error_metric,
            "chattering_metric": self.chattering_metric,
        }


#: The keys of ``[report]``.
REPORT_FIELDS = {
    "tracking_tolerance_m": schema.positive(ReportOptions.tracking_tolerance_m, "m"),
    "error_metric": schema.choice(ReportOptions.error_metric, ERROR_METRICS),
    "chattering_metric": schema.choice(ReportOptions.chattering_metric, CHATTERING_METRICS),
}


def parse_report_options(raw: Any) -> ReportOptions:
    """Validate the ``[report]`` table.

    Parameters
    ----------
    raw : Any
        The table (may be empty).

    Returns
    -------
    ReportOptions
        The options.

    Raises
    ------
    ValidationError
        For an unknown key or a bad value.
    """
    if isinstance(raw, Mapping) and isinstance(raw.get("chattering_metric"), str):
        raw = {**raw, "chattering_metric": current_name(raw["chattering_metric"])}
    return ReportOptions(**schema.parse_table(raw, "report", REPORT_FIELDS))


def _grid_values(base: Scenario, axis: str, raw: Any) -> tuple[Any, ...]:
    where = f"grid.{axis}"
    if not isinstance(raw, list) or not raw:
        raise ValidationError(where, f"is {raw!r}", "a non-empty list of values")
    values: list[Any] = []
    for position, value in enumerate(raw):
        item = f"{where}[{position}]"
        if axis in SCENARIO_AXES:
            value = _scenario_value(base, axis, value, item)
        elif axis == "controller":
            if value not in CONTROLLERS:
                raise ValidationError(item, f"is {value!r}", " | ".join(CONTROLLERS))
        elif axis == "uncertainty_scale":
            allowed = f"0 ≤ scale ≤ {MAX_SCALE:g}"
            value = checks.number(value, item, allowed, lambda v: 0 <= v <= MAX_SCALE)
        else:
            if axis in ("Kv", "Ke") and checks.is_real(value):
                value = [value, value]
            try:
                value = base.with_changes({"controller": {axis: value}}).values["controller"][axis]
            except ValidationError as error:
                raise ValidationError(item, error.message, error.allowed) from None
            if axis in ("Kv", "Ke"):
                value = tuple(value)
        if value in values:
            raise ValidationError(item, f"repeats {value!r}", "distinct values")
        values.append(value)
    return tuple(values)


def _scenario_value(base: Scenario, axis: str, value: Any, item: str) -> Any:
    """A grid value of a scenario key, validated by the scenario's own section check."""
    section, key = axis.split(".")
    if section == "actuators" and not checks.is_real(value):
        raise ValidationError(item, f"is {value!r}", "a number (one limit for every motor)")
    try:
        return base.with_changes({section: {key: value}}).values[section][key]
    except ValidationError as error:
        raise ValidationError(item, error.message, error.allowed) from None


def whole_step_rate(rate_hz: float, dt_s: float) -> float:
    """The controller rate nearest to ``rate_hz`` with a whole number of plant steps per update.

    Parameters
    ----------
    rate_hz : float
        A drawn rate, Hz.
    dt_s : float
        Plant step, s.

    Returns
    -------
    float
        1/(dt·n) with n = max(1, round(1/(rate·dt))), Hz.
    """
    return 1.0 / (dt_s * max(1, round(1.0 / (rate_hz * dt_s))))


def flatten_sections(raw: Mapping[str, Any], where: str = "grid") -> dict[str, Any]:
    """``[grid]`` or ``[distributions]`` with scenario keys as ``section.key``.

    TOML reads a dotted key ``contact.friction_coefficient = [...]`` as a nested table; both
    that and the quoted key ``"contact.friction_coefficient"`` name the same axis. An axis
    of an earlier version (:data:`pfaffian.metric_names.RENAMED_AXES`) is read under its
    name now.

    Parameters
    ----------
    raw : Mapping
        The table as read.
    where : str, optional
        The table's name (``"grid"``, ``"distributions"``), for the errors.

    Returns
    -------
    dict
        The table with nested scenario sections flattened.

    Raises
    ------
    ValidationError
        For an axis given under its earlier and its current name (naming both).
    """
    sections = {axis.split(".")[0] for axis in SCENARIO_AXES}
    flat: dict[str, Any] = {}
    for key, value in raw.items():
        if key in sections and isinstance(value, Mapping) and "kind" not in value:
            flat.update({f"{key}.{inner}": item for inner, item in value.items()})
        else:
            flat[key] = value
    for old, new in RENAMED_AXES.items():
        if old in flat and new in flat:
            raise ValidationError(
                f"{where}.{old}", f"is also given as {where}.{new}, its name now", "one of the two"
            )
        if old in flat:
            flat[new] = flat.pop(old)
    return flat


def _fingerprint(obj: Any) -> str:
    text = json.dumps(obj, sort_keys=True, allow_nan=False, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class CaseSpec:
    """One case of a sweep: a grid point and a sample.

    Parameters
    ----------
    index : int
        Position in the sweep (rows of the table are sorted by it).
    point : int
        Grid point (the same for every sample of one controller setting).
    sample : int
        Sample number (the same draws for every grid point).
    controller : str
        ``"opid"`` or ``"ors"``.
    settings : dict
        Controller settings of the point (``kappa``, ``eps1``, ``eps2``, ``beta0``, ``tf_s``,
        ``Kv``, ``Ke``; κ and β₀ are ``None`` for OPID) and ``uncertainty_scale``.
    uncertainty : dict of str to float
        Every runtime uncertainty parameter of the case (drawn, scaled, rates made consistent).
    drawn : tuple of str
        The parameters that were drawn (checked against their physical range when run).
    key : str
        Content hash of everything that determines the result (the resolved base scenario,
        the controller and the changes): a stored row with this key is this case's result.
    """

    index: int
    point: int
    sample: int
    controller: str
    settings: dict[str, Any]
    uncertainty: dict[str, float]
    drawn: tuple[str, ...]
    key: str

    @property
    def changes(self) -> dict[str, dict[str, Any]]:
        """The changes to the base scenario (:meth:`Scenario.with_changes` form)."""
        return case_changes(self.settings, self.uncertainty)


def case_changes(settings: Mapping[str, Any], uncertainty: Mapping[str, float]) -> dict[str, Any]:
    """The scenario changes of a case: its controller settings, scenario keys and uncertainty.

    Parameters
    ----------
    settings : Mapping
        Grid-point settings and drawn scenario keys (``section.key``; ``None`` values – κ
        and β₀ of OPID, a scenario key the grid leaves at the base value – and the
        uncertainty scale are left out).
    uncertainty : Mapping
        Runtime uncertainty parameters.

    Returns
    -------
    dict
        ``{"controller": {...}, "uncertainty": {...}}`` and a table per changed section.
    """
    controller = {
        axis: list(value) if isinstance(value, tuple) else value
        for axis, value in settings.items()
        if axis in CONTROLLER_AXES and value is not None
    }
    changes: dict[str, Any] = {"controller": controller, "uncertainty": dict(uncertainty)}
    for axis, value in settings.items():
        if axis in SCENARIO_AXES and value is not None:
            section, key = axis.split(".")
            changes.setdefault(section, {})[key] = value
    return changes


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep specification.

    Parameters
    ----------
    name : str
        Short name.
    description : str
        What it is.
    scenario_path : pathlib.Path
        The scenario file.
    base : Scenario
        The scenario with the overrides and the duration applied.
    grid : dict of str to tuple
        Axis → values (every axis of :data:`GRID_AXES`; unset axes hold the base value).
    distributions : dict of str to Distribution
        Parameter → distribution.
    samples : int
        Draws per grid point.
    seed : int
        Sweep seed.
    duration_s : float or None
        Duration override, s.
    batch_size : int or None
        Cases per Dask task (``None``: chosen from the case length and the workers).
    report : ReportOptions
        How the report reads the table.
    overrides : dict
        The ``[overrides]`` as given (section → key → value).
    given_axes : tuple of str
        The axes set in ``[grid]``.
    """

    name: str
    description: str
    scenario_path: Path
    base: Scenario
    grid: dict[str, tuple[Any, ...]]
    distributions: dict[str, Distribution]
    samples: int
    seed: int
    duration_s: float | None
    batch_size: int | None
    report: ReportOptions = field(default_factory=ReportOptions)
    overrides: dict[str, dict[str, Any]] = field(default_factory=dict)
    given_axes: tuple[str, ...] = ()

    @cached_property
    def base_fingerprint(self) -> str:
        """Hash of the resolved base scenario's values."""
        return _fingerprint(self.base.values)

    @property
    def varying_axes(self) -> tuple[str, ...]:
        """Grid axes with more than one value, in :data:`GRID_AXES` order."""
        return tuple(axis for axis in GRID_AXES if len(self.grid[axis]) > 1)

    @cached_property
    def points(self) -> list[dict[str, Any]]:
        """The grid points: controller kind and settings (duplicates of OPID removed)."""
        points: list[dict[str, Any]] = []
        seen: set[tuple[Any, ...]] = set()
        for combination in itertools.product(*(self.grid[axis] for axis in GRID_AXES)):
            point = dict(zip(GRID_AXES, combination, strict=True))
            if point["controller"] == "opid":
                for axis in SWITCHING_ONLY:
                    point[axis] = None
            identity = tuple(point.values())
            if identity not in seen:
                seen.add(identity)
                points.append(point)
        return points

    def draws(self, sample: int) -> dict[str, float]:
        """The drawn parameters of one sample (before scaling).

        Parameters
        ----------
        sample : int
            Sample number.

        Returns
        -------
        dict of str to float
            Parameter → value.
        """
        block = self._draw_block(sample // DRAW_BLOCK)[sample % DRAW_BLOCK]
        return dict(zip(self.distributions, block.tolist(), strict=True))

    @cached_property
    def draw_table(self) -> np.ndarray:
        """Every sample's draws (before scaling): row = sample, column = distribution.

        Drawn in blocks of :data:`DRAW_BLOCK` samples (:meth:`draws` draws only the blocks it
        needs), each sample with its own generator (see the module docstring), so a sweep of
        many samples holds one float per draw.
        """
        blocks = range(0, self.samples, DRAW_BLOCK)
        return np.concatenate([self._draw_block(b // DRAW_BLOCK) for b in blocks])

    def _draw_block(self, block: int) -> np.ndarray:
        """The draws of samples ``block·DRAW_BLOCK`` … (cached on the instance)."""
        cache = self.__dict__.setdefault("_draw_blocks", {})
        if block not in cache:
            start, stop = block * DRAW_BLOCK, min((block + 1) * DRAW_BLOCK, self.samples)
            table = np.empty((stop - start, len(self.distributions)))
            for column, (name, dist) in enumerate(self.distributions.items()):
                code = zlib.crc32(name.encode())
                rngs = [np.random.default_rng([self.seed, k, code]) for k in range(start, stop)]
                table[:, column] = dist.sample_each(rngs)
            cache[block] = table
        return cache[block]

    def uncertainty(self, draws: Mapping[str, float], scale: float) -> dict[str, float]:
        """Every runtime uncertainty parameter for some draws and an uncertainty scale.

        Parameters
        ----------
        draws : Mapping
            Drawn parameter values (:meth:`draws`).
        scale : float
            Uncertainty scale (multiplies the vehicle's ``scaled_uncertainties``).

        Returns
        -------
        dict of str to float
            Parameter → value; derived rates rescaled with their amplitude and frequency.
        """
        vehicle = self.base.vehicle
        base = self.base.section("uncertainty")
        base.pop("variant")
        values = {**base, **{k: v for k, v in draws.items() if k not in SCENARIO_AXES}}
        for name in vehicle.scaled_uncertainties:
            values[name] = values[name] * scale
        for rate, (amplitude, frequency) in vehicle.derived_rates.items():
            nominal = base[amplitude] * base[frequency]
            product = values[amplitude] * values[frequency]
            values[rate] = base[rate] * product / nominal if nominal else product
        return values

    @cached_property
    def cases(self) -> list[CaseSpec]:
        """Every case, in index order (points, then samples); see :meth:`iter_cases`."""
        return list(self.iter_cases())

    @property
    def case_count(self) -> int:
        """The number of cases (grid points × samples), without generating them."""
        return len(self.points) * self.samples

    def iter_cases(self) -> Iterator[CaseSpec]:
        """The cases one at a time, in index order (a large sweep is never held in memory).

        Yields
        ------
        CaseSpec
            Every case: grid points, then samples.
        """
        for index in range(self.case_count):
            yield self.case(index)

    def case(self, index: int) -> CaseSpec:
        """One case by its index (point ``index // samples``, sample ``index % samples``).

        Parameters
        ----------
        index : int
            Position in the sweep, 0 ≤ index < :attr:`case_count`.

        Returns
        -------
        CaseSpec
            The case (equal to the ``index``-th of :meth:`iter_cases`).
        """
        point_index, sample = divmod(index, self.samples)
        point = self.points[point_index]
        settings = {axis: point[axis] for axis in GRID_AXES if axis != "controller"}
        draws = self.draws(sample)
        dt = float(self.base.values["simulation"]["dt_s"])
        for name, value in draws.items():
            if name in SCENARIO_AXES:
                rate = name == "sampling.controller_rate_hz"
                settings[name] = whole_step_rate(value, dt) if rate else value
        uncertainty = self.uncertainty(draws, point["uncertainty_scale"])
        changes = case_changes(settings, uncertainty)
        key = _fingerprint(
            {"base": self.base_fingerprint, "controller": point["controller"], "changes": changes}
        )
        drawn = tuple(self.distributions)
        return CaseSpec(
            index, point_index, sample, point["controller"], settings, uncertainty, drawn, key
        )

    @cached_property
    def fingerprint(self) -> str:
        """Hash of the case keys: two specifications with the same cases have the same one.

        Computed over the stream of cases; equal to the hash of the JSON list of the keys.
        """
        digest = hashlib.sha256(b"[")
        for case in self.iter_cases():
            digest.update(f'{"," if case.index else ""}"{case.key}"'.encode())
        digest.update(b"]")
        return digest.hexdigest()

    def to_dict(self) -> dict[str, Any]:
        """JSON-compatible description (written to ``sweep.json``).

        Returns
        -------
        dict
            Name, scenario, grids, distributions, samples, seed, report options, the units
            of the vehicle's inputs (:func:`input_units`), the base scenario's values and
            the fingerprint.
        """
        return {
            "name": self.name,
            "description": self.description,
            "scenario": str(self.scenario_path),
            "samples": self.samples,
            "seed": self.seed,
            "duration_s": self.duration_s,
            "overrides": self.overrides,
            "grid": {
                axis: [list(v) if isinstance(v, tuple) else v for v in vals]
                for axis, vals in self.grid.items()
            },
            "given_axes": list(self.given_axes),
            "varying_axes": list(self.varying_axes),
            "distributions": {name: d.to_dict() for name, d in self.distributions.items()},
            "report": self.report.to_dict(),
            "variant": self.base.values["uncertainty"]["variant"],
            "input_units": input_units(self.base.vehicle),
            "base_scenario": self.base.values,
            "cases": self.case_count,
            "points": len(self.points),
            "fingerprint": self.fingerprint,
        }


def parse_sweep_spec(
    raw: Mapping[str, Any], base_dir: str | Path = ".", source: str = "sweep"
) -> SweepSpec:
    """Validate a sweep specification mapping (as read from TOML).

    Parameters
    ----------
    raw : Mapping
        Top-level keys and tables (see the module docstring).
    base_dir : str or pathlib.Path, optional
        Folder that a relative ``scenario`` path is relative to.
    source : str, optional
        Where it came from (for the default name).

    Returns
    -------
    SweepSpec
        The validated specification.

    Raises
    ------
    ValidationError
        On an unknown key, a wrong type, or a value out of range; the field is named.
    """
    top = schema.parse_table(raw, "", TOP_LEVEL)
    scenario_path = Path(base_dir) / top["scenario"]
    base = load_scenario(scenario_path)

    overrides = {
        section: dict(checks.table(values, f"overrides.{section}"))
        for section, values in top["overrides"].items()
    }
    try:
        base = base.with_changes(overrides)
    except ValidationError as error:
        raise ValidationError(f"overrides.{error.field}", error.message, error.allowed) from None
    duration = top["duration_s"]
    if duration is not None:
        try:
            base = base.with_changes({"simulation": {"duration_s": duration}})
        except ValidationError as error:
            raise ValidationError("duration_s", error.message, error.allowed) from None
    end = base.values["simulation"]["duration_s"]
    start = base.values["metrics"]["steady_state_start_s"]
    if start >= end:
        raise ValidationError(
            "duration_s",
            f"{end:g} s ends before metrics.steady_state_start_s = {start:g} s: no steady state",
            f"> {start:g} s, or set [overrides.metrics] steady_state_start_s",
        )

    grid_raw = flatten_sections(top["grid"])
    checks.reject_unknown(grid_raw, GRID_AXES, "grid")
    controller = base.values["controller"]
    grid: dict[str, tuple[Any, ...]] = {}
    for axis in GRID_AXES:
        if axis in grid_raw:
            grid[axis] = _grid_values(base, axis, grid_raw[axis])
        elif axis == "controller":
            grid[axis] = CONTROLLERS
        elif axis == "uncertainty_scale":
            grid[axis] = (1.0,)
        elif axis in SCENARIO_AXES:
            grid[axis] = (None,)  # the base scenario's value
        else:
            value = controller[axis]
            grid[axis] = (tuple(value) if isinstance(value, list) else value,)

    ranges = {**drawable(base.vehicle), **scenario_ranges(base.vehicle)}
    distributions = {
        name: parse_distribution(name, value, ranges)
        for name, value in flatten_sections(top["distributions"], "distributions").items()
    }
    for name in distributions:
        if name in SCENARIO_AXES and name in grid_raw:
            raise ValidationError(
                f"distributions.{name}", "is also a grid axis", "a grid axis or a distribution"
            )
    samples = top["samples"]
    if samples > 1 and not distributions:
        raise ValidationError(
            "samples",
            f"is {samples} without [distributions]: every sample would be identical",
            "1, or add [distributions]",
        )
    spec = SweepSpec(
        name=top["name"] if top["name"] is not None else Path(source).stem,
        description=top["description"],
        scenario_path=scenario_path,
        base=base,
        grid=grid,
        distributions=distributions,
        samples=samples,
        seed=top["seed"],
        duration_s=duration,
        batch_size=top["batch_size"],
        report=parse_report_options(top["report"]),
        overrides=overrides,
        given_axes=tuple(axis for axis in GRID_AXES if axis in grid_raw),
    )
    count = len(spec.points) * samples
    if count > MAX_CASES:
        raise ValidationError("samples", f"gives {count} cases", f"≤ {MAX_CASES} cases in all")
    return spec


def load_sweep_spec(path: str | Path) -> SweepSpec:
    """Read and validate a sweep specification TOML file.

    Parameters
    ----------
    path : str or pathlib.Path
        The file; its ``scenario`` path is relative to the file's folder.

    Returns
    -------
    SweepSpec
        The validated specification.

    Raises
    ------
    ValidationError
        If the file is missing, is not valid TOML, or a value is invalid.
    """
    path = Path(path)
    return parse_sweep_spec(read_toml(path, "spec"), path.parent, str(path))


def physical_check(name: str, value: float, ranges: Ranges) -> None:
    """Check a drawn value against the parameter's physical range.

    Parameters
    ----------
    name : str
        The parameter (a key of ``ranges``).
    value : float
        The drawn value.
    ranges : Mapping
        Physical ranges (:func:`drawable`).

    Raises
    ------
    ValidationError
        Naming ``distributions.<name>`` if the value is outside the range (a plain normal
        can draw a negative mass: the case is recorded as invalid).
    """
    low, high, _ = ranges[name]
    if not low <= value <= high:
        raise ValidationError(
            f"distributions.{name}", f"drew {value:.6g}", _physical_range(ranges[name])
        )


def _physical_range(limits: tuple[float, float, str]) -> str:
    low, high, unit = limits
    return f"{low:g} … {high:g} {unit}"
