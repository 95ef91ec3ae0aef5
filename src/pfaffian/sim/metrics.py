"""Performance metrics of a tracking run: a small typed record with units.

Definitions (steady state means t ≥ ``steady_state_start_s``, default 15 s):

* position error – distance between the actual and desired position of the frame origin
  (the ``position`` coordinates of the full configuration, e.g. x_b, y_b), m: max and RMS;
* output error – ‖y − y_d‖, m: max and RMS;
* angle errors – max |e| of chosen full coordinates (θ, δ_p, δ_s for the rover), rad;
* peak inputs – max |τ| per named group of inputs (front, center, rear, steering), in the
  group's unit (N·m for a torque, N for a force: the vehicle's ``input_units``);
* chattering – each input minus its first-order low-pass (corner ``chattering_corner_hz``,
  default 1 Hz: above the payload's 0.05 Hz motion and the speed ramp, below the wheel-rate
  oscillations of 3–10 Hz that the switching law amplifies): RMS of that high-pass part
  (``chattering_rms``) and its peak amplitude (``chattering_peak``), worst channel, over
  the steady state minus the ``chattering_exclusions`` windows (intervals after a change of
  the commands – a steering maneuver, the end of the acceleration – whose torque transient
  is not chattering);
* convergence – first time ‖e‖ ≤ ``convergence_tolerance_m``, and the settling time after
  which it stays there (``None`` if it never does), s;
* circling speed – mean speed of the frame origin for t ≥ ``speed_window_start_s``, m/s;
* sliding – fraction of steady-state samples with every |s_i| ≤ κ (boundary layer);
* contact (slip plant only, ``None`` on the rolling plant) – max over wheels and the whole
  run of |κ| (slip ratio), |α| (slip angle, rad) and |F|/(μN) (traction utilisation), and
  the fraction of steps in which some wheel used ≥ 99 % of its friction circle
  (``traction_limited_fraction``);
* allocation (``[allocation] method`` other than the pseudo-inverse) – the share of the
  control updates whose demand B_r τ = b could not be met within the wheels' friction
  circles and the motor limits (``allocation_infeasible_fraction``,
  :mod:`pfaffian.control.traction`);
* reference feasibility (:mod:`pfaffian.sim.feasibility`) – whether the reference's peak
  lateral and longitudinal accelerations stay within μg, and those peaks, m/s²;
* assumptions – fraction of the monitored samples (every ``log_every``-th step) where
  Assumption 9 (‖FM_r⁻¹ΔM_rF⁻¹‖_F < ε₁) and Assumption 11 (‖σ_e‖ < ε₂) held, and their
  worst margins.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

import pfaffian.checks as checks
from pfaffian.errors import ValidationError
from pfaffian.metric_names import current_names
from pfaffian.sim.result import SimulationResult

#: Units of the scalar metrics; those of the inputs (``peak_*_input``, ``chattering_*``) are
#: N·m here and adapted to the vehicle's inputs by :meth:`MetricSpec.metric_units`.
UNITS: dict[str, str] = {
    "max_position_error_m": "m",
    "rms_position_error_m": "m",
    "max_output_error_m": "m",
    "rms_output_error_m": "m",
    "max_angle_error_rad": "rad",
    "peak_input": "N·m",
    "peak_wheel_input": "N·m",
    "peak_steering_input": "N·m",
    "chattering_rms": "N·m",
    "chattering_peak": "N·m",
    "convergence_time_s": "s",
    "settling_time_s": "s",
    "circling_speed_mps": "m/s",
    "boundary_layer_fraction": "1",
    "assumption9_fraction": "1",
    "assumption11_fraction": "1",
    "min_eps1_margin": "1",
    "min_eps2_margin": "m/s²",
    "wall_s": "s",
    "steps": "1",
    "saturated_fraction": "1",
    "max_slip_ratio": "1",
    "max_slip_angle_rad": "rad",
    "max_traction_utilisation": "1",
    "traction_limited_fraction": "1",
    "stopped_at_s": "s",
    "reference_feasible": "1",
    "allocation_infeasible_fraction": "1",
    "reference_peak_lateral_acceleration_mps2": "m/s²",
    "reference_peak_longitudinal_acceleration_mps2": "m/s²",
}


@dataclass(frozen=True)
class MetricSpec:
    """Which signals the metrics read, and their windows and thresholds.

    Parameters
    ----------
    position : tuple of str
        Full coordinates forming the position of the frame origin (e.g. ``("x_b", "y_b")``).
    angles : tuple of str
        Full coordinates whose max |error| is reported.
    torque_groups : dict of str to tuple of str
        Named groups of inputs for the peak torques; groups named ``"steering"`` count as
        steering, the others as wheels.
    steady_state_start_s : float
        Start of the steady-state window, s.
    convergence_tolerance_m : float
        Output-error threshold for the convergence and settling times, m.
    chattering_corner_hz : float
        Corner frequency of the high-pass that isolates chattering, Hz.
    chattering_exclusions : tuple of (float, float)
        Time windows [start, end) (s) left out of the chattering statistics.
    speed_window_start_s : float
        Start of the window of the circling speed, s.
    kappa : float or None
        Boundary-layer width (None: no boundary-layer metric).
    eps1 : float
        Assumption 9 bound.
    eps2 : float
        Assumption 11 bound, m/s².
    input_units : dict of str to str
        Unit of each input that is not a torque (N·m), e.g. ``{"F_thrust": "N"}``.
    """

    position: tuple[str, ...]
    angles: tuple[str, ...] = ()
    torque_groups: dict[str, tuple[str, ...]] = field(default_factory=dict)
    steady_state_start_s: float = 15.0
    convergence_tolerance_m: float = 0.05
    chattering_corner_hz: float = 1.0
    chattering_exclusions: tuple[tuple[float, float], ...] = ()
    speed_window_start_s: float = 100.0
    kappa: float | None = None
    eps1: float = 0.31
    eps2: float = 1.0
    input_units: dict[str, str] = field(default_factory=dict)

    def input_unit(self, name: str) -> str:
        """Unit of an input (N·m unless :attr:`input_units` says otherwise).

        Parameters
        ----------
        name : str
            Input name.

        Returns
        -------
        str
            The unit.
        """
        return self.input_units.get(name, "N·m")

    def metric_units(self, inputs: Sequence[str]) -> dict[str, Any]:
        """Units of the metrics for these inputs: :data:`UNITS` with the torque units adapted.

        Every input has the unit the vehicle gives it (N·m unless ``input_units`` says
        otherwise). With an input that is not a torque, ``peak_input`` maps group → unit,
        ``peak_wheel_input`` names the units of the groups other than ``"steering"``,
        ``peak_steering_input`` that of the steering group, and the chattering metrics
        (worst input) name every unit.

        Parameters
        ----------
        inputs : sequence of str
            The model's input names.

        Returns
        -------
        dict
            Metric name → unit.

        Raises
        ------
        ValidationError
            If a torque group mixes units.
        """
        units: dict[str, Any] = dict(UNITS)
        used = sorted({self.input_unit(name) for name in inputs})
        if used == ["N·m"]:
            return units
        groups = {}
        for group, members in self.torque_groups.items():
            unit = {self.input_unit(m) for m in members}
            if len(unit) != 1:
                raise ValidationError(
                    f"metrics.torque_groups.{group}", f"mixes units {sorted(unit)}", "one unit"
                )
            groups[group] = unit.pop()
        units["peak_input"] = groups
        wheels = sorted({unit for group, unit in groups.items() if group != "steering"})
        units["peak_wheel_input"] = " or ".join(wheels) or "N·m"
        units["peak_steering_input"] = groups.get("steering", "N·m")
        units["chattering_rms"] = units["chattering_peak"] = " or ".join(used)
        return units

    def __post_init__(self) -> None:
        if not self.position:
            raise ValidationError("metrics.position", "is empty", "one or more full coordinates")
        numbers = {
            "steady_state_start_s": (self.steady_state_start_s, 0.0),
            "convergence_tolerance_m": (self.convergence_tolerance_m, 0.0),
            "chattering_corner_hz": (self.chattering_corner_hz, 0.0),
            "speed_window_start_s": (self.speed_window_start_s, 0.0),
            "eps1": (self.eps1, 0.0),
            "eps2": (self.eps2, 0.0),
        }
        for name, (value, low) in numbers.items():
            checks.number(value, f"metrics.{name}", "a finite number")
            strict = name in ("convergence_tolerance_m", "chattering_corner_hz", "eps1", "eps2")
            if value < low or (strict and value == low):
                raise ValidationError(
                    f"metrics.{name}", f"is {value}", f"{'>' if strict else '≥'} {low}"
                )
        if self.kappa is not None and not (math.isfinite(self.kappa) and self.kappa > 0):
            raise ValidationError("metrics.kappa", f"is {self.kappa}", "> 0 or None")
        for start, end in self.chattering_exclusions:
            if not (math.isfinite(start) and math.isfinite(end) and start <= end):
                raise ValidationError(
                    "metrics.chattering_exclusions",
                    f"has the window ({start}, {end})",
                    "start ≤ end",
                )


@dataclass(frozen=True)
class Metrics:
    """Metrics of one run (units in :data:`UNITS`; ``None`` where a window is empty).

    Parameters
    ----------
    max_position_error_m, rms_position_error_m : float
        Steady-state position error of the frame origin.
    max_output_error_m, rms_output_error_m : float
        Steady-state output error.
    max_angle_error_rad : dict of str to float
        Steady-state max |error| per angle.
    peak_input : dict of str to float
        Steady-state peak |τ| per input group (``torque_groups``), in the group's unit.
    peak_wheel_input, peak_steering_input : float
        Largest peak over the groups other than ``"steering"``, and that of the steering group.
    chattering_rms, chattering_peak : float
        RMS and peak of the high-pass part of the inputs (worst channel), steady state.
    convergence_time_s : float or None
        First time the output error is within tolerance.
    settling_time_s : float or None
        Time after which it stays within tolerance.
    circling_speed_mps : float or None
        Mean speed of the frame origin in the circling window.
    boundary_layer_fraction : float or None
        Steady-state fraction of samples inside the boundary layer.
    assumption9_fraction, assumption11_fraction : float
        Fractions of all samples where the assumptions held.
    min_eps1_margin, min_eps2_margin : float
        Worst margins over the run.
    wall_s : float
        Wall time of the integration loop, s.
    steps : int
        Number of integration steps.
    saturated_fraction : float or None
        Share of the control updates at which a motor hit its torque or rate limit
        (``None`` without ``[actuators]``).
    max_slip_ratio, max_slip_angle_rad, max_traction_utilisation : float or None
        Contact extremes over wheels and time (slip plant only).
    traction_limited_fraction : float or None
        Fraction of steps with a wheel at ≥ 99 % of μN (slip plant only).
    allocation_infeasible_fraction : float or None
        Share of the control updates whose demand B_r τ = b the traction-aware allocation
        could not meet within the wheels' friction circles and the motor limits
        (``[allocation] method`` ``"traction"``: no boxed τ meets it, the best fit was
        applied; ``"load_weighted"``: its torques left the box); ``None`` for the
        pseudo-inverse.
    stopped_at_s : float or None
        When a slip run ended early because the vehicle left the region the models cover
        (slid away), s; ``None`` for a complete run.
    reference_feasible : bool or None
        Whether the reference respects the contact model's μg (``None``: not checked).
    reference_peak_lateral_acceleration_mps2 : float or None
        The reference's peak lateral acceleration of the frame origin, m/s².
    reference_peak_longitudinal_acceleration_mps2 : float or None
        The reference's peak longitudinal acceleration of the frame origin, m/s².
    units : dict
        Unit of each metric (:data:`UNITS`, adapted to the inputs by
        :meth:`MetricSpec.metric_units`).
    """

    max_position_error_m: float | None
    rms_position_error_m: float | None
    max_output_error_m: float | None
    rms_output_error_m: float | None
    max_angle_error_rad: dict[str, float | None]
    peak_input: dict[str, float | None]
    peak_wheel_input: float | None
    peak_steering_input: float | None
    chattering_rms: float | None
    chattering_peak: float | None
    convergence_time_s: float | None
    settling_time_s: float | None
    circling_speed_mps: float | None
    boundary_layer_fraction: float | None
    assumption9_fraction: float
    assumption11_fraction: float
    min_eps1_margin: float
    min_eps2_margin: float
    wall_s: float
    steps: int
    saturated_fraction: float | None = None
    max_slip_ratio: float | None = None
    max_slip_angle_rad: float | None = None
    max_traction_utilisation: float | None = None
    traction_limited_fraction: float | None = None
    stopped_at_s: float | None = None
    reference_feasible: bool | None = None
    reference_peak_lateral_acceleration_mps2: float | None = None
    reference_peak_longitudinal_acceleration_mps2: float | None = None
    allocation_infeasible_fraction: float | None = None
    units: dict[str, Any] = field(default_factory=lambda: dict(UNITS))

    def to_dict(self) -> dict[str, Any]:
        """JSON-compatible dictionary (``units`` included).

        Returns
        -------
        dict
            The metrics and a ``units`` entry.
        """
        return asdict(self)

    def assumption_warnings(self) -> list[str]:
        """One line for each of Assumptions 9 and 11 that failed somewhere in the run.

        Theorem 1 guarantees tracking only while both hold; a failed assumption does not stop
        the run, so callers report these lines (the command line prints them and exits 1
        with ``--require-assumptions``).

        Returns
        -------
        list of str
            E.g. ``"Assumption 9 (‖F M_r⁻¹ΔM_r F⁻¹‖_F < ε₁) held in 0.0 % of the run,
            worst margin -7.35"``; empty when both held throughout.
        """
        checks = (
            ("9 (‖F M_r⁻¹ΔM_r F⁻¹‖_F < ε₁)", self.assumption9_fraction, self.min_eps1_margin, ""),
            ("11 (‖σ_e‖ < ε₂)", self.assumption11_fraction, self.min_eps2_margin, " m/s²"),
        )
        return [
            f"Assumption {name} held in {100 * fraction:.1f} % of the run, "
            f"worst margin {margin:.3g}{unit}"
            for name, fraction, margin, unit in checks
            if fraction < 1.0
        ]

    def report(self) -> dict[str, Any]:
        """:meth:`to_dict` with ``assumption_warnings`` (what ``metrics.json`` files hold).

        Returns
        -------
        dict
            The metrics, ``units`` and ``assumption_warnings``.
        """
        return {**self.to_dict(), "assumption_warnings": self.assumption_warnings()}

    @classmethod
    def from_report(cls, record: Mapping[str, Any]) -> Metrics:
        """The metrics back from a :meth:`report` record (a ``*_metrics.json`` file).

        Parameters
        ----------
        record : mapping
            The record; ``assumption_warnings`` is derived and dropped, ``units`` kept over
            :data:`UNITS`, and names of earlier versions
            (:data:`pfaffian.metric_names.RENAMED`) read as their names now.

        Returns
        -------
        Metrics
            The metrics.

        Raises
        ------
        TypeError
            If an entry is missing or unknown.
        """
        derived = {"units", "assumption_warnings"}
        current = current_names(record)
        values = {key: value for key, value in current.items() if key not in derived}
        units = current.get("units")
        return cls(**values, units={**UNITS, **(units if isinstance(units, Mapping) else {})})

    def to_json(self) -> str:
        """JSON text of :meth:`report`.

        Returns
        -------
        str
            Indented JSON.
        """
        return json.dumps(self.report(), indent=2)


def _max(values: np.ndarray) -> float | None:
    return float(np.max(values)) if values.size else None


def _rms(values: np.ndarray) -> float | None:
    return float(np.sqrt(np.mean(values**2))) if values.size else None


def high_pass(signal: np.ndarray, dt_s: float, corner_hz: float) -> np.ndarray:
    """First-order high-pass along axis 0: the signal minus its low-pass.

    The low-pass is ℓ_k = ℓ_{k−1} + a (x_k − ℓ_{k−1}) with a = dt/(dt + 1/(2π f_c)) and
    ℓ₀ = x₀ (so a constant signal has no high-pass part).

    Parameters
    ----------
    signal : numpy.ndarray
        Samples at spacing ``dt_s``, time along the first axis.
    dt_s : float
        Sample spacing, s.
    corner_hz : float
        Corner frequency f_c, Hz.

    Returns
    -------
    numpy.ndarray
        The high-pass part, same shape.
    """
    a = dt_s / (dt_s + 1 / (2 * math.pi * corner_hz))
    initial = ((1 - a) * signal[0])[np.newaxis, ...]
    from scipy.signal import lfilter  # imported when used: scipy.signal is slow to import

    low, _ = lfilter([a], [1, a - 1], signal, axis=0, zi=initial)
    high: np.ndarray = signal - low
    return high


def compute_metrics(
    result: SimulationResult,
    spec: MetricSpec,
    wall_s: float,
    steps: int,
    monitor_every: int = 1,
) -> Metrics:
    """Metrics of a run from its log (log every step for exact values).

    Parameters
    ----------
    result : SimulationResult
        The logged run.
    spec : MetricSpec
        What to measure.
    wall_s : float
        Wall time of the loop, s.
    steps : int
        Number of integration steps.
    monitor_every : int, optional
        Use every ``monitor_every``-th sample for the assumption statistics (the compiled
        loop evaluates the monitors on its logged steps only).

    Returns
    -------
    Metrics
        The record.
    """
    t = result.time
    if t.size < 2:
        raise ValidationError("simulation.steps", "too few logged samples for metrics", "≥ 2")
    dt = float(t[1] - t[0])
    steady = t >= spec.steady_state_start_s
    full_names = result.names["full_coordinate"]
    missing = [n for n in (*spec.position, *spec.angles) if n not in full_names]
    if missing:
        raise ValidationError(
            "metrics.position", f"unknown coordinates {missing}", ", ".join(full_names)
        )
    idx = [full_names.index(n) for n in spec.position]
    q_full, q_full_d = result["q_full"], result["q_full_desired"]
    position_error = np.linalg.norm(q_full[:, idx] - q_full_d[:, idx], axis=1)
    output_error = np.linalg.norm(result["e"], axis=1)
    angles = {
        name: _max(
            np.abs(result.component("q_full", name) - result.component("q_full_desired", name))[
                steady
            ]
        )
        for name in spec.angles
    }
    tau = result["tau"]
    inputs = result.names["input"]
    peaks: dict[str, float | None] = {}
    for group, members in spec.torque_groups.items():
        columns = [inputs.index(m) for m in members]
        peaks[group] = _max(np.abs(tau[steady][:, columns]))
    wheel = [v for k, v in peaks.items() if k != "steering" and v is not None]
    chatter_window = steady.copy()
    for start, end in spec.chattering_exclusions:
        chatter_window &= ~((t >= start) & (t < end))
    hp = high_pass(tau, dt, spec.chattering_corner_hz)[chatter_window]
    chatter_rms = float(np.max(np.sqrt(np.mean(hp**2, axis=0)))) if hp.size else None
    within = output_error <= spec.convergence_tolerance_m
    convergence = float(t[np.argmax(within)]) if within.any() else None
    outside = np.nonzero(~within)[0]
    if not outside.size:
        settling = float(t[0])
    elif outside[-1] == t.size - 1:
        settling = None
    else:
        settling = float(t[outside[-1] + 1])
    speed_window = t >= spec.speed_window_start_s
    speed = None
    if speed_window.any():
        v = result["q_full_dot"][:, idx]
        speed = float(np.mean(np.linalg.norm(v, axis=1)[speed_window]))
    layer = None
    if spec.kappa is not None and steady.any():
        layer = float(np.mean(np.all(np.abs(result["s"][steady]) <= spec.kappa, axis=1)))
    ratio = result["uncertainty_ratio"][::monitor_every]
    sigma = result["sigma_e_norm"][::monitor_every]
    return Metrics(
        max_position_error_m=_max(position_error[steady]),
        rms_position_error_m=_rms(position_error[steady]),
        max_output_error_m=_max(output_error[steady]),
        rms_output_error_m=_rms(output_error[steady]),
        max_angle_error_rad=angles,
        peak_input=peaks,
        peak_wheel_input=max(wheel) if wheel else None,
        peak_steering_input=peaks.get("steering"),
        chattering_rms=chatter_rms,
        chattering_peak=_max(np.abs(hp)),
        convergence_time_s=convergence,
        settling_time_s=settling,
        circling_speed_mps=speed,
        boundary_layer_fraction=layer,
        assumption9_fraction=float(np.mean(ratio < spec.eps1)),
        assumption11_fraction=float(np.mean(sigma < spec.eps2)),
        min_eps1_margin=float(np.min(spec.eps1 - ratio)),
        min_eps2_margin=float(np.min(spec.eps2 - sigma)),
        wall_s=float(wall_s),
        steps=int(steps),
        **contact_metrics(result),  # type: ignore[arg-type]
        units=spec.metric_units(result.names["input"]),
    )


#: Share of μN above which a wheel counts as traction-limited.
TRACTION_LIMIT = 0.99


def contact_metrics(result: SimulationResult) -> dict[str, float | None]:
    """The contact metrics of a run (``None`` each for a run without slip contact).

    Parameters
    ----------
    result : SimulationResult
        The logged run (every step for exact values).

    Returns
    -------
    dict
        ``max_slip_ratio``, ``max_slip_angle_rad``, ``max_traction_utilisation``,
        ``traction_limited_fraction`` and ``stopped_at_s``.
    """
    if "traction_utilisation" not in result.series:
        return {
            "max_slip_ratio": None, "max_slip_angle_rad": None,
            "max_traction_utilisation": None, "traction_limited_fraction": None,
            "stopped_at_s": None,
        }  # fmt: skip
    utilisation = result["traction_utilisation"]
    return {
        "max_slip_ratio": float(np.max(np.abs(result["slip_ratio"]))),
        "max_slip_angle_rad": float(np.max(np.abs(result["slip_angle"]))),
        "max_traction_utilisation": float(np.max(utilisation)),
        "traction_limited_fraction": float(np.mean(np.any(utilisation >= TRACTION_LIMIT, axis=1))),
        "stopped_at_s": result.attributes.get("stopped_at_s"),
    }
