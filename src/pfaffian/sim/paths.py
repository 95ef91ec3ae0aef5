"""Output paths: references given as the desired output y_d(t) itself.

The paper builds its reference from quasi-velocity commands (Remark 13, :mod:`.reference`).
For a vehicle whose decoupling matrix F(q) is nonsingular (Assumption 5) the reference can
equally be given as a path of the output: y_d(t), ẏ_d(t), ÿ_d(t) are then plain functions of
time, and the desired configuration follows the zero dynamics of the path,

    q̇_d = N(q_d) η_d,   η_d = F(q_d)⁻¹ ẏ_d(t)                       (from eq. 20)

which :func:`pfaffian.sim.reference.output_path_table` integrates once. Nothing here knows a
vehicle: the same figure-eight or lane change drives the rover, a car or a sleigh.

Both paths start at rest at the origin heading along +x, and speed up smoothly (the path
parameter's rate follows a quintic step over ``ramp_s``), so that ÿ_d is continuous.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

import pfaffian.checks as checks
from pfaffian.errors import ValidationError
from pfaffian.mechanics.numeric import NumericModel
from pfaffian.mechanics.solver import PIVOT_RTOL
from pfaffian.sim.reference import (
    ReferenceTable,
    SequentialIntegration,
    WindowedReference,
    check_grid,
    smoothstep,
)


def ramped_progress(t: np.ndarray, rate: float, ramp_s: float) -> tuple[np.ndarray, ...]:
    """A path parameter σ(t) whose rate rises from 0 to ``rate`` by a quintic step.

    σ̇ = rate · S(t/T) with the smooth step S of :func:`~pfaffian.sim.reference.smoothstep`
    and T = ``ramp_s``, so σ = rate · T · ∫₀^{t/T} S, where ∫₀^x S = 2.5x⁴ − 3x⁵ + x⁶ for
    x ≤ 1 and 0.5 + (x − 1) after.

    Parameters
    ----------
    t : numpy.ndarray
        Times, s (≥ 0).
    rate : float
        Final rate of the parameter (its unit per second).
    ramp_s : float
        Duration of the ramp, s.

    Returns
    -------
    tuple of numpy.ndarray
        (σ, σ̇, σ̈).
    """
    x = np.asarray(t, dtype=float) / ramp_s
    inside = np.clip(x, 0.0, 1.0)
    integral = inside**4 * (2.5 - 3.0 * inside + inside**2) + np.maximum(x - 1.0, 0.0)
    value, slope, _ = smoothstep(x)
    return rate * ramp_s * integral, rate * value, rate * slope / ramp_s


def _check_fields(path: object, positive: tuple[str, ...], prefix: str = "reference") -> None:
    for item in fields(path):  # type: ignore[arg-type]
        value = checks.number(getattr(path, item.name), f"{prefix}.{item.name}", "a finite number")
        if item.name in positive and value <= 0:
            raise ValidationError(f"{prefix}.{item.name}", f"is {value}", "> 0")


@dataclass(frozen=True)
class FigureEightPath:
    """A figure-eight of the output: the 1:2 Lissajous curve, turned to start along +x.

    P(σ) = Rot(−φ) [a sin σ, (a/2) sin 2σ], with φ = π/4 the angle of its tangent at σ = 0,
    so the path starts at the origin heading along +x. One loop of the eight is σ ∈ [0, 2π];
    σ̇ ramps to 2π / ``period_s``.

    Parameters
    ----------
    size_m : float
        a, the half-length of the eight along its long axis, m.
    period_s : float
        Time of one whole eight once up to speed, s.
    ramp_s : float
        Duration of the speed-up from rest, s.
    """

    size_m: float = 10.0
    period_s: float = 60.0
    ramp_s: float = 5.0

    def __post_init__(self) -> None:
        _check_fields(self, ("size_m", "period_s", "ramp_s"))

    def transients(self) -> tuple[tuple[float, float], ...]:
        """Time windows of the path's maneuvers: the speed-up from rest.

        Returns
        -------
        tuple of (float, float)
            (start, end) in s.
        """
        return ((0.0, self.ramp_s),)

    def output(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """y_d, ẏ_d, ÿ_d at the given times.

        Parameters
        ----------
        t : numpy.ndarray
            Times, s.

        Returns
        -------
        tuple of numpy.ndarray
            Each of shape ``(len(t), 2)``: m, m/s, m/s².
        """
        s, s_dot, s_ddot = ramped_progress(t, 2 * math.pi / self.period_s, self.ramp_s)
        a = self.size_m
        p = np.column_stack([a * np.sin(s), 0.5 * a * np.sin(2 * s)])
        dp = np.column_stack([a * np.cos(s), a * np.cos(2 * s)])
        ddp = np.column_stack([-a * np.sin(s), -2 * a * np.sin(2 * s)])
        turn = np.array([[1.0, 1.0], [-1.0, 1.0]]) / math.sqrt(2.0)  # Rot(−π/4)
        y = p @ turn.T
        y_dot = (dp * s_dot[:, None]) @ turn.T
        y_ddot = (ddp * (s_dot**2)[:, None] + dp * s_ddot[:, None]) @ turn.T
        return y, y_dot, y_ddot


@dataclass(frozen=True)
class LaneChangePath:
    """A lane change of the output: speed up along +x, then move sideways by ``width_m``.

    x_d = distance covered at a speed that ramps to ``speed_mps``; y_d = width · S((t − t₀)/T)
    with the quintic step S, start t₀ = ``start_s`` and duration T = ``duration_s``.

    Parameters
    ----------
    speed_mps : float
        Forward speed once up to speed, m/s.
    ramp_s : float
        Duration of the speed-up from rest, s.
    start_s : float
        Start of the lane change, s.
    duration_s : float
        Duration of the lane change, s.
    width_m : float
        Lateral displacement (positive: to the left), m.
    """

    speed_mps: float = 5.0
    ramp_s: float = 5.0
    start_s: float = 10.0
    duration_s: float = 4.0
    width_m: float = 3.5

    def __post_init__(self) -> None:
        _check_fields(self, ("speed_mps", "ramp_s", "duration_s"))
        if self.start_s < 0:
            raise ValidationError("reference.start_s", f"is {self.start_s}", "≥ 0 s")

    def transients(self) -> tuple[tuple[float, float], ...]:
        """Time windows of the path's maneuvers: the speed-up and the lane change.

        Returns
        -------
        tuple of (float, float)
            (start, end) in s.
        """
        return ((0.0, self.ramp_s), (self.start_s, self.start_s + self.duration_s))

    def output(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """y_d, ẏ_d, ÿ_d at the given times.

        Parameters
        ----------
        t : numpy.ndarray
            Times, s.

        Returns
        -------
        tuple of numpy.ndarray
            Each of shape ``(len(t), 2)``: m, m/s, m/s².
        """
        t = np.asarray(t, dtype=float)
        x, x_dot, x_ddot = ramped_progress(t, self.speed_mps, self.ramp_s)
        value, slope, curvature = smoothstep((t - self.start_s) / self.duration_s)
        T, w = self.duration_s, self.width_m
        return (
            np.column_stack([x, w * value]),
            np.column_stack([x_dot, w * slope / T]),
            np.column_stack([x_ddot, w * curvature / T**2]),
        )


#: Path kinds by the name used in scenario files.
PATHS: dict[str, type] = {"figure-eight": FigureEightPath, "lane-change": LaneChangePath}

#: Largest condition number of F accepted along a path, and at how many nodes it is checked.
MAX_CONDITION = 1e8
CONDITION_SAMPLES = 200

#: Any output path.
OutputPath = FigureEightPath | LaneChangePath


def output_path_table(
    model: NumericModel,
    path: OutputPath,
    q0: np.ndarray,
    dt_s: float,
    steps: int,
) -> ReferenceTable:
    """Tabulate a reference given as an output path (:mod:`pfaffian.sim.paths`).

    y_d, ẏ_d, ÿ_d are the path's own values; the desired configuration integrates the
    path's zero dynamics q̇_d = N(q_d) F(q_d)⁻¹ ẏ_d(t) with RK4 at h = dt_s/2 (the grid of
    :func:`reference_table`), and η_d = F(q_d)⁻¹ ẏ_d is stored at every sample, so that
    ẏ_d = F(q_d) η_d holds on the table as for a command reference.

    Parameters
    ----------
    model : NumericModel
        Nominal model with an output whose decoupling matrix is nonsingular along the path.
    path : OutputPath
        Any object with an ``output(t)`` method returning (y_d, ẏ_d, ÿ_d).
    q0 : numpy.ndarray
        q_d(0); it must put the output at the path's start, h(q_d(0)) = y_d(0).
    dt_s : float
        Simulation step, s.
    steps : int
        Number of simulation steps.

    Returns
    -------
    ReferenceTable
        2·steps + 1 samples.

    Raises
    ------
    ValidationError
        If h(q_d(0)) is not y_d(0), or F is singular or near-singular (cond F above
        :data:`MAX_CONDITION` at one of :data:`CONDITION_SAMPLES` nodes) along the path.
    """
    return PathReference(model, path, q0, dt_s, steps).window(0, 2 * steps)


@dataclass
class PathReference(WindowedReference):
    """The reference of an output path, window by window (see :func:`output_path_table`).

    Each window continues the integration of the zero dynamics from the last one (the
    same operations as one pass), and checks F along it: at the nodes of the
    :data:`CONDITION_SAMPLES` spread over the whole horizon that fall in the window.

    Parameters
    ----------
    model : NumericModel
        Nominal model with an output.
    path : OutputPath
        Any object with an ``output(t)`` method returning (y_d, ẏ_d, ÿ_d).
    q0 : numpy.ndarray
        q_d(0), with h(q_d(0)) = y_d(0).
    dt_s : float
        Simulation step, s.
    steps : int
        Number of simulation steps.

    Raises
    ------
    ValidationError
        If h(q_d(0)) is not y_d(0) (here), or F is singular or near-singular along a
        window (when it is produced).
    """

    model: NumericModel
    path: Any
    q0: np.ndarray
    dt_s: float
    steps: int
    state: SequentialIntegration = field(init=False)
    cached: ReferenceTable | None = field(init=False, default=None)

    def __post_init__(self) -> None:
        check_grid(self.dt_s, self.steps)
        self.q0 = np.asarray(self.q0, dtype=float)
        self.state = SequentialIntegration(self.q0)
        start, y0 = self.model.output(self.q0), self.path.output(np.zeros(1))[0][0]
        if not np.allclose(start, y0, rtol=0.0, atol=1e-9):
            raise ValidationError(
                "reference", f"h(q_d(0)) = {start.tolist()} is not the path's start {y0.tolist()}"
            )

    def _produce(self, first: int, last: int, q_first: np.ndarray, stride: int) -> ReferenceTable:
        """Samples first … last: the path's own y_d, ẏ_d, ÿ_d, and q_d, η_d by RK4 at h."""
        model, h = self.model, self.spacing_s
        times = np.arange(first, last + 1) * h
        y, y_dot, y_ddot = self.path.output(times)
        _, y_dot_mid, _ = self.path.output(times[:-1] + h / 2)
        q = np.empty((times.size, model.n))
        eta = np.empty((times.size, model.n_eta))
        singular_at = model.module.output_path_rk4(q_first, y_dot, y_dot_mid, h, q, eta)
        _check_path(model, self.q0, singular_at, first, times, q, eta, self.samples)
        self.state.done(last, q[-1])
        table = ReferenceTable(h, q, eta, y, y_dot, y_ddot)
        return table if stride == 1 else table.window(0, last - first, stride)


def _check_path(
    model: NumericModel,
    q0: np.ndarray,
    singular_at: int,
    first: int,
    times: np.ndarray,
    q: np.ndarray,
    eta: np.ndarray,
    samples: int,
) -> None:
    """Raise if F was singular in the window of samples from ``first`` on (times ``times``)
    or is near-singular at one of the horizon's nodes in it."""
    if singular_at >= 0 or not (np.isfinite(q).all() and np.isfinite(eta).all()):
        if _singular_everywhere(model, q0):
            raise ValidationError(
                "reference",
                f"the decoupling matrix F is singular everywhere (det F ≡ 0: singular at "
                f"q_d(0) and at {SINGULARITY_PROBES} random configurations; the output cannot "
                f"be tracked; Assumption 5)",
            )
        if singular_at >= 0:
            raise ValidationError(
                "reference",
                f"the decoupling matrix F is near-singular along the path (pivot ≤ "
                f"{PIVOT_RTOL:g}·max|F| at t = {times[singular_at]:g} s; Assumption 5)",
                f"cond F ≤ {MAX_CONDITION:g}",
            )
        raise ValidationError(
            "reference", "the path's zero dynamics became non-finite (Assumption 5: F invertible)"
        )
    nodes = np.linspace(0, samples - 1, min(samples, CONDITION_SAMPLES)).astype(int)
    for node in nodes[(nodes >= first) & (nodes < first + times.size)]:
        j = node - first
        condition = np.linalg.cond(model.F(q[j]))
        if not condition <= MAX_CONDITION:
            raise ValidationError(
                "reference",
                f"the decoupling matrix F is near-singular along the path (cond F = "
                f"{condition:.3g} at t = {times[j]:g} s; Assumption 5)",
                f"cond F ≤ {MAX_CONDITION:g}",
            )


#: Random configurations (about q_d(0), unit spread) at which a singular F is re-checked.
SINGULARITY_PROBES = 8


def _singular_everywhere(model: NumericModel, q0: np.ndarray) -> bool:
    """Whether F is numerically singular at q0 and at :data:`SINGULARITY_PROBES` others."""
    probes = q0 + np.random.default_rng(0).standard_normal((SINGULARITY_PROBES, q0.size))
    return all(not np.linalg.cond(model.F(q)) <= 1 / np.finfo(float).eps for q in [q0, *probes])


def start_configuration(
    model: NumericModel, position: tuple[int, int], y0: np.ndarray, iterations: int = 20
) -> np.ndarray:
    """q_d(0) at rest: zero except the two position coordinates, which put h(q) at ``y0``.

    Newton's method on the two position coordinates (the output of a look-ahead point is
    affine in them, so it converges in one or two steps).

    Parameters
    ----------
    model : NumericModel
        Model with an output of two components.
    position : tuple of int
        Indices (in q) of the two coordinates that translate the vehicle.
    y0 : numpy.ndarray
        The output wanted, m.
    iterations : int, optional
        Newton iterations at most.

    Returns
    -------
    numpy.ndarray
        q_d(0).

    Raises
    ------
    ValidationError
        If the output cannot be placed at ``y0`` by moving those coordinates.
    """
    q = np.zeros(model.n)
    columns = list(position)
    for _ in range(iterations):
        residual = model.output(q) - y0
        if np.max(np.abs(residual)) < 1e-12:
            return q
        jacobian = np.empty((residual.size, 2))
        for k, index in enumerate(columns):
            probe = q.copy()
            probe[index] += 1e-6
            jacobian[:, k] = (model.output(probe) - model.output(q)) / 1e-6
        try:
            q[columns] -= np.linalg.solve(jacobian, residual)
        except np.linalg.LinAlgError:
            break
    raise ValidationError(
        "reference", f"moving q[{columns}] does not put the output at {np.asarray(y0).tolist()}"
    )
